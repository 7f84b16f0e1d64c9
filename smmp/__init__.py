"""smmp: Sequential Mobile Manipulation Planning on Augmented Kinematic Representations."""

__version__ = "0.1.0"
