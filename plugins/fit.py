"""``--fit-workspace`` for any robot: shrink and shift a registered path until the IK reaches it.

A controller may fit paths itself (the HP3JC's ``fit_workspace`` uses a
distance field of its workspace). For the others the search of
:mod:`stx.core.fitting` asks the controller's own IK, moving the path
towards the workspace's centre (the mean of the robot's potential-trajectory
tool points; with a cell, of those inside it), and where a controller's own
fit finds nothing. With a cell, the search starts from a controller's own
fit (which knows the reach, not the cell) and from the registration
(:func:`fit_into_cell`). :func:`fit_path` chooses. With a goal, the path's end,
:func:`fit_path_to_goal` first scales the path about the goal, which stays put
(:func:`fit_about_goal`), and falls back to :func:`fit_path` (which moves the
goal) only where nothing about the goal fits, saying why (:func:`goal_unkept`).

Units: metres.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import UnreachableError
from stx.core.fitting import STEPS, IKFit, Reach, workspace_centre
from stx.core.fitting import fit_by_ik as search
from stx.core.sim3 import Sim3

#: Metres the push out of a cell's sides goes past them: a path moved exactly onto a side
#: would be in or out by rounding.
PUSH_MARGIN = 1e-6
#: The share of a goal's fit the progress bar gives the search about the goal (a few
#: dozen IK questions), the rest the fit that moves it, where that search finds nothing.
GOAL_SHARE = 0.2


def fit_path(controller, solver, path, registered, transform: Sim3, orientation: str,
             before: dict | None = None, progress=None):
    """``(adjusted Sim3, fit report)`` for ``--fit-workspace``.

    ``solver`` is ``controller`` itself, or a :class:`~stx.plugins.cell_ik.CellIK` of it
    with a cell. Without a cell a controller's own ``fit_workspace`` goes first and
    :func:`fit_by_ik` is asked only if it finds nothing; with a cell,
    :func:`fit_into_cell`; a controller without its own fit gets :func:`fit_by_ik`.
    ``path`` is the source path, ``registered`` maps a Sim3 to it in the robot's frame.
    """
    if hasattr(controller, "fit_workspace"):
        if solver is not controller:
            return fit_into_cell(solver, path, registered, transform, orientation, before,
                                 progress)
        try:
            return controller.fit_workspace(path, transform, orientation, progress=progress)
        except UnreachableError as own:  # the IK's own verdicts may still find a fit
            try:
                return fit_by_ik(solver, registered, transform, orientation, before, progress)
            except UnreachableError:
                raise UnreachableError(f"{own}; nor does bisection with the IK find one") \
                    from None
    return fit_by_ik(solver, registered, transform, orientation, before, progress)


def fit_by_ik(controller, registered, transform: Sim3, orientation: str,
              before: dict | None = None, progress=None) -> tuple[Sim3, IKFit]:
    """``(adjusted Sim3, IKFit)`` such that the IK reaches every frame of ``registered(T)``.

    ``registered`` maps a source-to-robot Sim3 to the path in the robot's
    frame (CartesianPath); ``controller.ik(path, orientation=...,
    allow_unreachable=True)`` must report ``unreachable_count`` and
    ``worst_distance``, and ``controller.reaches(path, orientation=...)``,
    if the controller has it, answers whether it reaches every frame
    (faster: it may stop at the first it cannot). The path moves towards the
    workspace's centre, inside ``controller.cell`` if it has one (a
    :class:`~stx.plugins.cell_ik.CellIK`). ``before``: the IK's report
    on ``registered(transform)``, if the caller has it; ``progress(fraction)``
    is told how far the search is. Raises
    UnreachableError if even the smallest path at the workspace centre is
    out of reach.
    """
    solve, reaches, hint = _questions(controller, orientation)
    known = _reach(len(registered(transform)), before) if _usable(before) else None
    cell = getattr(controller, "cell", None)
    name = controller.platform.name
    centres = [workspace_centre(controller.platform, cell)]
    into = None
    if cell is not None:
        into = f"{name}'s workspace inside the cell ({cell.describe()})"
        # straight out of the sides the path crosses, too (up from a floor): the centre
        # of the workspace may lie far to the side of where the path only needs to rise
        points = registered(transform).positions
        push = cell.shrunk(getattr(controller, "clearance", 0.0) + PUSH_MARGIN).push(points)
        if push.any():
            centres.append(points.mean(axis=0) + push)
    return search(solve, registered, transform, np.array(centres), name, hint, reaches, known,
                  progress, into, frame_wise=getattr(controller, "ik_is_frame_wise", False))


def fit_path_to_goal(controller, solver, path, registered, transform: Sim3,
                     orientation: str, goal, before: dict | None = None, progress=None):
    """``(adjusted Sim3, fit report, reason)`` for ``--fit-workspace`` with a goal.

    The path, whose end ``registered(transform)`` puts at ``goal`` (3,) metres in the
    robot's base frame, is scaled about the goal (:func:`fit_about_goal`); ``reason``
    is then None. Where no scale about it fits, :func:`fit_path` moves the path, the
    goal with it, and ``reason`` says why the goal could not stay (:func:`goal_unkept`).
    Arguments as for :func:`fit_path`.
    """
    try:
        sim, fit = fit_about_goal(solver, registered, transform, orientation, goal, before,
                                  _span(progress, 0.0, GOAL_SHARE))
        if progress is not None:
            progress(1.0)
        return sim, fit, None
    except UnreachableError:
        reason = goal_unkept(controller, solver, registered(transform), orientation, goal)
    sim, fit = fit_path(controller, solver, path, registered, transform, orientation, before,
                        _span(progress, GOAL_SHARE, 1.0))
    return sim, fit, reason


def fit_about_goal(solver, registered, transform: Sim3, orientation: str, goal,
                   before: dict | None = None, progress=None) -> tuple[Sim3, IKFit]:
    """``(adjusted Sim3, IKFit)``: ``transform`` followed by the scaling about ``goal``
    (3,) metres, robot base frame, ``x -> goal + alpha (x - goal)``, with the largest
    ``alpha`` in (0, 1] (bisection on the solver's own verdicts, :func:`stx.core.fitting.
    fit_by_ik` with a pivot) at which ``solver`` (the controller, or a CellIK) reaches
    every frame of ``registered(T)``. The IKFit's ``shift`` (m) is the translation that
    implies about the path's centroid, ``(1 - alpha) (goal - centroid)``. Raises
    UnreachableError where no ``alpha`` fits."""
    solve, reaches, hint = _questions(solver, orientation)
    known = _reach(len(registered(transform)), before) if _usable(before) else None
    cell = getattr(solver, "cell", None)
    name = solver.platform.name
    into = None if cell is None else f"{name}'s workspace inside the cell ({cell.describe()})"
    goal = np.asarray(goal, dtype=float)
    return search(solve, registered, transform, goal, name, hint, reaches, known, progress,
                  into, frame_wise=getattr(solver, "ik_is_frame_wise", False), pivot=goal,
                  pivot_name="the goal")


def goal_unkept(controller, solver, as_registered, orientation: str, goal) -> str:
    """Why no path scaled about ``goal`` (3,) metres fits, in words: the goal itself is
    out of the arm's reach or outside the cell, the arm cannot reach it inside the cell,
    or it reaches the goal but no path scaled about it. Asked of the goal as the path's
    end frame (:func:`goal_frame` of ``as_registered``, the CartesianPath in the robot's
    frame)."""
    at_goal = goal_frame(as_registered, orientation, goal)
    name = controller.platform.name
    with_tool = "" if orientation == "free" else f" with the {orientation} tool orientation"
    cell = getattr(solver, "cell", None)
    clearance = getattr(solver, "clearance", 0.0)
    reasons = []
    if cell is not None and not cell.shrunk(clearance).contains(at_goal.positions[0]):
        kept = f", kept {clearance * 1000:g} mm inside" if clearance else ""
        reasons.append(f"outside the cell ({cell.describe()}{kept})")
    if not _solved(controller, at_goal, orientation):
        reasons.append(f"out of {name}'s reach{with_tool}")
    if reasons:
        return "the goal itself is " + " and ".join(reasons)
    inside = "" if cell is None else f" inside the cell ({cell.describe()})"
    if cell is not None and not _solved(solver, at_goal, orientation):
        return f"{name} cannot reach the goal{with_tool}{inside}"
    return (f"{name} reaches the goal{with_tool}{inside}, but not the path scaled about it "
            f"by any factor tried (down to 1/{2 ** STEPS})")


def goal_frame(as_registered, orientation: str, goal):
    """The one-frame CartesianPath at ``goal`` (3,) metres with the tool orientation
    the end of ``as_registered`` asks for: its last frame's, or with ``fixed`` (one
    orientation held throughout, taken from a path's start where a controller takes
    it from the path) its first frame's."""
    end = 0 if orientation == "fixed" else -1
    rotations = as_registered.orientations
    return as_registered.replace(
        t=as_registered.t[-1:], positions=np.asarray(goal, dtype=float)[None],
        orientations=None if rotations is None else rotations[end][None],
        landmarks={}, posture=None)


def _span(progress, start: float, end: float):
    """``progress(fraction)`` told of a part of the work as the span [start, end] of it."""
    return None if progress is None else (lambda f: progress(start + f * (end - start)))


def _solved(solver, path, orientation: str) -> bool:
    """Whether ``solver``'s IK reaches every frame of ``path``."""
    return solver.ik(path, orientation=orientation, allow_unreachable=True)[1][
        "unreachable_count"] == 0


def _questions(solver, orientation: str):
    """``(solve, reaches, hint)`` for :func:`stx.core.fitting.fit_by_ik` from ``solver``'s
    IK (``reaches`` None where it has no ``reaches`` of its own)."""
    def solve(path) -> Reach:
        return _reach(len(path), solver.ik(path, orientation=orientation,
                                           allow_unreachable=True)[1])

    def reaches(path) -> bool:
        return solver.reaches(path, orientation=orientation)

    hint = "" if orientation == "free" else (
        f" with the {orientation} tool orientation; --orientation free leaves it open")
    return solve, reaches if hasattr(solver, "reaches") else None, hint


def fit_into_cell(solver, path, registered, transform: Sim3, orientation: str,
                  before: dict | None = None, progress=None) -> tuple[Sim3, IKFit]:
    """``(adjusted Sim3, IKFit)`` for a :class:`~stx.plugins.cell_ik.CellIK` ``solver``
    whose controller has its own ``fit_workspace`` (which knows the reach, not the
    cell): :func:`fit_by_ik` with the cell from that fit and from the registration
    itself; the larger scale wins. The IKFit is the whole adjustment, relative to
    ``registered(transform)`` and its centroid; ``before`` as for :func:`fit_by_ik`."""
    def part(offset):
        return None if progress is None else (lambda f: progress(offset + f / 3))

    starts = [transform]
    try:
        starts.insert(0, solver.controller.fit_workspace(path, transform, orientation,
                                                         progress=part(0.0))[0])
    except UnreachableError:
        pass
    fits, failure = [], None
    for k, start in enumerate(starts):
        try:
            fits.append(fit_by_ik(solver, registered, start, orientation, None,
                                  part((k + 1) / 3)))
        except UnreachableError as exc:
            failure = exc
    if not fits:
        raise failure
    sim, fit = max(fits, key=lambda f: f[0].scale)
    centroid = registered(transform).positions.mean(axis=0)
    alpha = sim.scale / transform.scale
    shift = sim.translation - alpha * transform.translation - (1.0 - alpha) * centroid
    if not _usable(before):
        before = solver.ik(registered(transform), orientation=orientation,
                           allow_unreachable=True)[1]
    return sim, IKFit(alpha, np.asarray(shift, dtype=float), centroid, sim,
                      _reach(fit.before.frames, before), fit.after, fit.into)


def _usable(report) -> bool:
    """Whether ``report`` is an IK report with the counts a :class:`Reach` needs."""
    return isinstance(report, dict) and {"unreachable_count", "worst_distance"} <= set(report)


def _reach(frames: int, report: dict) -> Reach:
    """The :class:`Reach` of an IK report on a path of ``frames`` frames."""
    return Reach(frames, int(report["unreachable_count"]), float(report["worst_distance"]))
