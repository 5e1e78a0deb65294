"""A controller's IK that also keeps the arm inside a cell (``--cell``).

:class:`CellIK` wraps any controller: a frame the IK reaches but whose
solution takes the arm (tool point, elbow, wrist, ...: :mod:`stx.core.cell`)
out of the cell counts as out of reach, so the transfer fails with the
cell's report and ``--fit-workspace`` shrinks and shifts the path until it
fits the cell too (the IK-verdict search of :mod:`stx.core.fitting`, moving
towards the centre of the workspace inside the cell). The frames are kept
:data:`CLEARANCE` inside the cell's sides: the motion between them (the
retimed spline, the controller's joint moves between program points) strays
from them by a millimetre at most on the README's paths, and the program
itself is checked against the cell as written.

Units: metres.
"""

from __future__ import annotations

from stx.core.cell import Cell
from stx.core.errors import UnreachableError

#: Metres the IK's frames are kept inside every closed side of the cell.
CLEARANCE = 0.002


class CellIK:
    """``controller``'s IK, with frames that take the arm out of ``cell`` out of reach.

    Has the controller's ``platform``, ``ik(path, orientation=...,
    allow_unreachable=...)`` with the controller's report plus ``cell`` (the
    :class:`~stx.core.cell.CellReport` as a dict), ``reaches(path, orientation=...)``
    (the same verdict, sooner), and ``cell``.
    """

    def __init__(self, controller, cell: Cell, clearance: float = CLEARANCE):
        self.controller = controller
        self.platform = controller.platform
        self.cell = cell
        # the cell's verdict on a frame is on its joints alone: frame-wise if the IK is
        self.ik_is_frame_wise = getattr(controller, "ik_is_frame_wise", False)
        self.clearance = clearance

    def ik(self, path, orientation: str = "fixed", allow_unreachable: bool = False, **options):
        """``(JointTrajectory, report)`` as the controller's ``ik``; UnreachableError (with
        a ``report`` attribute) when frames leave the cell, unless ``allow_unreachable``.
        Frames out of the arm's reach are reported by the controller first."""
        joints, report = self.controller.ik(path, orientation=orientation,
                                            allow_unreachable=allow_unreachable, **options)
        if report["unreachable_count"]:
            return joints, report
        check = self.cell.check(self.platform, joints.positions, self.clearance)
        report = {**report, "cell": check.to_dict()}
        if check.ok:
            return joints, report
        report.update({"unreachable_count": check.outside,
                       "reachable_fraction": 1.0 - check.outside / check.frames,
                       "worst_distance": check.worst_distance,
                       "worst_frame": check.worst_frame})
        if not allow_unreachable:
            error = UnreachableError(check.message(suggest_fit=True))
            error.report = report
            raise error
        return joints, report

    def reaches(self, path, orientation: str = "fixed", **options) -> bool:
        """Whether :meth:`ik` reaches every frame of ``path`` inside the cell: the
        controller's own ``reaches`` first, when it has one (it may stop at the first
        frame out of the arm's reach, where ``ik`` would solve them all), then the cell
        on the IK's frames."""
        if hasattr(self.controller, "reaches") and \
                not self.controller.reaches(path, orientation=orientation, **options):
            return False
        _, report = self.ik(path, orientation=orientation, allow_unreachable=True, **options)
        return report["unreachable_count"] == 0
