"""Errors a user can cause (bad input), as opposed to bugs.

The CLI turns a :class:`UserError` into one line on stderr and exit status 2;
as a :class:`ValueError` it is also what a Python caller expects from bad
arguments.
"""


class UserError(ValueError):
    """Bad input: an unknown or invalid parameter, a missing file, an untrimmable speed."""
