"""Measure loading problems/door_corridor and building its AKRs (pick, and holding the handle).

Run: python docs/scripts/measure_problem_load.py  (numbers are reported in docs/problem-format.md)
"""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
import time
t0 = time.perf_counter()
from smmp.problem import load_problem
from smmp.kinematics.akr import build_akr, GraspedObject
from smmp.kinematics.se3 import inv
t1 = time.perf_counter()
p = load_problem(str(ROOT / "problems" / "door_corridor"))
t2 = time.perf_counter()
o = p.object("door"); g = o.grasps["handle"]; r = p.robot
static = [(ob.name, ob.shape, ob.pose) for ob in p.scene.obstacles.values()]
pick = build_akr(r.tree, r.ee_link, base=r.base, static=static, base_height=r.base_height)
t3 = time.perf_counter()
att = GraspedObject(tree=o.tree, root_pose=o.pose, joint_values=o.joints, grasped_link=g.link,
                    attachment=inv(g.pose), root_constraint=o.root)
place = build_akr(r.tree, r.ee_link, base=r.base, obj=att, static=static, base_height=r.base_height)
t4 = time.perf_counter()
print(f"imports {t1-t0:.3f} s, load_problem {1e3*(t2-t1):.1f} ms, pick AKR {1e3*(t3-t2):.1f} ms, place AKR (grasp handle) {1e3*(t4-t3):.1f} ms, nq={place.compiled.nq}, pairs={len(place.compiled.pair_names)}")
