"""Reading PDDL: one-line errors naming file and line; the :derived-predicates flag."""

from __future__ import annotations

from pathlib import Path

import pytest

from smmp.errors import SmmpError
from smmp.taskplan import domain_path
from smmp_taskplan.pddl import prepare_texts, read_problem

DATA = Path(__file__).parent / "data" / "pddl"
RA = domain_path("rearrange-akr")


def _error(domain, problem) -> str:
    with pytest.raises(SmmpError) as info:
        read_problem(domain, problem)
    msg = str(info.value)
    assert "\n" not in msg
    return msg


def test_a_missing_parenthesis_names_the_problem_file_line_and_what_was_expected():
    msg = _error(RA, DATA / "malformed-problem.pddl")
    assert msg.startswith(f"{DATA / 'malformed-problem.pddl'}: line 6, col 1:")
    assert "Expected ')'" in msg


def test_a_misspelt_keyword_names_the_domain_file_and_line():
    msg = _error(DATA / "malformed-domain.pddl", DATA / "malformed-problem.pddl")
    assert msg.startswith(f"{DATA / 'malformed-domain.pddl'}: line 8, col 5:")


def test_an_undeclared_predicate_names_the_file_and_line():
    msg = _error(RA, DATA / "unknown-predicate.pddl")
    assert msg.startswith(f"{DATA / 'unknown-predicate.pddl'}: line 5")
    assert "stands-on" in msg


def test_an_unknown_object_and_a_duplicate_name_are_located(tmp_path):
    text = (DATA / "unsolvable.pddl").read_text()
    bad = tmp_path / "bad.pddl"
    bad.write_text(text.replace("(on obj2 table2)", "(on obj3 table2)"))
    assert "line 5" in _error(RA, bad) and "obj3" in _error(RA, bad)
    dup = tmp_path / "dup.pddl"
    dup.write_text(text.replace("obj1 obj2 - block", "obj1 obj2 - block\n    obj2 - block"))
    assert f"{dup}: line 5: Name obj2 already defined" in _error(RA, dup)  # the second declaration


def test_a_missing_file_is_a_user_error(tmp_path):
    assert "problem file not found" in _error(RA, tmp_path / "nope.pddl")


def test_an_unused_derived_predicates_flag_is_blanked_keeping_line_numbers(tmp_path):
    domain = tmp_path / "d.pddl"
    text = RA.read_text().replace("(:requirements :strips :typing)",
                                  "(:requirements :derived-predicates :strips :typing) ; :derived-predicates")
    domain.write_text(text)
    dom, _, notes = prepare_texts(domain, DATA / "unsolvable.pddl")
    assert ":derived-predicates :strips" not in dom and dom.count("\n") == text.count("\n")
    assert dom.endswith(text[-40:])
    assert notes and "derived-predicates" in notes[0]
    read_problem(domain, DATA / "unsolvable.pddl")  # parses


def test_a_domain_that_defines_derived_predicates_is_rejected_with_its_line(tmp_path):
    domain = tmp_path / "d.pddl"
    domain.write_text(RA.read_text().replace("  (:action pick-akr", "  (:derived (free ?t - table) (clear ?t))\n  (:action pick-akr"))
    msg = _error(domain, DATA / "unsolvable.pddl")
    assert msg.startswith(f"{domain}: line ") and "derived predicates" in msg
