"""Trajectory optimisation for smmp (TrajOpt-style sequential convex optimisation).

:mod:`smmp_trajopt.sqp` is the robot-independent numerical core: a sequential convex
optimiser with l1 penalties, a trust region and one warm-started OSQP problem of fixed
sparsity, plus helpers that build the paper's smoothness objective and the hard linear
rows (velocity/acceleration limits, fixed waypoints). The motion backend component that
wires it to the AKR kinematics is added separately.
"""
