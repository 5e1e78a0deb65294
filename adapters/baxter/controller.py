"""Baxter's controller: IK, retiming, playback files (the ``stx_controllers`` hook).

Pipeline for a Cartesian path in Baxter's ``base`` frame::

    ik(path) -> joint waypoints -> retime within the limits (100 Hz)
             -> write(.csv playback file | .json ROS JointTrajectory)

and ``read`` turns either file back into the right arm's trajectory, which is
what ``stx verify OUT.csv --to baxter`` checks.
"""

from __future__ import annotations

from pathlib import Path

from stx.core.cell import check_program
from stx.core.errors import InputError
from stx.core.path import CartesianPath
from stx.core.trajectory import JointTrajectory

from .ik import BaxterIK, IKResult
from .playback import parse_playback, write_playback
from .ros_json import looks_like_ros_json, read_ros_json, write_ros_json


class BaxterController:
    """Drives a :class:`~stx.adapters.baxter.BaxterRightArm` instance.

    Parameters
    ----------
    platform : BaxterRightArm
    """

    platform_name = "baxter"
    formats = (".csv", ".json")
    #: write() takes ``cell=`` and checks the motion between the samples against it
    checks_cell = True

    def __init__(self, platform):
        self.platform = platform
        self._ik = None

    @property
    def ik_solver(self) -> BaxterIK:
        if self._ik is None:
            self._ik = BaxterIK(self.platform)
        return self._ik

    def ik(self, path: CartesianPath, orientation: str = "free", elbow="auto",
           fixed_rotation=None, start=None, allow_unreachable: bool = False) -> IKResult:
        """Joint waypoints for ``path`` (metres, Baxter's base frame).

        Returns ``IKResult(trajectory, report)`` (it unpacks as a pair); the
        trajectory keeps the path's time stamps and has no velocities (retime
        it). See :meth:`BaxterIK.solve` for the arguments and the report.
        """
        return self.ik_solver.solve(path, orientation=orientation, elbow=elbow,
                                    fixed_rotation=fixed_rotation, start=start,
                                    allow_unreachable=allow_unreachable)

    def reaches(self, path: CartesianPath, orientation: str = "free", elbow="auto",
                fixed_rotation=None, start=None) -> bool:
        """Whether :meth:`ik` reaches every frame of ``path``; stops at the first it cannot
        (:meth:`BaxterIK.reaches`), which is what ``--fit-workspace``'s search asks."""
        return self.ik_solver.reaches(path, orientation=orientation, elbow=elbow,
                                      fixed_rotation=fixed_rotation, start=start)

    def retime(self, waypoints: JointTrajectory, limits=None, rate_hz: float | None = None,
               pace: bool = True):
        """The waypoints retimed within ``limits`` (the platform's by default),
        sampled at ``rate_hz`` (the controller's 100 Hz by default). With
        ``pace`` the motion follows the waypoints' time stamps where the
        limits allow, else it is as fast as they allow."""
        from stx.core.retiming.demonstration import retime_demonstration

        retimed, _ = retime_demonstration(waypoints, limits or self.platform.limits, pace=pace)
        return retimed.to_trajectory(rate_hz or self.platform.controller_rate)

    def solve(self, path: CartesianPath, orientation: str = "free", elbow="auto",
              limits=None, rate_hz: float | None = None, **options) -> JointTrajectory:
        """IK then retiming: a limit-respecting trajectory sampled at ``rate_hz``."""
        trajectory, _ = self.ik(path, orientation=orientation, elbow=elbow, **options)
        return self.retime(trajectory, limits, rate_hz)

    def write(self, trajectory: JointTrajectory, destination, cell=None, **options) -> list:
        """Write ``trajectory`` by the destination's suffix; returns ``[path]``.

        ``.csv``: the playback file (options ``left`` (7 rad, the left arm's
        pose), ``left_gripper``, ``right_gripper`` (percent)). ``.json``: the
        ROS JointTrajectory (option ``indent``). LimitError beyond the limits,
        or when the motion between the samples (joints linear) takes the arm
        out of ``cell`` (a :class:`~stx.core.cell.Cell`), and nothing is written.
        """
        destination = Path(destination)
        self.check_destination(destination)
        check_program(self.platform, trajectory.positions, cell, "sample")
        if destination.suffix.lower() == ".csv":
            return [write_playback(trajectory, destination, self.platform, **options)]
        return [write_ros_json(trajectory, destination, self.platform, **options)]

    def check_destination(self, destination, **options) -> None:
        """InputError now if :meth:`write` would refuse ``destination`` (its suffix, or an
        option the format does not take)."""
        suffix = Path(destination).suffix.lower()
        if suffix not in self.formats:
            raise InputError(f"Baxter writes {' or '.join(self.formats)} files, not "
                             f"{suffix or 'no suffix'!r}", source=destination)
        allowed = {".csv": {"left", "left_gripper", "right_gripper"}, ".json": {"indent"}}[suffix]
        unknown = sorted(set(options) - allowed)
        if unknown:
            raise InputError(f"a Baxter {suffix} program takes no option {', '.join(unknown)}",
                             source=destination)

    def read(self, file) -> JointTrajectory:
        """The right arm's trajectory from a playback CSV or a trajectory JSON
        (chosen by content). Bad files raise InputError with file and line."""
        return self.read_located(file)[0]

    def read_located(self, file):
        """``(trajectory, where)``: :meth:`read`'s trajectory and where each sample is
        in the file (``"out.csv:302"``, or ``"out.json: point 300"``), for reports."""
        file = Path(file)
        with open(file, "rb") as handle:
            head = handle.read(4096)
        if file.suffix.lower() == ".json" or looks_like_ros_json(head) \
                or head.lstrip().startswith(b"{"):  # a .json file gets the JSON reader's errors
            trajectory = read_ros_json(file, self.platform)
            return trajectory, [f"{file.name}: point {i}" for i in range(len(trajectory))]
        parsed = parse_playback(file)
        return parsed.right_arm(self.platform), [f"{file.name}:{n}" for n in parsed.lines]
