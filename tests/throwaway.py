"""Throwaway plugins for tests: a module laid out as a real installed distribution
(dist-info with an ``smmp`` entry point), found by every process that gets the folder on
``PYTHONPATH`` — the CLI, and the benchmark's worker processes."""

from __future__ import annotations

import textwrap
from pathlib import Path


def install_plugin(site: Path, source: str, module: str = "throwaway_smmp_plugin",
                   entry: str = "throwaway") -> dict[str, str]:
    """Write ``source`` as ``site/MODULE.py`` with its dist-info, as pip would; returns the
    environment to run smmp with."""
    (site / f"{module}.py").write_text(textwrap.dedent(source))
    dist = module.replace("_", "-")
    info = site / f"{module}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[smmp]\n{entry} = {module}\n")
    (info / "RECORD").write_text("")
    return {"PYTHONPATH": str(site)}
