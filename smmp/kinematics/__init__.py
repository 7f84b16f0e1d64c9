"""Kinematic trees (our data model), URDF import, compilation to pinocchio, inversion."""
