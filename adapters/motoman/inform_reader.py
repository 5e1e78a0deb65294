"""INFORM job reader (issue 6, requirement 6), per shared/reference/inform-jbi.md section 7.

::

    program = read_program("XFER.JBI", robot)    # follows CALL JOB:... in the same folder
    program.trajectory                           # JointTrajectory, radians, seconds

Parsing: CR, LF or CRLF line ends; lines starting with ``'`` are comments;
``/JOB`` starts a job (a file may hold several); position-block attributes
(``///TOOL``, ``///POSTYPE``, ``///PULSE``) are modal; the ``C``, ``BC``,
``EC`` and ``P`` lines are checked against ``///NPOS``; the instruction block
must start with ``NOP`` and end with ``END``; unknown instructions are kept
verbatim. Only PULSE robot points are converted (RECTAN points would need
the controller's frames).

Timing: the first motion target is t = 0. A ``MOVJ`` takes
``max_i |dtheta_i| / (VJ/100 * vmax_i)``; ``MOVL``/``MOVC``/``MOVS`` take the
tool's chord length over ``V`` (mm/s, the NX100 default unit); ``TIMER T=s``
holds the position for s seconds. A move that does not move takes no time
and adds no sample.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from stx.core.errors import InputError
from stx.core.trajectory import JointTrajectory

POINT_LINE = re.compile(r"^(C|BC|EC|P|BP|EX)(\d+)=(.*)$")
TARGET = re.compile(r"C\d+")
MOTIONS = ("MOVJ", "MOVL", "MOVC", "MOVS")
MAX_CALL_DEPTH = 16


@dataclass
class Instruction:
    """One instruction line: ``keyword``, its ``args`` (tokens without ``=``),
    ``options`` (``KEY=VALUE`` tokens), the verbatim ``text`` and its ``line``."""

    keyword: str
    args: list
    options: dict
    text: str
    line: int


@dataclass
class InformJob:
    """One parsed job: its name, robot points (index -> pulses), instructions."""

    name: str
    source: Path
    points: dict = field(default_factory=dict)
    point_lines: dict = field(default_factory=dict)
    attributes: dict = field(default_factory=dict)
    instructions: list = field(default_factory=list)


def _split_lines(text: str) -> list:
    return re.split(r"\r\n|\r|\n", text)


def _ints(values: str, path, number, what):
    try:
        return [int(v) for v in values.split(",")]
    except ValueError:
        raise InputError(f"{what} must be integers separated by commas, got {values!r}",
                         source=path, line=number) from None


def parse_jobs(path) -> list:
    """Every job in the file at ``path`` (usually one), in order. InputError on bad content."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the job: {exc.strerror}", source=path) from None
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise InputError("not ASCII (INFORM jobs are plain ASCII)", source=path, line=line) from None
    lines = [(i + 1, s.strip()) for i, s in enumerate(_split_lines(text))]
    lines = [(i, s) for i, s in lines if s and not s.startswith("'")]
    if not lines or lines[0][1] != "/JOB":
        raise InputError("an INFORM job starts with /JOB", source=path,
                         line=lines[0][0] if lines else 1)
    jobs, k = [], 0
    while k < len(lines):
        job, k = _parse_one(path, lines, k)
        jobs.append(job)
    return jobs


def _parse_one(path, lines, k):
    """Parse the job starting at ``lines[k]`` (its /JOB line); returns (job, next index)."""
    start_line = lines[k][0]
    k += 1
    if k >= len(lines) or not lines[k][1].startswith("//NAME"):
        raise InputError("//NAME must follow /JOB", source=path, line=lines[min(k, len(lines) - 1)][0])
    name = lines[k][1][len("//NAME"):].strip()
    if not name:
        raise InputError("//NAME has no job name", source=path, line=lines[k][0])
    job = InformJob(name, path)
    k += 1
    section, npos, npos_line = None, None, start_line
    modal = {"POSTYPE": None, "DATA": None, "TOOL": None}
    counts = {key: 0 for key in ("C", "BC", "EC", "P", "BP", "EX")}
    seen_nop = in_attrs = False
    while k < len(lines):
        number, s = lines[k]
        if s == "/JOB":
            break
        k += 1
        if s == "//POS":
            section = "POS"
            continue
        if s == "//INST":
            if npos is not None and [counts[c] for c in counts] != npos:
                raise InputError(f"///NPOS declares {','.join(map(str, npos))} positions but the "
                                 f"job holds {','.join(str(counts[c]) for c in counts)}",
                                 source=path, line=npos_line)
            section, in_attrs = "INST", True
            continue
        if section == "POS":
            if s.startswith("///"):
                key, _, value = s[3:].partition(" ")
                if key == "NPOS":
                    npos, npos_line = _ints(value, path, number, "///NPOS"), number
                    if len(npos) != 6:
                        raise InputError("///NPOS needs 6 counts", source=path, line=number)
                elif key in ("PULSE", "RECTAN"):
                    modal["DATA"] = key
                elif key in ("POSTYPE", "TOOL"):
                    modal[key] = value.strip()
                job.attributes[key] = value.strip()
                continue
            match = POINT_LINE.match(s)
            if not match:
                raise InputError(f"unexpected line in the position block: {s!r}", source=path,
                                 line=number)
            kind, index, values = match.group(1), int(match.group(2)), match.group(3)
            counts[kind] += 1
            if kind != "C":
                continue          # base, station and variable positions: counted, not used
            if modal["DATA"] != "PULSE":
                raise InputError(f"point C{index:05d} is not a PULSE point (///POSTYPE "
                                 f"{modal['POSTYPE']}); stx reads PULSE jobs only",
                                 source=path, line=number)
            pulses = _ints(values, path, number, f"point C{index:05d}")
            if len(pulses) != 6:
                raise InputError(f"point C{index:05d} has {len(pulses)} axes, the HP3JC has 6",
                                 source=path, line=number)
            if index in job.points:
                raise InputError(f"point C{index:05d} is defined twice", source=path, line=number)
            job.points[index] = pulses
            job.point_lines[index] = number
            continue
        if section != "INST":
            raise InputError(f"expected //POS, got {s!r}", source=path, line=number)
        if in_attrs and s.startswith("///"):
            key, _, value = s[3:].partition(" ")
            job.attributes[key] = value.strip()
            continue
        in_attrs = False
        if not seen_nop:
            if s != "NOP":
                raise InputError(f"the first instruction must be NOP, got {s!r}", source=path,
                                 line=number)
            seen_nop = True
            continue
        if s == "END":
            return job, k
        job.instructions.append(_instruction(s, number))
    last = lines[k - 1][0]
    if section != "INST":
        raise InputError("the job has no //INST block", source=path, line=last)
    raise InputError(f"job {name} does not end with END", source=path, line=last)


def _instruction(text: str, number: int) -> Instruction:
    head = text.split("+", 1)[0] if text.startswith(("MOV", "SMOV")) else text
    tokens = head.split()
    args, options = [], {}
    for tok in tokens[1:]:
        key, sep, value = tok.partition("=")
        if sep:
            options[key] = value
        else:
            args.append(tok)
    return Instruction(tokens[0], args, options, text, number)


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


class _Runner:
    """Walks the instructions, following CALLs, and accumulates samples."""

    def __init__(self, platform):
        self.platform = platform
        self.vmax = platform.limits.velocity
        self.t, self.q, self.sources, self.jobs, self.kept = [], [], [], [], []
        self.library = {}     # job name -> InformJob (other jobs of files already read)
        self._angles = {}     # job name -> {point index: joint angles (6,), rad}

    def _add(self, dt, q, where):
        if not self.q:
            self.t.append(0.0)
        elif dt <= 0:
            return
        else:
            self.t.append(self.t[-1] + dt)
        self.q.append(q)
        self.sources.append(where)

    def run(self, job: InformJob, stack=()):
        if len(stack) >= MAX_CALL_DEPTH or job.name in stack:
            chain = " -> ".join(stack + (job.name,))
            raise InputError(f"CALL cycle or nesting deeper than {MAX_CALL_DEPTH}: {chain}",
                             source=job.source)
        self.jobs.append(job.name)
        for ins in job.instructions:
            where = (job.name, ins.line)
            if ins.keyword in MOTIONS:
                self._move(job, ins, where)
            elif ins.keyword == "TIMER":
                seconds = _number(ins.options.get("T"), "TIMER T", job.source, ins.line)
                if seconds < 0:
                    raise InputError("TIMER T must not be negative", source=job.source, line=ins.line)
                if self.q:
                    self._add(seconds, self.q[-1], where)
            elif ins.keyword == "CALL":
                self._call(job, ins, stack + (job.name,))
            else:
                self.kept.append(ins.text)

    def _move(self, job, ins, where):
        target = next((a for a in ins.args if TARGET.fullmatch(a)), None)
        if target is None:
            raise InputError(f"{ins.keyword} needs a C point (position variables and other "
                             f"groups are not supported): {ins.text!r}", source=job.source,
                             line=ins.line)
        index = int(target[1:])
        if index not in job.points:
            raise InputError(f"{ins.keyword} to {target}, which the job does not define",
                             source=job.source, line=ins.line)
        q = self._job_angles(job)[index]
        if not self.q:
            self._add(0.0, q, where)
            return
        if ins.keyword == "MOVJ":
            vj = _number(ins.options.get("VJ"), "MOVJ VJ", job.source, ins.line)
            if vj <= 0:
                raise InputError(f"VJ={vj:g} is not a speed", source=job.source, line=ins.line)
            dt = float((np.abs(q - self.q[-1]) / self.vmax).max() * 100.0 / vj)
        else:
            v = _number(ins.options.get("V"), f"{ins.keyword} V", job.source, ins.line)
            if v <= 0:
                raise InputError(f"V={v:g} is not a speed", source=job.source, line=ins.line)
            chord = np.linalg.norm(self.platform.tool_positions(q) -
                                   self.platform.tool_positions(self.q[-1]))
            dt = float(chord * 1000.0 / v)
        self._add(dt, q, where)

    def _job_angles(self, job):
        """Every robot point of ``job`` in radians, converted at once on first use."""
        if job.name not in self._angles:
            indices = list(job.points)
            pulses = np.array([job.points[i] for i in indices], dtype=float).reshape(-1, 6)
            self._angles[job.name] = dict(zip(indices, self.platform.pulses_to_angles(pulses)))
        return self._angles[job.name]

    def _call(self, job, ins, stack):
        arg = ins.args[0] if ins.args else ""
        if not arg.startswith("JOB:") or len(arg) <= 4:
            raise InputError(f"CALL needs JOB:<name>, got {ins.text!r}", source=job.source,
                             line=ins.line)
        name = arg[4:]
        if name not in self.library:
            called = parse_jobs(_find_job(job.source.parent, name, job.source, ins.line))
            for other in called:
                self.library.setdefault(other.name, other)
            if name not in self.library:
                raise InputError(f"CALL JOB:{name}: the file holds job {called[0].name}",
                                 source=called[0].source)
        self.run(self.library[name], stack)


def _number(value, what, source, line) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what} is missing or not a number ({value!r})", source=source,
                         line=line) from None
    if not np.isfinite(v):
        raise InputError(f"{what} is not finite", source=source, line=line)
    return v


def read_program(path, platform) -> InformProgram:
    """Read the job at ``path`` (and the jobs it CALLs from the same folder) into motion.

    Raises InputError naming the file and line for bad content, and when the
    program holds no motion.
    """
    path = Path(path)
    jobs = parse_jobs(path)
    if len(jobs) == 1 and jobs[0].name.upper() != path.stem.upper():
        raise InputError(f"//NAME {jobs[0].name} does not match the file name {path.name}",
                         source=path, line=2)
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
