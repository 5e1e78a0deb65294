"""What :meth:`~stx.plugins.transfer.Transfer.run` checks before any work: a source it
can transfer, and settings of the right kind and range that do not contradict each other.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError
from stx.core.recording import Recording
from stx.core.validation import is_real_number

ORIENTATIONS = ("source", "fixed", "free")
#: The longest source motion (seconds) a transfer takes: demonstrations and robot
#: programs run for minutes, while the retiming and the program grow with the
#: duration (a 2 h program to Baxter: 74 s and 1 GB here, a 100 MB playback file;
#: a 23 h one ran out of memory). Longer motions are split first.
LONGEST_SOURCE = 3600.0


def checked_options(recording: Recording, direct, goal, dictionary, orientation) -> str:
    """The orientation policy :meth:`Transfer.run` follows (its default resolved), or
    InputError for options that contradict each other or the source: before any work."""
    if direct and goal is not None:
        raise InputError("--goal needs the dictionary path (it moves the skill with DMPs); "
                         "drop --direct")
    if direct and dictionary is not None:
        raise InputError("a dictionary codes the dictionary path, which --direct skips")
    if direct and recording.coded is not None:
        raise InputError("a skill file is its codes, which --direct would skip: leave "
                         "--direct out", source=recording.source)
    has_orientations = recording.path.orientations is not None
    if orientation is None:
        return "source" if has_orientations else "fixed"
    if orientation not in ORIENTATIONS:
        raise InputError(f"orientation must be one of {', '.join(ORIENTATIONS)}, "
                         f"got {orientation!r}")
    if orientation == "source" and not has_orientations:
        raise InputError(f"{recording.source}: the source has no orientations; "
                         "use --orientation fixed or free")
    return orientation


def check_settings(*, direct, fit_workspace, nnz, tol_mm, speed_scale, goal, cell,
                   max_excursion=None) -> None:
    """InputError for a setting of :meth:`Transfer.run` of the wrong kind or range (a
    script's ``direct="false"`` would be true), before any work."""
    import numbers

    from stx.core.limits import MIN_SPEED_SCALE

    for name, flag in (("direct", direct), ("fit_workspace", fit_workspace)):
        if not isinstance(flag, (bool, np.bool_)):
            raise InputError(f"{name} must be True or False, got {flag!r}")
    if nnz is not None and tol_mm is not None:
        raise InputError("give either nnz or tol_mm (the coding budget), not both")
    if nnz is not None and not (isinstance(nnz, numbers.Integral) and not isinstance(nnz, bool)
                                and nnz >= 1):
        raise InputError(f"nnz (codes per window) must be a whole number >= 1, got {nnz!r}")
    if tol_mm is not None and not (is_real_number(tol_mm) and 0 < tol_mm <= 1000):
        raise InputError(f"tol_mm (the coding tolerance) must be in (0, 1000] millimetres, "
                         f"got {tol_mm!r}")
    if not (is_real_number(speed_scale) and MIN_SPEED_SCALE <= speed_scale <= 1):
        raise InputError(f"speed_scale must be a number in [{MIN_SPEED_SCALE:g}, 1], got "
                         f"{speed_scale!r}")
    if max_excursion is not None and not (is_real_number(max_excursion) and max_excursion > 0):
        raise InputError(f"max_excursion must be a positive number of metres (or None for no "
                         f"bound), got {max_excursion!r}")
    if goal is not None:
        try:
            point = np.asarray(goal, dtype=float)
        except (TypeError, ValueError):
            point = None
        if point is None or point.shape != (3,) or not np.isfinite(point).all():
            raise InputError(f"goal must be 3 finite numbers (metres in the target's base "
                             f"frame), got {goal!r}")
    if cell is not None:
        from stx.core.cell import Cell

        if not isinstance(cell, Cell):
            raise InputError(f"cell must be a stx.core.cell.Cell (Cell.parse(['z>=0'])), got "
                             f"{cell!r}")


def transferable(recording: Recording, clip) -> Recording:
    """``recording``, or InputError when it is too short or too long to transfer."""
    if len(recording.path) < 2:
        raise InputError(f"{len(recording.path)} frame: a motion to transfer needs at "
                         "least 2", source=clip)
    if recording.path.duration > LONGEST_SOURCE:
        raise InputError(f"the motion lasts {recording.path.duration:.0f} s; stx transfers "
                         f"at most {LONGEST_SOURCE:.0f} s (an hour) at once: split it",
                         source=clip)
    return recording
