"""Search statistics parsed from REAL engine logs (captured into tests/data/pddl/*.log)."""

from pathlib import Path

from smmp_taskplan.stats import parse_enhsp_log, parse_fast_downward_log

DATA = Path(__file__).parent / "data" / "pddl"


def test_fast_downward_statistics_from_a_real_lama_first_log():
    # captured from: fast-downward (lama-first) on rearrange-separated-m4.pddl; 14-action plan
    stats = parse_fast_downward_log((DATA / "fd-lama-first-separated-m4.log").read_text())
    assert stats["expanded"] == 23
    assert stats["generated"] == 109  # not the translator's "Generated 24 rules."
    assert stats["evaluated"] == 24
    assert stats["search_time"] == 0.000486
    assert stats["fd_plan_length"] == 14
    assert stats["translate_time"] is not None and stats["fd_total_time"] is not None


def test_enhsp_statistics_from_a_real_log():
    stats = parse_enhsp_log((DATA / "enhsp-separated-m4.log").read_text())
    assert stats == {"expanded": 15, "evaluated": 37, "search_time": 0.053, "generated": None}


def test_a_log_without_statistics_gives_none():
    assert set(parse_fast_downward_log("translate exit code: 30").values()) == {None}
