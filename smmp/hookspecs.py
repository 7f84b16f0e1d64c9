"""Hook specifications: how a plugin tells smmp what it provides.

A plugin is any module registered under the entry-point group ``smmp`` that implements
some of these hooks with ``@smmp.hookspecs.hookimpl``. Each hook returns a list; the
registry collects the lists from all plugins. One hook per component kind keeps each
specification small and lets a plugin provide only what it has.
"""

from __future__ import annotations

import pluggy

PROJECT = "smmp"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


@hookspec
def smmp_task_planners() -> list:
    """Return :class:`smmp.components.Component` objects of kind ``task_planner``."""


@hookspec
def smmp_motion_backends() -> list:
    """Return components of kind ``motion_backend``: plan one motion problem."""


@hookspec
def smmp_initialisers() -> list:
    """Return components of kind ``initialiser``: an initial trajectory for a backend."""


@hookspec
def smmp_refiners() -> list:
    """Return components of kind ``refiner``: goal configurations for upcoming actions."""


@hookspec
def smmp_methods() -> list:
    """Return :class:`smmp.components.Method` objects: named stacks of components."""


@hookspec
def smmp_scene_families() -> list:
    """Return :class:`smmp.families.SceneFamily` objects: seeded scene generators for
    ``smmp generate`` and ``smmp compare --problems generated:FAMILY:N``."""


@hookspec
def smmp_presets() -> list:
    """Return :class:`smmp.presets.Preset` objects: named comparisons for
    ``smmp compare --preset NAME`` (stacks, problems, settings, trial count)."""


#: hook name -> component kind it provides
COMPONENT_HOOKS: dict[str, str] = {
    "smmp_task_planners": "task_planner",
    "smmp_motion_backends": "motion_backend",
    "smmp_initialisers": "initialiser",
    "smmp_refiners": "refiner",
}
