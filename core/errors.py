"""The errors stx raises.

Every error a user can cause is an :class:`StxError`. The command line prints
its message as one line and exits with :attr:`StxError.exit_code`; Python
callers can catch the specific subclasses.
"""

from __future__ import annotations

import re


class StxError(Exception):
    """Base class of every error stx raises on purpose."""

    exit_code = 1


class InputError(StxError, ValueError):
    """Bad input: a file, an argument or an array that stx refuses.

    The message names where the problem is (file, line or frame) and what is
    wrong, in one line::

        13_17.amc:714: bone 'rhumerus' has 2 values, expected 3

    Parameters
    ----------
    reason : str
        What is wrong.
    source : str or path-like, optional
        The file (or argument) the input came from.
    line : int, optional
        1-based line number in ``source``.
    frame : int, optional
        Frame number, when the problem is a frame rather than a line.
    """

    exit_code = 2

    def __init__(self, reason: str, source=None, line: int | None = None,
                 frame: int | None = None):
        self.reason = _shortened(reason)
        self.source = None if source is None else str(source)
        self.line = line
        self.frame = frame
        super().__init__(self._format())

    def _format(self) -> str:
        where = self.source or ""
        if self.line is not None:
            where = f"{where}:{self.line}" if where else f"line {self.line}"
        if self.frame is not None:
            where = f"{where}: frame {self.frame}" if where else f"frame {self.frame}"
        return f"{where}: {self.reason}" if where else self.reason


#: A word (no white space) of a message longer than this is cut in the middle: a value
#: quoted from a broken file can be a megabyte of digits on one line.
LONGEST_WORD = 200


def _shortened(reason: str) -> str:
    """``reason`` with each word over LONGEST_WORD characters cut to its ends."""
    return re.sub(r"\S{%d,}" % (LONGEST_WORD + 1),
                  lambda m: f"{m[0][:60]}...({len(m[0])} characters)...{m[0][-20:]}", reason)


class ValidationError(InputError):
    """An array or value that does not satisfy a core type's contract."""


class LimitError(StxError):
    """A motion would exceed a joint, velocity, acceleration or workspace limit."""


class UnreachableError(StxError):
    """A Cartesian target lies outside the platform's workspace."""


class RegistrationError(StxError):
    """Registration failed or diverged (scale collapsed or exploded, too few inliers)."""


class PluginError(StxError):
    """A plugin is broken or two plugins conflict."""

    exit_code = 2
