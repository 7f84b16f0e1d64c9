"""Malformed problem folders: each gets one SmmpError line naming the file and the field.

Every folder under tests/data/bad_problems/ is one case (adding a folder adds a test); its
``expected.txt`` lists message fragments, one per line, that must all appear.
"""

from pathlib import Path

import pytest

from smmp.errors import SmmpError
from smmp.problem import load_problem

BAD = Path(__file__).parent / "data" / "bad_problems"
CASES = sorted(p for p in BAD.iterdir() if p.is_dir())


def test_there_are_at_least_15_malformed_inputs():
    assert len(CASES) >= 15


@pytest.mark.parametrize("folder", CASES, ids=[p.name for p in CASES])
def test_malformed_problem_gives_one_line_naming_file_and_field(folder: Path):
    fragments = [line for line in (folder / "expected.txt").read_text().splitlines() if line.strip()]
    assert fragments, f"{folder}/expected.txt lists no expected message fragment"
    with pytest.raises(SmmpError) as info:
        load_problem(folder)
    msg = str(info.value)
    assert "\n" not in msg
    scene = folder / "scene.toml"
    assert msg.startswith(f"{scene}: " if scene.exists() else f"{folder}: "), msg
    for fragment in fragments:
        assert fragment in msg, f"expected {fragment!r} in: {msg}"


def test_a_path_that_does_not_exist_is_reported(tmp_path):
    with pytest.raises(SmmpError, match="no such problem folder or scene file"):
        load_problem(tmp_path / "nowhere")
