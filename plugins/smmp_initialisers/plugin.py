"""Registers the built-in initialisers."""

from smmp.components import Component
from smmp.hookspecs import hookimpl

from smmp_initialisers.initialisers import Interpolated, Stationary


@hookimpl
def smmp_initialisers():
    return [
        Component("initialiser", "stationary", Stationary, summary="all waypoints at the start"),
        Component("initialiser", "interpolated", Interpolated, summary="joint-space line start -> goal"),
    ]
