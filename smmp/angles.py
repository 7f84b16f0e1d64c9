"""Angles: one convention wherever a yaw or a revolute joint value enters.

Headings are kept in (−π, π], the range of the virtual base's yaw joint, so a start yaw of
3.1416 (a user's π) becomes −3.14159… instead of a joint-limit violation of 7e-6 later on.
Intervals of headings (a region's ``yaw``) are compared modulo 2π.
"""

from __future__ import annotations

import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap(angle):
    """``angle`` in (−π, π] (a number, or each entry of a numpy array)."""
    if isinstance(angle, np.ndarray):
        return -turn(-angle)
    a = math.fmod(float(angle) + math.pi, TWO_PI)
    a = a + TWO_PI if a <= 0.0 else a
    return a - math.pi


def turn(delta):
    """The turn of least magnitude equal to ``delta`` modulo 2π, in [−π, π): the short way
    from one heading to another (``delta`` a number or a numpy array)."""
    return (delta + math.pi) % TWO_PI - math.pi


def within(angle: float, lo: float, hi: float, tol: float = 1e-9) -> bool:
    """Whether ``angle`` lies in the interval [lo, hi] modulo 2π (an interval at most 2π wide)."""
    if hi - lo >= TWO_PI - tol:
        return True
    return (float(angle) - lo + tol) % TWO_PI <= (hi - lo) + 2 * tol
