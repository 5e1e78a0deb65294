"""The controller of any serial-chain platform that brings none of its own.

A third-party plugin that provides only a platform (a
:class:`~stx.core.platform.ChainPlatform`: its chain and limits) gets this
controller, so the platform is a transfer target at once::

    ik(path) -> joint waypoints -> retime within the limits (controller_rate)
             -> write(.csv trajectory | .json ROS JointTrajectory)

The IK is the chain IK (:class:`~stx.core.chain_ik.ChainIK`: CasADi, exact on
the tool point, the spare freedom near the previous frame and away from the
joint limits). The programs are the two files any robot's own software takes
with a few lines: the trajectory CSV ``stx retime`` writes (``t`` in seconds,
then the joints in radians) and a ROS ``trajectory_msgs/JointTrajectory`` as
JSON (what ROS-Industrial drivers follow). ``read`` turns either back into the
trajectory, which is what ``stx verify FILE --to PLATFORM`` checks.
"""

from __future__ import annotations

from pathlib import Path

from stx.core.cell import check_program
from stx.core.chain_ik import ChainIK, IKResult
from stx.core.errors import InputError
from stx.core.path import CartesianPath
from stx.core.trajectory import JointTrajectory
from stx.core.verification import check_writable


class ChainController:
    """Drives a platform with a ``chain`` (any :class:`~stx.core.platform.ChainPlatform`).

    Parameters
    ----------
    platform : ChainPlatform
    """

    platform_name = None  # any platform without a controller of its own
    formats = (".csv", ".json")
    #: write() takes ``cell=`` and checks the motion between the samples against it
    checks_cell = True

    def __init__(self, platform):
        if not hasattr(platform, "chain"):
            raise InputError(f"platform {platform.name!r} has no serial chain for the "
                             "generic controller, and no controller of its own")
        self.platform = platform
        self._ik = None

    @property
    def ik_solver(self) -> ChainIK:
        if self._ik is None:
            self._ik = ChainIK(self.platform)
        return self._ik

    def ik(self, path: CartesianPath, orientation: str = "free", fixed_rotation=None,
           start=None, allow_unreachable: bool = False) -> IKResult:
        """Joint waypoints for ``path`` (metres, the platform's base frame).

        Returns ``IKResult(trajectory, report)`` (it unpacks as a pair); the
        trajectory keeps the path's time stamps and has no velocities (retime
        it). See :meth:`ChainIK.solve` for the arguments and the report.
        """
        return self.ik_solver.solve(path, orientation=orientation, fixed_rotation=fixed_rotation,
                                    start=start, allow_unreachable=allow_unreachable)

    def reaches(self, path: CartesianPath, orientation: str = "free", fixed_rotation=None,
                start=None) -> bool:
        """Whether :meth:`ik` reaches every frame of ``path``; stops at the first it cannot."""
        return self.ik_solver.reaches(path, orientation=orientation,
                                      fixed_rotation=fixed_rotation, start=start)

    def retime(self, waypoints: JointTrajectory, limits=None, rate_hz: float | None = None,
               pace: bool = True) -> JointTrajectory:
        """The waypoints retimed within ``limits`` (the platform's by default), sampled
        at ``rate_hz`` (the platform's ``controller_rate`` by default). With ``pace``
        the motion follows the waypoints' time stamps where the limits allow."""
        from stx.core.retiming.demonstration import retime_demonstration

        retimed, _ = retime_demonstration(waypoints, limits or self.platform.limits, pace=pace)
        return retimed.to_trajectory(rate_hz or self.platform.controller_rate)

    def solve(self, path: CartesianPath, orientation: str = "free", limits=None,
              rate_hz: float | None = None, **options) -> JointTrajectory:
        """IK then retiming: a limit-respecting trajectory sampled at ``rate_hz``."""
        trajectory, _ = self.ik(path, orientation=orientation, **options)
        return self.retime(trajectory, limits, rate_hz)

    def write(self, trajectory: JointTrajectory, destination, cell=None, **options) -> list:
        """Write ``trajectory`` by the destination's suffix, atomically; returns ``[path]``.

        ``.csv``: ``t`` and the joints; ``.json``: the ROS JointTrajectory
        (option ``indent``). LimitError, and nothing written, beyond the
        position or velocity limits, or when the motion between the samples
        (joints linear) takes the arm out of ``cell``.
        """
        from stx.core.retiming.files import write_trajectory_csv
        from stx.core.ros_trajectory import write_ros_json

        destination = Path(destination)
        self.check_destination(destination, **options)
        trajectory = trajectory.reordered(self.platform.joint_names, f"{self.platform.name}'s")
        check_writable(trajectory, self.platform, f"to write {destination.name}")
        check_program(self.platform, trajectory.positions, cell, "sample")
        if destination.suffix.lower() == ".csv":
            return [write_trajectory_csv(destination, trajectory)]
        return [write_ros_json(trajectory, destination, self.platform.joint_names, **options)]

    def check_destination(self, destination, **options) -> None:
        """InputError now if :meth:`write` would refuse ``destination`` (its suffix, or an
        option the format does not take)."""
        suffix = Path(destination).suffix.lower()
        if suffix not in self.formats:
            raise InputError(f"{self.platform.name} programs are {' or '.join(self.formats)} "
                             f"files, not {suffix or 'no suffix'!r}", source=destination)
        allowed = {".csv": set(), ".json": {"indent"}}[suffix]
        unknown = sorted(set(options) - allowed)
        if unknown:
            raise InputError(f"a {suffix} program takes no option {', '.join(unknown)}",
                             source=destination)

    def read(self, file) -> JointTrajectory:
        """The trajectory in a file :meth:`write` writes (CSV or JSON, by content);
        InputError naming the file and line (or point) for a bad one."""
        return self.read_located(file)[0]

    def read_located(self, file):
        """``(trajectory, where)``: :meth:`read`'s trajectory and where each sample is in
        the file (``"out.csv:302"``, or ``"out.json: point 300"``), for reports."""
        from stx.core.retiming.files import read_trajectory_csv
        from stx.core.ros_trajectory import read_ros_json

        file = Path(file)
        with open(file, "rb") as handle:
            head = handle.read(4096)
        names = self.platform.joint_names
        if file.suffix.lower() == ".json" or head.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"{"):
            trajectory = read_ros_json(file, names)
            return trajectory, [f"{file.name}: point {i}" for i in range(len(trajectory))]
        trajectory, lines = read_trajectory_csv(file, names)
        return trajectory, [f"{file.name}:{n}" for n in lines]
