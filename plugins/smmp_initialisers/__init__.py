"""Built-in trajectory initialisers (paper appendix "Trajectory Initialization")."""
