"""Named planning stacks (methods) built from the built-in components."""
