"""Sub-commands of the ``smmp`` CLI, one module each."""
