"""OMPL plugin: the ``rrt-connect`` motion backend and the ``rrtc`` method (SMMP+RC)."""
