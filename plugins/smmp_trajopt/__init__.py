"""Trajectory optimisation for smmp (TrajOpt-style sequential convex optimisation).

The ``trajopt`` motion backend (:mod:`smmp_trajopt.backend`) builds the paper's trajectory
problem over the AKR waypoints and solves it with the core's SQP (:mod:`smmp.optim.sqp`) and
shared rows (:mod:`smmp.optim.rows`).
"""
