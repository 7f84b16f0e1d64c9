"""The shape of the code: the core knows no plugin, no plugin knows another, stage data is
immutable, and the README's Python example runs as written."""

import ast
import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

from .conftest import ROOT

PLUGINS = sorted(p.name for p in (ROOT / "plugins").iterdir() if (p / "__init__.py").is_file())


def imported_modules(folder: Path) -> dict[Path, set[str]]:
    """Every module each file imports, anywhere in it (function-level imports included)."""
    out = {}
    for path in folder.rglob("*.py"):
        names = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names.add(node.module)
        out[path] = names
    return out


def test_the_plugins_are_found():
    assert {"smmp_trajopt", "smmp_baselines", "smmp_ompl", "smmp_keyconfigs", "smmp_initialisers",
            "smmp_taskplan", "smmp_stacks", "smmp_scenes"} <= set(PLUGINS)


def test_the_core_imports_no_plugin():
    for path, names in imported_modules(ROOT / "smmp").items():
        bad = {n for n in names if n.split(".")[0] in PLUGINS}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


@pytest.mark.parametrize("plugin", PLUGINS)
def test_no_plugin_imports_another(plugin):
    for path, names in imported_modules(ROOT / "plugins" / plugin).items():
        bad = {n for n in names if n.split(".")[0] in PLUGINS and n.split(".")[0] != plugin}
        assert not bad, f"{path.relative_to(ROOT)} imports {sorted(bad)}"


def test_nothing_in_the_repo_points_at_files_outside_it():
    pattern = re.compile(r"REFERENCE\.md|STACK\.md|DESIGN\.md|STYLE\.md|\.\./shared|/work/shared")
    for folder in ("smmp", "plugins", "docs", "tests"):
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in (".py", ".md", ".toml") and path != Path(__file__):
                assert not pattern.search(path.read_text()), path.relative_to(ROOT)


def test_the_readme_python_example_runs_as_written():
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## From Python.*?```python\n(.*?)```", text, re.S).group(1)
    assert len(block.strip().splitlines()) <= 6
    scope: dict = {}
    exec(compile(block, "README.md", "exec"), scope)
    result = scope["result"]
    assert result.success, result.failure_reason
    assert [str(s.action) for s in result.steps] == ["pick-akr(door, handle)", "place-akr(door, opened)"]


def test_one_action_problem_in_one_line_and_it_cannot_be_changed():
    from smmp import Planner

    ap = Planner("kitchen_drawer").action_problem(0, start=(0.5, 0.3, 0.0))
    assert ap.action.verb == "pick-akr" and ap.problem.scene.grid is not None
    with pytest.raises(dataclasses.FrozenInstanceError):
        ap.problem.safety_distance = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        ap.problem = None
    assert np.array_equal(ap.problem.q_start[:3], [0.5, 0.3, 0.0])
