"""Registers the built-in scene families through the ``smmp_scene_families`` hook."""

from smmp.families import SceneFamily
from smmp.hookspecs import hookimpl

from smmp_scenes import articulated, pick_place


@hookimpl
def smmp_scene_families():
    return [
        SceneFamily("door", "a hinged door in a wall (either hand, push or pull, corridor or open wall)",
                    articulated.door),
        SceneFamily("drawer", "a drawer in a cabinet facing any of four directions, in a run or free-standing",
                    articulated.drawer),
        SceneFamily("cabinet_door", "the door of a wall-hung cabinet, hinged on either side", articulated.cabinet_door),
        SceneFamily("pick_place", "a box or cylinder carried from one table to another, grasped from the top or side",
                    pick_place.pick_place),
    ]
