"""Built-in task planners for smmp: Unified Planning engines (Fast Downward, ENHSP)."""
