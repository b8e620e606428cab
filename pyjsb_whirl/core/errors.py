"""Errors a user can cause (bad input), as opposed to bugs.

The CLI turns a :class:`UserError` into one line on stderr and exit status 2;
as a :class:`ValueError` it is also what a Python caller expects from bad
arguments.
"""

#: the characters ``str.splitlines`` breaks at
LINE_BREAKS = "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"


def one_line(text: str) -> str:
    """``text`` with its line breaks escaped (``\\n``): a value quoted in a message may hold them."""
    return "".join(ch.encode("unicode_escape").decode("ascii") if ch in LINE_BREAKS else ch for ch in text)


class UserError(ValueError):
    """Bad input: an unknown or invalid parameter, a missing file, an untrimmable speed.

    The message is one line whatever it quotes (``--set "omega=<newline>"``).
    """

    def __init__(self, message: str = "") -> None:
        super().__init__(one_line(str(message)))
