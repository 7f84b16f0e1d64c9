"""``smmp plugins``: list every registered component and method."""

from __future__ import annotations

import json

from smmp.components import KINDS
from smmp.registry import default_registry


def register(sub) -> None:
    p = sub.add_parser("plugins", help="list registered components (kind, name, plugin, parameters)",
                       description="List every component and method provided by installed plugins.")
    p.add_argument("--json", action="store_true", help="print as JSON")
    p.set_defaults(func=run)


def listing(reg=None) -> dict:
    reg = reg or default_registry()
    comps = []
    for kind in KINDS:
        for comp in sorted(reg.components[kind].values(), key=lambda c: c.name):
            comps.append({
                "kind": kind, "name": comp.name, "plugin": comp.plugin, "summary": comp.summary,
                "available": comp.available, "unavailable": comp.unavailable, "unused": list(comp.unused),
                "params": [{"name": p.name, "type": p.type, "default": _plain(p.default), "help": p.help,
                            "allowed": p.range_text()}
                           for p in comp.params],
            })
    methods = [{
        "name": m.name, "plugin": m.plugin, "summary": m.summary,
        "stack": {k: {"name": c.name, "params": {n: _plain(v) for n, v in c.params.items()}}
                  for k, c in m.choices.items()},
    } for m in sorted(reg.methods.values(), key=lambda m: m.name)]
    families = [{"name": f.name, "plugin": f.plugin, "summary": f.summary}
                for f in sorted(reg.families.values(), key=lambda f: f.name)]
    presets = [{"name": p.name, "plugin": p.plugin, "summary": p.summary, "problems": list(p.problems),
                "stacks": {n: dict(d) for n, d in p.stacks.items()}, "trials": p.trials, "settings": dict(p.settings)}
               for p in sorted(reg.presets.values(), key=lambda p: p.name)]
    return {"components": comps, "methods": methods, "families": families, "presets": presets}


def _plain(value):
    return list(value) if isinstance(value, tuple) else value


def run(args) -> int:
    data = listing()
    if args.json:
        print(json.dumps(data, indent=2))
        return 0
    for comp in data["components"]:
        print(f"{comp['kind']:<15} {comp['name']:<20} [{comp['plugin']}]  {comp['summary']}")
        if not comp["available"]:
            print(f"{'':<17}UNAVAILABLE: {comp['unavailable']}")
        if comp["unused"]:
            print(f"{'':<17}does not use the stack's {', '.join(comp['unused'])}")
        for p in comp["params"]:
            print(f"{'':<17}{p['name']} ({p['type']}) = {p['default']!r}  {p['help']}  [allowed: {p['allowed']}]")
    for m in data["methods"]:
        parts = ", ".join(f"{k}={c['name']}" for k, c in m["stack"].items())
        print(f"{'method':<15} {m['name']:<20} [{m['plugin']}]  {m['summary']}")
        print(f"{'':<17}{parts}")
    for f in data["families"]:
        print(f"{'scene_family':<15} {f['name']:<20} [{f['plugin']}]  {f['summary']}")
    for p in data["presets"]:
        print(f"{'preset':<15} {p['name']:<20} [{p['plugin']}]  {p['summary']}")
        print(f"{'':<17}problems {', '.join(p['problems'])}; {p['trials']} trials; settings {p['settings']}; "
              f"stacks {', '.join(p['stacks'])}")
    if not data["components"] and not data["methods"] and not data["families"]:
        print("no plugins installed")
    return 0
