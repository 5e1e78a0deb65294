"""INFORM job text to parsed jobs: the grammar the reader accepts (shared/reference/inform-jbi.md section 7).

:func:`parse_jobs` reads one file into :class:`InformJob` objects; the motion
they make is :mod:`.inform_reader`'s.

A verifier must not pass a job the NX100 would refuse or a motion it cannot
see, so the reader is strict. Every problem is an InputError naming the file
and the line.

Text: 7-bit printable ASCII and tabs (no byte-order mark, NUL or other
control bytes), CR, LF or CRLF line ends. Lines starting with
``'`` are comments. ``/JOB`` starts a job (a file may hold several, one after
another; nothing else may follow an ``END``).

Header: ``//NAME`` follows ``/JOB`` and is a valid NX100 job name (1-8
characters A-Z, 0-9, ``_``, starting with a letter); a single-job file's
name is its file name. The position block (``//POS``) allows ``///NPOS`` (6
counts, checked against the ``C``, ``BC``, ``EC``, ``P``, ``BP``, ``EX``
lines), ``///USER n`` and ``///TOOL n`` (0..23), ``///POSTYPE`` (PULSE, BASE,
ROBOT, TOOL, USER, MTOOL), ``///PULSE``/``///RECTAN`` and ``///RCONF``; they
are modal. Robot points are ``C`` + 5 digits with 6 integer pulses, each in
the signed 32-bit range of an NX100 position, and only PULSE points are read
(RECTAN points would need the controller's frames).
The instruction block (``//INST``) allows ``///DATE``, ``///COMM`` (at most 32
characters), ``///ATTR``, ``///FRAME``, ``///LVARS`` and ``///GROUP1 RB1``
before its first instruction, which is ``NOP``; the last is ``END``.

Instructions, one per line, tokens separated by spaces:

* ``MOVJ C<n> VJ=v [PL=p] [NWAIT] [ACC=a] [DEC=d]`` and
  ``MOVL C<n> V=v [PL=p] [NWAIT] [ACC=a] [DEC=d]``: VJ in 0.01..100 (%), V > 0
  (mm/s), both decimals with at most 2 decimals; PL an integer 0..8; ACC and
  DEC integers 20..100. Nothing else may follow.
* ``TIMER T=s``: s in 0.01..655.35 seconds, at most 2 decimals. The
  reference gives no range; 655.35 s (65535 hundredths) is stx's assumption.
* ``CALL JOB:<name>``: the called job is read from ``<name>.JBI`` in the same
  folder (a conditional CALL is not supported).
* Well-formed instructions that do not move the arm are kept verbatim and
  do not change the motion: I/O (``DOUT``, ``DIN``, ``AOUT``, ``PULSE``,
  ``WAIT``), ``MSG``, ``PAUSE``, arithmetic on variables (``SET``, ``ADD``, ...)
  and tool/process commands (``ARCON``, ``TOOLON``, ...); see :data:`KEPT`.
* Instructions that move the arm, change the following moves or the order
  in which they run are refused as not supported: other motion (``MOVC``,
  ``MOVS``, ``IMOV``, ``SMOVL``, ..., coordinated ``+MOVJ``), shifts, weaving,
  ``SPEED``, ``SETTOOL``, ``JUMP``, labels, ``RET``; see :data:`UNSUPPORTED`.
  An instruction keyword stx does not know is refused too (it cannot tell
  whether it moves the arm), and a line that is no instruction at all is an
  error.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from stx.core.errors import InputError

from .inform import MAX_TIMER, check_job_name

POINT_LINE = re.compile(r"^(C|BC|EC|P|BP|EX)(\d+)=(.*)$")
TARGET = re.compile(r"C\d{5}")
INTEGER = re.compile(r"-?\d+")
DECIMAL = re.compile(r"\d+(\.\d{1,2})?")
KEYWORD = re.compile(r"[A-Z][A-Z0-9]*")
TOKEN = re.compile(r'"[^"]*"|[A-Z0-9_#().,=<>*+\-:\[\]$]+')
MOTIONS = {"MOVJ": "VJ", "MOVL": "V"}     # supported moves and their speed option
MOVE_OPTIONS = ("PL", "ACC", "DEC")
VJ_RANGE, TIMER_RANGE, ACC_RANGE = (0.01, 100.0), (0.01, MAX_TIMER), (20, 100)
#: instructions that do not move the arm: kept verbatim
KEPT = frozenset("""DOUT DIN AOUT PULSE WAIT MSG PAUSE CWAIT ADVINIT ADVSTOP
    SET SETE GETE GETS ADD SUB MUL DIV INC DEC AND OR NOT XOR CLEAR CNVRT SETREG GETREG
    ARCON ARCOF ARCSET ARCCTS ARCCTE TOOLON TOOLOF HAND SPOT MFRAME""".split())
#: instructions that move the arm, change later moves or their order: refused
UNSUPPORTED = frozenset("""MOVC MOVS IMOV SMOVJ SMOVL SMOVC SMOVS SIMOV REFP SFTON SFTOF
    MSHIFT WVON WVOF SPEED SETTOOL JUMP RET PSTART PWAIT""".split())
POS_ATTRIBUTES = ("NPOS", "USER", "TOOL", "POSTYPE", "PULSE", "RECTAN", "RCONF")
POSTYPES = ("PULSE", "BASE", "ROBOT", "TOOL", "USER", "MTOOL")
INST_ATTRIBUTES = ("DATE", "COMM", "ATTR", "FRAME", "LVARS", "GROUP1")
JOB_ATTRS = {"SC", "RO", "WO", "RW", "JD", "DD", "RJ", "MC"}
#: range of one pulse count: an NX100 position holds signed 32-bit pulse
#: counts. The reference (inform-jbi.md) gives no range; this is stx's assumption.
PULSE_RANGE = (-2**31, 2**31 - 1)
AXES = "SLURBT"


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
    """One parsed job: its name (and the line of ``//NAME``), robot points
    (index -> pulses), attributes and instructions."""

    name: str
    source: Path
    points: dict = field(default_factory=dict)
    point_lines: dict = field(default_factory=dict)
    attributes: dict = field(default_factory=dict)
    instructions: list = field(default_factory=list)
    name_line: int = 2


def _split_lines(text: str) -> list:
    return re.split(r"\r\n|\r|\n", text)


def _ints(values: str, path, number, what):
    parts = values.split(",")
    if not all(INTEGER.fullmatch(v) for v in parts):
        raise InputError(f"{what} must be integers separated by commas, got {values!r}",
                         source=path, line=number)
    return [int(v) for v in parts]


def _decode(raw: bytes, path) -> str:
    """The file's text; InputError at the first byte that is not printable ASCII."""
    if raw.startswith(b"\xef\xbb\xbf"):
        raise InputError("starts with a UTF-8 byte-order mark; INFORM jobs are ASCII",
                         source=path, line=1)
    bad = re.search(rb"[^\t\n\r\x20-\x7e]", raw)
    if bad is None:
        return raw.decode("ascii")
    line = raw[:bad.start()].count(b"\n") + 1
    byte = raw[bad.start()]
    if byte == 0:
        reason = "not ASCII text: NUL bytes (INFORM jobs are plain ASCII)"
    elif byte < 0x80:
        reason = f"not ASCII text: control byte 0x{byte:02x} (INFORM jobs are plain ASCII)"
    else:
        reason = "not ASCII (INFORM jobs are plain ASCII)"
    raise InputError(reason, source=path, line=line)


def parse_jobs(path) -> list:
    """Every job in the file at ``path`` (usually one), in order. InputError on bad content."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the job: {exc.strerror}", source=path) from None
    text = _decode(raw, path)
    lines = [(i + 1, s.strip()) for i, s in enumerate(_split_lines(text))]
    lines = [(i, s) for i, s in lines if s and not s.startswith("'")]
    if not lines or lines[0][1] != "/JOB":
        raise InputError("an INFORM job starts with /JOB", source=path,
                         line=lines[0][0] if lines else 1)
    jobs, k = [], 0
    while k < len(lines):
        if lines[k][1] != "/JOB":
            raise InputError(f"unexpected line after END: {lines[k][1]!r}", source=path,
                             line=lines[k][0])
        job, k = _parse_one(path, lines, k)
        jobs.append(job)
    return jobs


def _job_name(name: str, path, number, prefix: str = "") -> str:
    try:
        return check_job_name(name)
    except InputError as exc:
        raise InputError(prefix + exc.reason, source=path, line=number) from None


def _parse_one(path, lines, k):
    """Parse the job starting at ``lines[k]`` (its /JOB line); returns (job, next index)."""
    start_line = lines[k][0]
    k += 1
    if k >= len(lines) or not lines[k][1].startswith("//NAME"):
        raise InputError("//NAME must follow /JOB", source=path, line=lines[min(k, len(lines) - 1)][0])
    name = lines[k][1][len("//NAME"):].strip()
    if not name:
        raise InputError("//NAME has no job name", source=path, line=lines[k][0])
    job = InformJob(_job_name(name, path, lines[k][0]), path, name_line=lines[k][0])
    k += 1
    section, npos, npos_line = None, None, start_line
    modal = {"POSTYPE": None, "DATA": None}
    counts = {key: 0 for key in ("C", "BC", "EC", "P", "BP", "EX")}
    seen_nop = in_attrs = False
    while k < len(lines):
        number, s = lines[k]
        if s == "/JOB":
            break
        k += 1
        if s == "//POS" and section is None:
            section = "POS"
            continue
        if s == "//INST" and section == "POS":
            if npos is not None and [counts[c] for c in counts] != npos:
                raise InputError(f"///NPOS declares {','.join(map(str, npos))} positions but the "
                                 f"job holds {','.join(str(counts[c]) for c in counts)}",
                                 source=path, line=npos_line)
            section, in_attrs = "INST", True
            continue
        if section == "POS":
            if s.startswith("///"):
                key, value = _pos_attribute(s, modal, path, number)
                if key == "NPOS":
                    npos, npos_line = value, number
                job.attributes[key] = s[3 + len(key):].strip()
                continue
            _point(job, s, modal, counts, path, number)
            continue
        if section != "INST":
            raise InputError(f"expected //POS, got {s!r}", source=path, line=number)
        if in_attrs and s.startswith("///"):
            key, value = _inst_attribute(s, path, number)
            job.attributes[key] = value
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
        job.instructions.append(_instruction(s, path, number))
    last = lines[k - 1][0]
    if section != "INST":
        raise InputError("the job has no //INST block", source=path, line=last)
    raise InputError(f"job {name} does not end with END", source=path, line=last)


def _pos_attribute(s, modal, path, number):
    """Check one ``///`` line of the position block; returns (key, parsed value)."""
    key, _, value = s[3:].partition(" ")
    value = value.strip()
    if key not in POS_ATTRIBUTES:
        raise InputError(f"///{key} is not a position-block attribute "
                         f"({', '.join(POS_ATTRIBUTES)})", source=path, line=number)
    if key in ("PULSE", "RECTAN"):
        if value:
            raise InputError(f"///{key} takes no value, got {value!r}", source=path, line=number)
        modal["DATA"] = key
        return key, None
    if key == "POSTYPE":
        if value not in POSTYPES:
            raise InputError(f"///POSTYPE {value}: not one of {', '.join(POSTYPES)}",
                             source=path, line=number)
        modal["POSTYPE"] = value
        return key, value
    numbers = _ints(value, path, number, f"///{key}")
    if key == "NPOS" and (len(numbers) != 6 or min(numbers) < 0):
        raise InputError("///NPOS needs 6 counts", source=path, line=number)
    if key in ("USER", "TOOL") and (len(numbers) != 1 or not 0 <= numbers[0] <= 23):
        raise InputError(f"///{key} {value}: the NX100 has {key.lower()} numbers 0..23",
                         source=path, line=number)
    return key, numbers


def _point(job, s, modal, counts, path, number):
    """Check one position line and keep it if it is a robot point."""
    match = POINT_LINE.match(s)
    if not match:
        raise InputError(f"unexpected line in the position block: {s!r}", source=path,
                         line=number)
    kind, digits, values = match.groups()
    counts[kind] += 1
    if kind != "C":
        return            # base, station and variable positions: counted, not used
    if len(digits) != 5:
        raise InputError(f"point C{digits}: a robot point has a 5-digit index (C00000)",
                         source=path, line=number)
    index = int(digits)
    if modal["DATA"] != "PULSE" or modal["POSTYPE"] not in (None, "PULSE"):
        raise InputError(f"point C{index:05d} is not a PULSE point (///POSTYPE "
                         f"{modal['POSTYPE']}, ///{modal['DATA']}); stx reads PULSE jobs only",
                         source=path, line=number)
    pulses = _ints(values, path, number, f"point C{index:05d}")
    if len(pulses) != 6:
        raise InputError(f"point C{index:05d} has {len(pulses)} axes, the HP3JC has 6",
                         source=path, line=number)
    for axis, pulse in enumerate(pulses):
        if not PULSE_RANGE[0] <= pulse <= PULSE_RANGE[1]:
            raise InputError(f"point C{index:05d}: pulse {pulse} of axis {axis + 1} "
                             f"({AXES[axis]}) is beyond the 32-bit range of an NX100 position",
                             source=path, line=number)
    if index in job.points:
        raise InputError(f"point C{index:05d} is defined twice", source=path, line=number)
    job.points[index] = pulses
    job.point_lines[index] = number


def _inst_attribute(s, path, number):
    """Check one ``///`` line before the first instruction; returns (key, value)."""
    key, _, value = s[3:].partition(" ")
    value = value.strip()
    if key.startswith("GROUP") and key != "GROUP1" or key == "GROUP1" and value != "RB1":
        raise InputError(f"///{key} {value}: stx reads single-robot jobs (///GROUP1 RB1); "
                         "other control groups are not supported", source=path, line=number)
    if key not in INST_ATTRIBUTES:
        raise InputError(f"///{key} is not an instruction-block attribute "
                         f"({', '.join(INST_ATTRIBUTES)})", source=path, line=number)
    if key == "COMM" and len(value) > 32:
        raise InputError(f"///COMM has {len(value)} characters, at most 32 are allowed",
                         source=path, line=number)
    if key == "ATTR" and not set(value.split(",")) <= JOB_ATTRS:
        raise InputError(f"///ATTR {value}: job attributes are {', '.join(sorted(JOB_ATTRS))}",
                         source=path, line=number)
    return key, value


def _tokens(text, path, number) -> list:
    """Split an instruction on spaces, keeping ``"quoted strings"`` whole."""
    tokens = re.findall(r'"[^"]*"|[^\s"]+|"', text)
    if '"' in tokens:
        raise InputError(f"unterminated string in {text!r}", source=path, line=number)
    return tokens


def _decimal(key, raw, low, high, path, number) -> float:
    """``raw`` as a number in ``low..high`` written as a decimal with at most 2 decimals."""
    try:
        value = float(raw)
    except (TypeError, ValueError):
        raise InputError(f"{key} is missing or not a number ({raw!r})", source=path,
                         line=number) from None
    name = key.split()[-1]
    if not low <= value <= high:       # also NaN and infinities
        span = f"in {low:g}..{high:g}" if np.isfinite(high) else f"at least {low:g}"
        raise InputError(f"{name}={raw} is not {span}", source=path, line=number)
    if not DECIMAL.fullmatch(raw):
        raise InputError(f"{name}={raw}: write a decimal number with at most 2 decimals "
                         "(like 25.00)", source=path, line=number)
    return value


def _instruction(text: str, path, number: int) -> Instruction:
    """Parse and check one instruction line (see the module docstring for the grammar)."""
    tokens = _tokens(text, path, number)
    keyword, rest = tokens[0], tokens[1:]
    args = [t for t in rest if "=" not in t or t.startswith('"')]
    options = dict(t.split("=", 1) for t in rest if "=" in t and not t.startswith('"'))
    ins = Instruction(keyword, args, options, text, number)
    if keyword in MOTIONS:
        return _motion(ins, rest, path)
    if keyword == "TIMER":
        if len(rest) != 1 or not rest[0].startswith("T="):
            raise InputError(f"TIMER takes T=<seconds>, got {text!r}", source=path, line=number)
        _decimal("TIMER T", options["T"], *TIMER_RANGE, path, number)
        return ins
    if keyword == "CALL":
        if len(rest) != 1 or not rest[0].startswith("JOB:"):
            raise InputError(f"CALL takes JOB:<name> (a conditional CALL is not supported), "
                             f"got {text!r}", source=path, line=number)
        _job_name(rest[0][4:], path, number, f"CALL {rest[0]}: ")
        return ins
    if keyword in UNSUPPORTED or keyword.startswith("*"):
        raise InputError(f"{keyword} is not supported: stx reads MOVJ and MOVL moves run in "
                         "order (other moves, shifts, speed changes and jumps are refused)",
                         source=path, line=number)
    if keyword in KEPT:
        bad = next((t for t in rest if not TOKEN.fullmatch(t)), None)
        if bad is not None:
            raise InputError(f"{keyword}: unexpected {bad!r} in {text!r}", source=path,
                             line=number)
        return ins
    if POINT_LINE.match(text) or text.startswith("/"):
        raise InputError(f"{text!r} does not belong in the instruction block (after NOP)",
                         source=path, line=number)
    if KEYWORD.fullmatch(keyword):
        raise InputError(f"unknown instruction {keyword}: stx cannot tell whether it moves "
                         "the robot", source=path, line=number)
    raise InputError(f"not an INFORM instruction: {text!r}", source=path, line=number)


def _motion(ins, rest, path):
    """Check a MOVJ/MOVL line: ``C<n>``, its speed, then PL, NWAIT, ACC, DEC at most once each."""
    keyword, number = ins.keyword, ins.line
    speed = MOTIONS[keyword]
    if not rest or not TARGET.fullmatch(rest[0]):
        raise InputError(f"{keyword} needs a C point (position variables and other "
                         f"groups are not supported): {ins.text!r}", source=path, line=number)
    seen = set()
    for tok in rest[1:]:
        key = tok.split("=", 1)[0] if "=" in tok else tok
        if tok.startswith("+"):
            raise InputError(f"coordinated motion ({tok} ...) is not supported", source=path,
                             line=number)
        if key in seen:
            raise InputError(f"{keyword}: {key} is given twice", source=path, line=number)
        if not ("=" in tok and key in (speed, *MOVE_OPTIONS) or tok == "NWAIT"):
            raise InputError(f"{keyword}: unexpected {tok!r} (it takes C<n> {speed}= [PL=] "
                             "[NWAIT] [ACC=] [DEC=])", source=path, line=number)
        seen.add(key)
    high = VJ_RANGE[1] if keyword == "MOVJ" else np.inf
    _decimal(f"{keyword} {speed}", ins.options.get(speed), VJ_RANGE[0], high, path, number)
    if "PL" in ins.options and not re.fullmatch(r"[0-8]", ins.options["PL"]):
        raise InputError(f"PL={ins.options['PL']} is not an integer in 0..8", source=path,
                         line=number)
    for key in ("ACC", "DEC"):
        value = ins.options.get(key)
        low, high = ACC_RANGE
        if value is not None and not (value.isdigit() and low <= int(value) <= high):
            raise InputError(f"{key}={value} is not an integer in {low}..{high}", source=path,
                             line=number)
    return ins
