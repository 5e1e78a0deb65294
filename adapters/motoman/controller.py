"""The HP3JC's controller and source reader for the plugin hooks (issue 6).

* :class:`MotomanController` (``stx_controllers``): IK of a Cartesian path,
  reachability and workspace fitting, the INFORM writer, the INFORM reader
  that ``stx verify`` uses.
* :class:`InformReader` (``stx_readers``): an INFORM job as a source
  recording (joint motion plus the tool path by forward kinematics), so a
  robot program can be transferred to another robot.

Retiming (joint trajectory within velocity, acceleration and jerk limits)
is not done here: the transfer retimes the IK's trajectory before
:meth:`MotomanController.write`.
"""

from __future__ import annotations

from pathlib import Path

from stx.core.errors import InputError, UnreachableError
from stx.core.path import CartesianPath
from stx.core.recording import Recording

from .ik import solve_path
from .inform import job_folder_and_name, write_jobs
from .inform_reader import InformProgram, read_program
from .reach import fit_workspace, reach_report

#: The keyword options :func:`.inform.write_jobs` takes besides the destination and name.
JOB_OPTIONS = frozenset({"max_points", "tolerance", "pl", "approach_vj", "date", "comment", "cell"})


class MotomanController:
    """Drives a :class:`~stx.adapters.motoman.MotomanHP3JC` through INFORM jobs."""

    platform_name = "motoman"
    formats = (".jbi",)
    #: write() takes ``cell=`` and checks the job's joint moves against it
    checks_cell = True
    #: the closed-form IK reaches a frame or not whatever the frames before it
    ik_is_frame_wise = True

    def __init__(self, platform):
        self.platform = platform

    def ik(self, path: CartesianPath, orientation: str = "fixed", fixed_rotation=None,
           start=None, allow_unreachable: bool = False):
        """Joint motion for ``path`` (metres, HP3JC base frame) at its time stamps.

        Returns ``(JointTrajectory, report)``; the report (JSON-ready) has
        ``reachable_fraction``, ``unreachable_count``, ``worst_distance`` (m),
        ``worst_frame``, ``max_joint_step`` (rad) and ``largest_step``, plus the
        IK's own summary. ``orientation`` is ``source``, ``fixed`` or ``free``
        (:mod:`.orientation`). Raises UnreachableError with the reach report's
        message when a frame cannot be reached within the joint limits, unless
        ``allow_unreachable``. :func:`.ik.solve_path` gives the full IKResult.
        """
        result = solve_path(self.platform, path, orientation, fixed_rotation, start)
        reach = reach_report(self.platform, result)
        if not result.ok and not allow_unreachable:
            raise UnreachableError(reach.message())
        step = result.largest_step()
        report = {**result.to_dict(), **reach.to_dict(), "unreachable_count": reach.unreachable,
                  "max_joint_step": step["value"], "largest_step": step}
        return result.to_trajectory(), report

    def fit_workspace(self, path, transform, orientation: str = "fixed", **options):
        """``(adjusted Sim3, FitReport)``: see :func:`.reach.fit_workspace`."""
        return fit_workspace(self.platform, path, transform, orientation, **options)

    def check_destination(self, destination, name=None, **options) -> None:
        """InputError now if :meth:`write` would refuse ``destination`` (its job name, or
        an option :func:`.inform.write_jobs` does not take)."""
        job_folder_and_name(destination, name)
        unknown = sorted(set(options) - JOB_OPTIONS)
        if unknown:
            raise InputError(f"an INFORM job takes no option {', '.join(unknown)} (it takes "
                             f"{', '.join(sorted(JOB_OPTIONS))})", source=destination)

    def write(self, trajectory, destination, name=None, **options) -> list:
        """Write ``trajectory`` as INFORM job(s); see :func:`.inform.write_jobs` for
        ``max_points``, ``tolerance``, ``pl``, ``approach_vj``, ``date``, ``comment``
        and ``cell``."""
        return write_jobs(self.platform, trajectory, destination, name, **options)

    def read_program(self, file) -> InformProgram:
        """The job and the jobs it calls, with each sample's source line."""
        return read_program(file, self.platform)

    def read(self, file):
        """The joint trajectory an INFORM job implies (positions from pulses, times from VJ)."""
        return read_program(file, self.platform).trajectory

    def read_located(self, file):
        """``(trajectory, where)``: :meth:`read`'s trajectory and, for each sample, the job
        file and line of the instruction that made it (``"BOX_4.JBI:1017"``), for reports."""
        program = read_program(file, self.platform)
        return program.trajectory, [f"{job}.JBI:{line}" for job, line in program.sources]


class InformReader:
    """INFORM jobs (``.JBI``) as a source: the HP3JC's joint motion and tool path."""

    name = "inform"
    platform_name = "motoman"
    extensions = (".jbi",)
    options = ()

    def claims(self, path, head: bytes) -> bool:
        return head.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"/JOB")

    def read(self, path, platform=None, **options) -> Recording:
        if platform is None:
            from .platform import MotomanHP3JC

            platform = MotomanHP3JC()
        program = read_program(path, platform)
        joints = program.trajectory
        pose = platform.fk(joints.positions)
        tool = CartesianPath(joints.t, pose[:, :3, 3], pose[:, :3, :3], frame=platform.name)
        return Recording(platform.name, tool, joints, str(Path(path)),
                         {"format": self.name, "jobs": list(program.jobs),
                          "kept_instructions": len(program.kept),
                          "platform_parameters": dict(platform.parameters)})
