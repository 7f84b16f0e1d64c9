"""Built-in scene families (door, drawer, cabinet_door, pick_place) for ``smmp generate``.

Each family samples a scene as data (:class:`smmp.families.SceneDraft`); the core writes,
loads and checks it. Numbers and ranges: docs/scene-families.md.
"""
