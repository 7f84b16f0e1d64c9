"""Errors a user can cause.

Anything raised as :class:`SmmpError` is reported by the CLI as one line (no traceback)
with exit status 2, so its message must name the file, field or value at fault.
"""


class SmmpError(Exception):
    """A problem with the user's input: bad file, unknown name, wrong value."""

