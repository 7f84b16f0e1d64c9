"""Named comparisons (``smmp compare --preset NAME``): which stacks on which problems, with
which planning settings and how many trials — an experiment of the paper, or a user's, in
one word.

Presets come from plugins (hook ``smmp_presets``), like methods: the core names none. A
preset's stacks are written as stack files are (a table per component kind, or a method
with overrides), so ``smmp plugins`` and the stack checks apply to them unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, Mapping

from smmp.actions import PlanningSettings


@dataclass(frozen=True)
class Preset:
    """``stacks``: table name -> stack-file contents (``{"method": "akr", "refiner": {...}}``);
    ``settings``: fields of :class:`~smmp.actions.PlanningSettings` that differ from the
    defaults; ``trials``: seeded starts per problem unless ``--trials`` says otherwise."""

    name: str
    summary: str
    problems: tuple[str, ...]
    stacks: Mapping[str, Mapping[str, Any]]
    trials: int = 30
    settings: Mapping[str, Any] = field(default_factory=dict)
    plugin: str = ""  # filled in by the registry

    def __post_init__(self) -> None:
        known = {f.name for f in fields(PlanningSettings)}
        unknown = set(self.settings) - known
        if unknown:
            raise ValueError(f"preset {self.name!r}: unknown planning settings {sorted(unknown)}; known: {sorted(known)}")
        if not self.stacks or not self.problems or self.trials < 1:
            raise ValueError(f"preset {self.name!r}: needs stacks, problems and a positive trial count")
