"""Registers smmp's task planners (entry point ``taskplan`` in group ``smmp``)."""

from __future__ import annotations

import importlib.util
import shutil

from smmp.components import Component, Param
from smmp.hookspecs import hookimpl

from smmp_taskplan.engine import GROUNDING

#: Fast Downward's aliases and portfolios (its driver/aliases.py), so a typo is refused
#: naming [task_planner].alias instead of ending in the engine's INTERNAL_ERROR.
FD_ALIASES = ("lama", "lama-first", "seq-opt-bjolp", "seq-opt-lmcut", "seq-sat-fd-autotune-1",
              "seq-sat-fd-autotune-2", "seq-sat-lama-2011", "seq-opt-fdss-1", "seq-opt-fdss-2",
              "seq-opt-merge-and-shrink", "seq-sat-fdss-1", "seq-sat-fdss-2", "seq-sat-fdss-2014",
              "seq-sat-fdss-2018", "seq-sat-fdss-2023")

_COMMON = (
    Param("timeout", "float", 60.0, "time limit per call in seconds (parsing to search)",
          min=0, min_open=True),
    Param("grounding", "str", "auto",
          "auto: ground in UP first when the problem has disjunctions or equalities; up: always; engine: never",
          choices=GROUNDING),
    Param("validate", "bool", True, "check the plan with UP's sequential plan validator"),
)


def lapkt_missing() -> str:
    """"" when LAPKT and its front end can be imported, else which modules are missing and how to install them."""
    from smmp_taskplan.lapkt_search import INSTALL, MODULES

    missing = [m for m in MODULES if importlib.util.find_spec(m) is None]
    return f"needs the Python package(s) {', '.join(missing)}: {INSTALL}" if missing else ""


def enhsp_available() -> bool:
    """ENHSP needs the up-enhsp package and a Java (17+) runtime."""
    return importlib.util.find_spec("up_enhsp") is not None and shutil.which("java") is not None


@hookimpl
def smmp_task_planners() -> list:
    from smmp_taskplan import planners

    out = [Component(
        kind="task_planner", name="fast-downward", factory=planners.fast_downward,
        summary="Fast Downward through Unified Planning (default: lama-first)",
        params=(
            Param("alias", "str", "lama-first", "Fast Downward alias, e.g. lama-first, seq-opt-lmcut",
                  choices=FD_ALIASES),
            Param("search_config", "str", "",
                  "Fast Downward search string, e.g. 'lazy_greedy([ff()], preferred=[ff()])'; overrides alias"),
        ) + _COMMON,
    )]
    from smmp_taskplan.lapkt_search import BFWS_VARIANTS, SEARCHES

    out.append(Component(
        kind="task_planner", name="siw-bfsf", factory=planners.lapkt,
        summary="LAPKT (Python API): the paper's SIW+ then BFS(f); also BFWS, BFS(f), SIW, SIW+",
        params=(
            Param("search", "str", "siw-bfsf",
                  "siw-bfsf: SIW+, then BFS(f) if SIW+ fails; bfws; bfsf: BFS(f) alone; siw; siw+",
                  choices=tuple(SEARCHES)),
            Param("bfws", "str", "BFWS-f5", "BFWS variant when search = bfws", choices=BFWS_VARIANTS),
            Param("iw_bound", "int", None, "width bound of SIW/SIW+ (default: LAPKT's, 1 for siw-bfsf, 2 for siw)",
                  min=1, max=64),
            Param("max_novelty", "int", None, "novelty bound of BFS(f)/BFWS (default: LAPKT's, 2)", min=1, max=64),
        ) + _COMMON,
        unavailable=lapkt_missing(),
    ))
    if enhsp_available():
        out.append(Component(
            kind="task_planner", name="enhsp", factory=planners.enhsp,
            summary="ENHSP through Unified Planning (needs Java 17+)",
            params=(Param("options", "str", "", "extra ENHSP command-line options, e.g. '-h hadd -s gbfs'"),)
            + _COMMON,
        ))
    return out
