"""Registers the ``trajopt`` motion backend (entry point ``trajopt`` in group ``smmp``)."""

from __future__ import annotations

from smmp.components import Component, Param
from smmp.hookspecs import hookimpl
from smmp.limits import MAX_ATTEMPTS, MAX_COLLISION_SLOTS, MAX_SEGMENT_SAMPLES, MAX_WAYPOINTS

_D = None  # filled lazily from TrajOptSettings so defaults live in one place


def _defaults():
    global _D
    if _D is None:
        from smmp_trajopt.backend import TrajOptSettings

        _D = TrajOptSettings()
    return _D


def _factory(**params):
    from smmp_trajopt.backend import TrajOptBackend

    return TrajOptBackend(**params)


def _qp_solver_problem(name: str) -> str:
    from smmp.optim.sqp import qp_solver_problem

    return qp_solver_problem(name)


def params() -> tuple[Param, ...]:
    d = _defaults()
    kinds = "[base x/y, base yaw, arm, object]"
    return (
        Param("waypoints", "int", d.waypoints, "T, waypoints of the trajectory (authors: 30)", min=3, max=MAX_WAYPOINTS),
        Param("velocity_weights", "list[float]", list(d.velocity_weights), f"W_v diagonal per DoF kind {kinds}", lengths=(1, 4), min=0),
        Param("acceleration_weights", "list[float]", list(d.acceleration_weights), f"W_a diagonal per DoF kind {kinds}", lengths=(1, 4), min=0),
        Param("max_step", "list[float]", list(d.max_step), f"velocity limit per waypoint step {kinds} (m or rad)", lengths=(1, 4), min=0, min_open=True),
        Param("max_acceleration", "list[float]", list(d.max_acceleration), f"acceleration limit per step^2 {kinds}", lengths=(1, 4), min=0, min_open=True),
        Param("safety_distance", "float", d.safety_distance, "dist_safe of the collision hinge (m); <= 0: the problem's", max=1.0),
        Param("collision_margin", "float", d.collision_margin, "pairs closer than dist_safe + this get rows (m)", min=0, max=1.0),
        Param("collision_slots", "int", d.collision_slots, "K: collision rows per waypoint and per segment sample", min=0, max=MAX_COLLISION_SLOTS),
        Param("segment_samples", "int", d.segment_samples, "collision samples inside every segment (0: waypoints only)", min=0, max=MAX_SEGMENT_SAMPLES),
        Param("collision_weight", "float", d.collision_weight, "penalty weight of the collision rows", min=0, min_open=True),
        Param("chain_weight", "float", d.chain_weight, "penalty weight of the chain constraint rows", min=0, min_open=True),
        Param("goal_weight", "float", d.goal_weight, "penalty weight of pose-goal rows", min=0, min_open=True),
        Param("goal_fraction", "float", d.goal_fraction, "joint goals: final value within this fraction of the tolerance", min=0, max=1, min_open=True),
        Param("max_iterations", "int", d.max_iterations, "SQP convexifications per solve (authors: 100)", min=1, max=MAX_ATTEMPTS),
        Param("time_limit", "float", d.time_limit, "seconds per SQP solve (the action's time budget caps it)", min=0, min_open=True),
        Param("retries", "int", d.retries, "attempts per action, later ones from a perturbed initialisation (authors: 5)", min=1, max=MAX_ATTEMPTS),
        Param("retry_perturbation", "float", d.retry_perturbation, "amplitude of a retry's smooth random bump (m, rad)", min=0),
        Param("structured_retries", "bool", d.structured_retries,
              "attempts 2 and 3 turn the base yaw and the arm late / early before random bumps"),
        Param("refine_passes", "int", d.refine_passes, "re-solves after adding samples where the dense check collides", min=0, max=MAX_ATTEMPTS),
        Param("constraint_tolerance", "float", d.constraint_tolerance, "SQP feasibility tolerance", min=0, min_open=True),
        Param("trust_region", "float", d.trust_region, "initial trust region (m, rad)", min=0, min_open=True),
        Param("penalty_initial", "float", d.penalty_initial, "initial l1 penalty coefficient (authors: 10)", min=0, min_open=True),
        Param("qp_solver", "str", d.qp_solver, "QP of each convexification: piqp (interior point), osqp "
              "(ADMM, set up once and warm-started) or qpsolvers:NAME (any solver qpsolvers offers, "
              "e.g. qpsolvers:clarabel; pip install 'smmp[qp]')", validate=_qp_solver_problem),
    )


@hookimpl
def smmp_motion_backends():
    return [Component("motion_backend", "trajopt", _factory, params(),
                      summary="TrajOpt-style SQP over the AKR waypoints (l1 penalties, trust region; PIQP, OSQP or any qpsolvers solver)")]
