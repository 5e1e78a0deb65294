"""INFORM job reader (issue 6, requirement 6): jobs to motion, per shared/reference/inform-jbi.md.

::

    program = read_program("XFER.JBI", robot)    # follows CALL JOB:... in the same folder
    program.trajectory                           # JointTrajectory, radians, seconds

What a job may contain, and the errors for what it may not, is
:mod:`.inform_parse`'s. Timing: the first motion target is t = 0. A ``MOVJ`` takes
``max_i |dtheta_i| / (VJ/100 * vmax_i)``; a ``MOVL`` takes the tool's chord
length over ``V`` (mm/s, the NX100 default unit; the arm's path between the
points is not sampled). ``TIMER T=s`` holds the position for s seconds (a
TIMER before the first target holds that target: where the arm stands
before it is unknown, and the move to it is not timed). A move that does
not move takes no time and adds no sample.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from stx.core.errors import InputError
from stx.core.trajectory import JointTrajectory

from .inform_parse import MOTIONS, InformJob, Instruction, parse_jobs  # noqa: F401 (re-exported)

#: CALLs nest at most this deep (a cycle is refused before).
MAX_CALL_DEPTH = 16

@dataclass(frozen=True, eq=False)
class InformProgram:
    """A job and the jobs it calls, turned into motion.

    ``trajectory``: JointTrajectory (radians, seconds); ``sources``: for each
    sample, ``(job name, line)`` of the instruction that produced it;
    ``jobs``: names in the order they ran; ``kept``: instructions with no
    effect on motion (I/O, waits, application commands), verbatim.
    """

    trajectory: JointTrajectory
    sources: list
    jobs: list
    kept: list


def _find_job(folder: Path, name: str, path, line) -> Path:
    for candidate in (folder / f"{name}.JBI", folder / f"{name}.jbi"):
        if candidate.is_file():
            return candidate
    lowered = f"{name}.jbi".lower()
    for candidate in folder.iterdir():
        if candidate.name.lower() == lowered:
            return candidate
    raise InputError(f"CALL JOB:{name}: no {name}.JBI in {folder}", source=path, line=line)


def _check_file_name(jobs, path, caller="") -> None:
    """A single-job file's //NAME is its file name (the case of the file name aside)."""
    if len(jobs) == 1 and jobs[0].name.upper() != Path(path).stem.upper():
        raise InputError(f"//NAME {jobs[0].name} does not match the file name "
                         f"{Path(path).name}{caller}", source=path, line=jobs[0].name_line)


class _Runner:
    """Walks the instructions, following CALLs, and accumulates samples."""

    def __init__(self, platform):
        self.platform = platform
        self.vmax = platform.limits.velocity
        self.t, self.q, self.sources, self.jobs, self.kept = [], [], [], [], []
        self.waits = []       # TIMERs before the first target: (seconds, where)
        self.library = {}     # job name -> InformJob (other jobs of files already read)
        self._angles = {}     # job name -> {point index: joint angles (6,), rad}

    def _add(self, dt, q, where, job, ins):
        if not self.q:
            self.t.append(0.0)
        elif dt <= 0:
            return
        elif self.t[-1] + dt <= self.t[-1]:
            raise InputError(f"{ins.keyword} takes {dt:.3g} s, too short to add to "
                             f"t = {self.t[-1]:.6g} s", source=job.source, line=ins.line)
        else:
            self.t.append(self.t[-1] + dt)
        self.q.append(q)
        self.sources.append(where)

    def run(self, job: InformJob, stack=()):
        self.jobs.append(job.name)
        for ins in job.instructions:
            where = (job.name, ins.line)
            if ins.keyword in MOTIONS:
                self._move(job, ins, where)
            elif ins.keyword == "TIMER":
                seconds = float(ins.options["T"])
                if self.q:
                    self._add(seconds, self.q[-1], where, job, ins)
                else:
                    self.waits.append((seconds, where, job, ins))
            elif ins.keyword == "CALL":
                self._call(job, ins, stack + (job.name,))
            else:
                self.kept.append(ins.text)

    def _move(self, job, ins, where):
        target = ins.args[0]
        index = int(target[1:])
        if index not in job.points:
            raise InputError(f"{ins.keyword} to {target}, which the job does not define",
                             source=job.source, line=ins.line)
        q = self._job_angles(job)[index]
        if not self.q:
            self._add(0.0, q, where, job, ins)
            for seconds, wait_where, wait_job, wait_ins in self.waits:
                self._add(seconds, q, wait_where, wait_job, wait_ins)
            return
        if ins.keyword == "MOVJ":
            vj = float(ins.options["VJ"])
            dt = float((np.abs(q - self.q[-1]) / self.vmax).max() * 100.0 / vj)
        else:
            chord = np.linalg.norm(self.platform.tool_positions(q) -
                                   self.platform.tool_positions(self.q[-1]))
            dt = float(chord * 1000.0 / float(ins.options["V"]))
        self._add(dt, q, where, job, ins)

    def _job_angles(self, job):
        """Every robot point of ``job`` in radians, converted at once on first use."""
        if job.name not in self._angles:
            indices = list(job.points)
            pulses = np.array([job.points[i] for i in indices], dtype=float).reshape(-1, 6)
            self._angles[job.name] = dict(zip(indices, self.platform.pulses_to_angles(pulses)))
        return self._angles[job.name]

    def _call(self, job, ins, stack):
        """Run the job ``ins`` calls; errors about the call name the CALL's line."""
        name = ins.args[0][4:]
        if name in stack or len(stack) >= MAX_CALL_DEPTH:
            chain = " -> ".join(stack + (name,))
            what = "closes a CALL cycle" if name in stack else \
                f"nests CALLs deeper than {MAX_CALL_DEPTH}"
            raise InputError(f"CALL JOB:{name} {what}: {chain}", source=job.source,
                             line=ins.line)
        if name not in self.library:
            file = _find_job(job.source.parent, name, job.source, ins.line)
            called = parse_jobs(file)
            _check_file_name(called, file, f" (called by CALL JOB:{name} at "
                                           f"{job.source.name}:{ins.line})")
            for other in called:
                self.library.setdefault(other.name, other)
            if name not in self.library:
                raise InputError(f"CALL JOB:{name}: {file.name} holds no job {name} (its jobs: "
                                 f"{', '.join(j.name for j in called)})", source=job.source,
                                 line=ins.line)
        self.run(self.library[name], stack)


def read_program(path, platform) -> InformProgram:
    """Read the job at ``path`` (and the jobs it CALLs from the same folder) into motion.

    Raises InputError naming the file and line for bad content, and when the
    program holds no motion.
    """
    path = Path(path)
    jobs = parse_jobs(path)
    _check_file_name(jobs, path)
    runner = _Runner(platform)
    runner.library = {job.name: job for job in jobs}
    runner.run(jobs[0])
    if not runner.q:
        raise InputError("the job moves to no position", source=path)
    traj = JointTrajectory(np.asarray(runner.t), np.asarray(runner.q), platform.joint_names)
    return InformProgram(traj, runner.sources, runner.jobs, runner.kept)


def read_trajectory(path, platform) -> JointTrajectory:
    """The joint motion of the job at ``path`` (see :func:`read_program`)."""
    return read_program(path, platform).trajectory
