"""Time-parameterisation of validated paths: when each waypoint is reached, within limits.

A plan ends as waypoints without time. :func:`time_parameterise` turns one action's
waypoints into a trajectory a controller can follow: a cubic spline through the waypoints
and through ``DENSIFY - 1`` evenly spaced points on each straight segment between them (a C2
path, so that bounded accelerations can follow it without stopping at every waypoint, and
one that stays within about a centimetre of the validated piecewise-linear path; the
validator accepts the timed samples too, see tests/test_timing.py) traversed as fast as
joint velocity and acceleration limits allow, by TOPP-RA
(``toppra``, time-optimal path parameterisation by reachability analysis; Pham & Pham,
IEEE T-RO 2018). The path is parameterised by the fractional waypoint index, the
validator's own convention (``smmp.validate.dense_samples``), so every sample records where
on the validated path it is; it starts and ends at rest.

Limits come from the compiled model of the action (``CompiledModel.velocity``: the robot's
base and arm limits and the object joints' URDF ``velocity``) and from
:func:`acceleration_limits`. Neither URDF nor our robot models declare accelerations, so a
joint without one gets ``velocity / ACCEL_RAMP_S``: it may reach its velocity limit from rest
in ``ACCEL_RAMP_S`` = 1 s. For the mobile UR5e that is 3.14 rad/s^2 per arm joint (URScript's
default ``movej`` acceleration is 1.4 rad/s^2, the arm's rated limits are higher), 5 m/s^2
and 5 rad/s^2 for the virtual base, 1 rad/s^2 for the door hinge. A robot model may declare
its own through an ``acceleration`` mapping (joint name -> limit), which takes precedence.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from smmp.errors import SmmpError
from smmp.motion import Trajectory

ACCEL_RAMP_S = 1.0  # s from rest to the velocity limit, for joints without an acceleration limit
UNLIMITED = 1e3  # stands in for an infinite limit (a joint without a URDF velocity)
DEFAULT_DT = 0.01  # s between exported samples (100 Hz)
DENSIFY = 8  # spline knots per waypoint segment: with 1, a spline bulged 3.6 cm off the door plan's chords; with 4, < 1 cm, but on a drawer plan 1 mm more off the chain than the validated path's 4.5 mm, past its 5 mm tolerance; with 8, within it
#: (spline end condition, TOPP-RA grid points per knot interval, fraction of the limits
#: planned with, how the acceleration constraint is discretised), tried in order until
#: TOPP-RA succeeds and the samples hold the limits (they are enforced at grid points only).
#: "not-a-knot" follows the waypoints most closely and times them best; "clamped" (zero
#: path tangent at the ends) is better conditioned where the former fails; grids much
#: denser than 20 per knot get badly conditioned. Last, collocation (constraints at the grid
#: points only, hence planned with smaller fractions of the limits too): on long, slow paths
#: (4 m of base travel over 30 waypoints), on a drawer pulled out at a steady rate and on
#: some plain reaches of the tissue_box plans, every interpolated attempt collapsed to "not
#: controllable" from one degenerate grid point even where standing still is feasible, and
#: collocation timed them (one within the limits only at 0.7 of them).
ATTEMPTS = tuple(("interpolation", bc, n, f) for bc in ("not-a-knot", "clamped")
                 for n, f in ((10, 0.98), (20, 0.98), (10, 0.9), (5, 0.8))) \
    + tuple(("collocation", bc, n, f) for bc in ("not-a-knot", "clamped")
            for n, f in ((10, 0.98), (20, 0.9), (10, 0.7), (10, 0.5)))


@dataclass(frozen=True)
class TimedTrajectory:
    """Samples of a timed trajectory, every ``dt`` seconds and at the end, from rest to rest.

    ``path_index[k]`` is where sample ``k`` lies on the geometric path, as a fractional
    waypoint index (0 at the first waypoint, ``len(waypoints) - 1`` at the last).
    Arrays are read-only.
    """

    joint_names: tuple[str, ...]
    times: np.ndarray  # (K,) s
    positions: np.ndarray  # (K, n)
    velocities: np.ndarray  # (K, n)
    accelerations: np.ndarray  # (K, n)
    path_index: np.ndarray  # (K,)

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    def to_dict(self) -> dict:
        """ROS ``trajectory_msgs/JointTrajectory`` shape: joint names and timed points."""
        points = []
        for t, q, v, a in zip(self.times, self.positions, self.velocities, self.accelerations):
            sec = int(np.floor(t))
            points.append({"positions": np.round(q, 9).tolist(), "velocities": np.round(v, 9).tolist(),
                           "accelerations": np.round(a, 9).tolist(),
                           "time_from_start": {"sec": sec, "nanosec": int(round((t - sec) * 1e9))}})
        return {"joint_names": list(self.joint_names), "points": points}


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def acceleration_limits(joint_names: Sequence[str], velocity: Sequence[float],
                        declared: Mapping[str, float] | None = None) -> np.ndarray:
    """Acceleration limit of each joint: ``declared[name]``, else ``velocity / ACCEL_RAMP_S``."""
    declared = declared or {}
    return np.array([float(declared.get(n, v / ACCEL_RAMP_S)) for n, v in zip(joint_names, velocity)])


def _finite(limits, n: int, what: str) -> np.ndarray:
    lim = np.asarray(limits, dtype=float).reshape(-1)
    if lim.shape != (n,):
        raise SmmpError(f"time parameterisation: {n} joints but {lim.size} {what} limits")
    if np.any(lim <= 0) or np.any(np.isnan(lim)):
        raise SmmpError(f"time parameterisation: {what} limits must be positive, got {lim.tolist()}")
    return np.minimum(lim, UNLIMITED)


def time_parameterise(trajectory: Trajectory, vel_limits, acc_limits, dt: float = DEFAULT_DT,
                      position_limits=None) -> TimedTrajectory:
    """Time-optimal traversal of ``trajectory``'s waypoints within symmetric joint limits.

    ``vel_limits`` and ``acc_limits`` hold one positive limit per joint, in the trajectory's
    joint order (infinite ones are capped at ``UNLIMITED``). With ``position_limits``
    (lower, upper), the samples are kept within them: the spline through waypoints that sit
    on a joint limit can bulge past it by a fraction of a millirad. Raises
    :class:`SmmpError` when TOPP-RA finds no parameterisation.
    """
    import toppra
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    W = np.asarray(trajectory.waypoints, dtype=float)
    names = tuple(trajectory.joint_names)
    if W.ndim != 2 or W.shape[1] != len(names) or len(W) < 2:
        raise SmmpError(f"time parameterisation: need at least 2 waypoints of {len(names)} joints, got {W.shape}")
    v = _finite(vel_limits, len(names), "velocity")
    a = _finite(acc_limits, len(names), "acceleration")
    if np.max(np.abs(W - W[0])) < 1e-12:  # nothing moves: no path to parameterise
        z = np.zeros((1, len(names)))
        return TimedTrajectory(names, _frozen([0.0]), _frozen(W[:1]), _frozen(z), _frozen(z), _frozen([0.0]))
    logging.getLogger("toppra").setLevel(logging.ERROR)  # failures are raised below
    knots = np.linspace(0.0, len(W) - 1.0, DENSIFY * (len(W) - 1) + 1)  # in waypoint units
    points = interpolate_waypoints(W, knots)
    code = "not tried"
    schemes = {"interpolation": constraint.DiscretizationType.Interpolation,
               "collocation": constraint.DiscretizationType.Collocation}
    for scheme, bc_type, per_knot, safety in ATTEMPTS:
        path = toppra.SplineInterpolator(knots, points, bc_type=bc_type)
        cons = [constraint.JointVelocityConstraint(np.column_stack([-safety * v, safety * v])),
                constraint.JointAccelerationConstraint(np.column_stack([-safety * a, safety * a]),
                                                       discretization_scheme=schemes[scheme])]
        grid = np.linspace(0.0, len(W) - 1.0, per_knot * (len(knots) - 1) + 1)
        solver = algo.TOPPRA(cons, path, gridpoints=grid, parametrizer="ParametrizeConstAccel")
        timed = solver.compute_trajectory(0.0, 0.0)
        if timed is None:
            code = solver.problem_data.return_code
            continue
        out = _sample(names, timed, dt, len(W), position_limits)
        # TOPP-RA enforces the limits at grid points; keep a timing that holds them between too
        if np.all(np.abs(out.velocities) <= v * 1.001) and np.all(np.abs(out.accelerations) <= a * 1.001):
            return out
        code = "limits exceeded between grid points"
    raise SmmpError(f"time parameterisation: TOPP-RA found no feasible timing ({code})")


def _sample(names, timed, dt: float, n_waypoints: int, position_limits=None) -> TimedTrajectory:
    T = float(timed.duration)
    ts = np.append(np.arange(0.0, T, dt), T) if T > 0 else np.array([0.0])
    if len(ts) > 1 and ts[-1] - ts[-2] < 1e-9:
        ts = ts[:-1]
    s = timed._eval_params(ts)[0]  # path positions of the constant-acceleration segments
    q = timed(ts)
    if position_limits is not None:
        q = np.clip(q, np.asarray(position_limits[0], dtype=float), np.asarray(position_limits[1], dtype=float))
    return TimedTrajectory(names, _frozen(ts), _frozen(q), _frozen(timed(ts, 1)),
                           _frozen(timed(ts, 2)), _frozen(np.clip(s, 0.0, n_waypoints - 1.0)))


def interpolate_waypoints(W: np.ndarray, index) -> np.ndarray:
    """Points of the piecewise-linear path through ``W`` at fractional waypoint ``index``
    (the validator's interpolation between waypoints)."""
    W = np.asarray(W, dtype=float)
    index = np.clip(np.asarray(index, dtype=float), 0.0, len(W) - 1.0)
    i = np.minimum(np.floor(index).astype(int), max(len(W) - 2, 0))
    a = (index - i)[:, None]
    return (1 - a) * W[i] + a * W[np.minimum(i + 1, len(W) - 1)]


def action_limits(compiled, robot=None) -> tuple[np.ndarray, np.ndarray]:
    """(velocity, acceleration) limits of a compiled AKR's joints, in its joint order."""
    vel = np.asarray(compiled.velocity, dtype=float)
    return vel, acceleration_limits(compiled.joint_names, vel, getattr(robot, "acceleration", None))
