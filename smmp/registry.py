"""The plugin registry: loads entry points of group ``smmp`` and indexes what they provide.

The core never imports a plugin by name; everything arrives through pluggy.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Iterable

import pluggy

from smmp import hookspecs
from smmp.components import KINDS, Choice, Component, Method, with_plugin
from smmp.errors import SmmpError

if TYPE_CHECKING:  # types only
    from smmp.families import SceneFamily
    from smmp.presets import Preset


class Registry:
    """Components and methods by kind and name, as provided by the loaded plugins."""

    def __init__(self, pm: pluggy.PluginManager):
        self.pm = pm
        self.components: dict[str, dict[str, Component]] = {k: {} for k in KINDS}
        self.methods: dict[str, Method] = {}
        self.families: dict = {}  # name -> smmp.families.SceneFamily
        for hook_name, kind in hookspecs.COMPONENT_HOOKS.items():
            for plugin_name, items in self._call(hook_name):
                for comp in items:
                    if comp.kind != kind:
                        raise SmmpError(
                            f"plugin {plugin_name!r}: {hook_name} returned {comp.name!r} of kind {comp.kind!r}"
                        )
                    self._add(self.components[kind], with_plugin(comp, plugin_name), plugin_name)
        for plugin_name, items in self._call("smmp_methods"):
            for method in items:
                self._add(self.methods, with_plugin(method, plugin_name), plugin_name)
        for plugin_name, items in self._call("smmp_scene_families"):
            for family in items:
                self._add(self.families, with_plugin(family, plugin_name), plugin_name)
        self.presets: dict = {}  # name -> smmp.presets.Preset
        for plugin_name, items in self._call("smmp_presets"):
            for preset in items:
                self._add(self.presets, with_plugin(preset, plugin_name), plugin_name)
        self._distributions = {pm.get_name(plugin): f"{dist.project_name} {dist.version}"
                               for plugin, dist in pm.list_plugin_distinfo()}

    def _call(self, hook_name: str) -> Iterable[tuple[str, list]]:
        hook = getattr(self.pm.hook, hook_name)
        for impl in hook.get_hookimpls():
            yield impl.plugin_name, list(impl.function() or [])

    @staticmethod
    def _add(table: dict, item, plugin_name: str) -> None:
        if item.name in table:
            other = table[item.name].plugin
            raise SmmpError(f"plugins {other!r} and {plugin_name!r} both provide {item.name!r}")
        table[item.name] = item

    def distribution(self, plugin_name: str) -> str:
        """``NAME VERSION`` of the installed distribution that provides plugin ``plugin_name``
        ("" for a plugin registered directly, as tests do)."""
        return self._distributions.get(plugin_name, "")

    def component(self, kind: str, name: str, where: str = "") -> Component:
        table = self.components[kind]
        if name not in table:
            allowed = ", ".join(sorted(table)) or "(none installed)"
            prefix = f"{where}: " if where else ""
            raise SmmpError(f"{prefix}unknown {kind} {name!r}; allowed: {allowed}")
        return table[name]

    def method(self, name: str, where: str = "") -> Method:
        return _lookup(self.methods, "method", name, where)

    def family(self, name: str, where: str = "") -> "SceneFamily":
        return _lookup(self.families, "scene family", name, where)

    def preset(self, name: str, where: str = "") -> "Preset":
        return _lookup(self.presets, "preset", name, where)

    def create(self, kind: str, choice: Choice, where: str = ""):
        """Instantiate the component ``choice`` names, with validated parameters."""
        comp = self.component(kind, choice.name, where)
        return comp.create(choice.params, where or f"{kind} {choice.name}")


def _lookup(table: dict, what: str, name: str, where: str):
    """``table[name]``, or a one-line error listing what is allowed."""
    if name not in table:
        allowed = ", ".join(sorted(table)) or "(none installed)"
        prefix = f"{where}: " if where else ""
        raise SmmpError(f"{prefix}unknown {what} {name!r}; allowed: {allowed}")
    return table[name]


def make_plugin_manager(load_entry_points: bool = True, plugins: Iterable = ()) -> pluggy.PluginManager:
    pm = pluggy.PluginManager(hookspecs.PROJECT)
    pm.add_hookspecs(hookspecs)
    if load_entry_points:
        pm.load_setuptools_entrypoints(hookspecs.PROJECT)
    for plugin in plugins:
        pm.register(plugin)
    return pm


@functools.cache
def default_registry() -> Registry:
    """The registry of every installed plugin (entry-point group ``smmp``), loaded once."""
    return Registry(make_plugin_manager())
