"""The ``.stx`` skill file: a zip of one JSON document and NumPy ``.npy`` arrays.

Members:

``skill.json``
    ``format`` ("stx-skill"), ``version``, ``dictionary_id``, ``platform``,
    ``frame``, ``window`` (duration, overlap, samples, reference),
    ``time`` (``t0``, ``n_samples``, ``dt`` or null), ``n_windows``,
    ``n_bases``, ``budget``, ``stats``, and ``platform_parameters`` when the
    path was measured with a model other than the platform's default (a human
    arm's ``asf``, as an absolute path).
``support.npy``
    uint8: the (n_windows x n_bases) boolean support, row-major, packed 8 to
    a byte (``numpy.packbits``).
``values.npy``
    float16: the non-zero weights in support order.
``anchor.npy``
    float64 (3,): the start point, metres.
``offsets.npy`` (dictionaries relative to the mean)
    float32 (n_windows, 3): window means, metres.
``times.npy`` (non-uniform time stamps only)
    float64 (n_samples,): seconds.

Arrays are read with ``allow_pickle=False``; nothing is ever unpickled. Any
damage (not a zip, a truncated or altered member, a missing member, a wrong
type or shape, NaN) raises :class:`~stx.core.errors.InputError` naming the
file and the member.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from pathlib import Path

import numpy as np

from ..atomic import write_bytes_atomic
from ..errors import InputError
from ..validation import is_real_number
from .skill import Skill
from .windows import WindowSpec

#: The first bytes of a .npy array.
NPY_MAGIC = b"\x93NUMPY"

FORMAT = "stx-skill"
VERSION = 1
JSON_MEMBER = "skill.json"
MAX_MEMBER_BYTES = 1 << 30
#: Plausibility bounds of what a skill file says: time stamps and durations (seconds; a
#: Unix time is 1.7e9 s), samples, and coordinates (metres, as a path CSV's).
MAX_TIME = 1e10
MAX_SAMPLES = 10 ** 9
MAX_COORDINATE = 1000.0


def looks_like_skill(head: bytes) -> bool:
    """Whether a file starting with ``head`` (its first bytes) is a skill file: a zip
    whose first member is ``skill.json``, as :func:`skill_to_bytes` writes it."""
    name = JSON_MEMBER.encode()
    return head[:4] == b"PK\x03\x04" and head[26:28] == len(name).to_bytes(2, "little") \
        and head[30:30 + len(name)] == name


def _npy(array) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, np.ascontiguousarray(array), allow_pickle=False)
    return buffer.getvalue()


def skill_to_bytes(skill: Skill) -> bytes:
    """The ``.stx`` file content of ``skill``."""
    document = {
        "format": FORMAT, "version": VERSION, "dictionary_id": skill.dictionary_id,
        "platform": skill.platform, "frame": skill.frame, "window": skill.window.to_dict(),
        "time": {"t0": skill.t0, "n_samples": skill.n_samples,
                 "dt": skill.dt if skill.times is None else None},
        "n_windows": skill.n_windows, "n_bases": skill.n_bases, "budget": skill.budget,
        "stats": skill.stats,
    }
    if skill.platform_parameters:
        document["platform_parameters"] = skill.platform_parameters
    members = {JSON_MEMBER: json.dumps(document, indent=1, sort_keys=True).encode(),
               "support.npy": _npy(np.packbits(skill.support.ravel())),
               "values.npy": _npy(skill.values.astype(np.float16)),
               "anchor.npy": _npy(skill.anchor.astype(np.float64))}
    if skill.offsets is not None:
        members["offsets.npy"] = _npy(skill.offsets.astype(np.float32))
    if skill.times is not None:
        members["times.npy"] = _npy(np.asarray(skill.times, dtype=np.float64))
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def write_skill(skill: Skill, path) -> Path:
    """Write ``skill`` to ``path`` atomically; returns the path."""
    return write_bytes_atomic(path, skill_to_bytes(skill))


class _Reader:
    def __init__(self, path, archive: zipfile.ZipFile):
        self.path = path
        self.archive = archive
        self.names = set(archive.namelist())

    def fail(self, reason, member=None):
        where = f"{member}: " if member else ""
        raise InputError(f"{where}{reason}", source=self.path)

    def raw(self, member, required=True):
        if member not in self.names:
            if required:
                self.fail("missing from the skill file", member)
            return None
        if self.archive.getinfo(member).file_size > MAX_MEMBER_BYTES:
            self.fail("is implausibly large", member)
        try:
            return self.archive.read(member)
        except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError, ValueError) as exc:
            self.fail(f"is damaged ({exc})", member)
        except Exception as exc:  # zlib.error and friends from a corrupt stream
            self.fail(f"is damaged ({type(exc).__name__}: {exc})", member)

    def array(self, member, dtype, shape=None, required=True):
        data = self.raw(member, required)
        if data is None:
            return None
        if not data.startswith(NPY_MAGIC):  # else numpy takes it for a pickle, and says so
            self.fail("is not a .npy array (no NUMPY header)", member)
        try:
            array = np.load(io.BytesIO(data), allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            self.fail(f"is not a readable .npy array ({exc})", member)
        if not isinstance(array, np.ndarray) or array.dtype != np.dtype(dtype):
            self.fail(f"has type {getattr(array, 'dtype', type(array))}, expected {dtype}", member)
        if shape is not None and array.shape != shape:
            self.fail(f"has shape {array.shape}, expected {shape}", member)
        if array.dtype.kind == "f" and not np.isfinite(array).all():
            index = tuple(int(i) for i in np.argwhere(~np.isfinite(array))[0])
            self.fail(f"has a non-finite value at index {index}", member)
        return array


def _field(reader, document, key, kind, what=None):
    value = document.get(key)
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        reader.fail(f"field {key!r} is {value!r}, expected {what or kind.__name__}", JSON_MEMBER)
    return value


def read_skill(path) -> Skill:
    """Read a ``.stx`` file; any damage raises InputError naming the file."""
    path = Path(path)
    try:
        archive = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        raise InputError(f"not an stx skill file: it is not a complete zip archive ({exc})",
                         source=path) from None
    with archive:
        reader = _Reader(path, archive)
        try:
            bad = archive.testzip()
        except Exception as exc:  # a truncated or altered stream
            reader.fail(f"the archive is damaged ({type(exc).__name__}: {exc})")
        if bad is not None:
            reader.fail("fails its checksum (the file is damaged)", bad)
        try:
            document = json.loads(reader.raw(JSON_MEMBER).decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            reader.fail(f"is not valid JSON ({exc})", JSON_MEMBER)
        if not isinstance(document, dict) or document.get("format") != FORMAT:
            reader.fail(f"is not an stx skill (format {document.get('format') if isinstance(document, dict) else None!r})",
                        JSON_MEMBER)
        if document.get("version") != VERSION:
            reader.fail(f"has version {document.get('version')!r}; this stx reads version "
                        f"{VERSION}", JSON_MEMBER)
        dictionary_id = _field(reader, document, "dictionary_id", str)
        platform = _field(reader, document, "platform", str)
        frame = _field(reader, document, "frame", str)
        n_windows = _field(reader, document, "n_windows", int, "a whole number")
        n_bases = _field(reader, document, "n_bases", int, "a whole number")
        window = _field(reader, document, "window", dict, "an object")
        time = _field(reader, document, "time", dict, "an object")
        if n_windows < 1 or not 1 <= n_bases <= 4096:
            reader.fail(f"has {n_windows} windows of {n_bases} bases", JSON_MEMBER)
        if not frame:
            reader.fail("field 'frame' is empty, expected the frame's name", JSON_MEMBER)
        try:
            spec = WindowSpec.from_dict(window)
        except InputError as exc:
            reader.fail(f"window: {exc.reason}", JSON_MEMBER)
        except (KeyError, TypeError, ValueError) as exc:
            reader.fail(f"window is incomplete ({type(exc).__name__}: {exc})", JSON_MEMBER)
        t0 = _number(reader, time, "t0", "time.t0")
        n_samples = _field(reader, time, "n_samples", int, "a whole number")
        dt = None if time.get("dt") is None else _number(reader, time, "dt", "time.dt")
        if not (abs(t0) <= MAX_TIME and 1 <= n_samples <= MAX_SAMPLES and (dt is None or (
                (dt > 0 or dt == 0 and n_samples == 1) and dt * (n_samples - 1) <= MAX_TIME))):
            step = "" if dt is None or n_samples == 1 or dt > 0 else \
                ": the time step must be positive"
            reader.fail(f"has an impossible time base (t0 {t0:g}, {n_samples:g} samples, dt "
                        f"{dt if dt is None else format(dt, 'g')}){step}", JSON_MEMBER)
        packed = reader.array("support.npy", np.uint8, (math.ceil(n_windows * n_bases / 8),))
        bits = np.unpackbits(packed)
        if bits[n_windows * n_bases:].any():
            reader.fail("has bits set beyond its windows' support", "support.npy")
        support = bits[:n_windows * n_bases].astype(bool).reshape(n_windows, n_bases)
        values = reader.array("values.npy", np.float16, (int(support.sum()),))
        anchor = reader.array("anchor.npy", np.float64, (3,))
        offsets = reader.array("offsets.npy", np.float32, (n_windows, 3),
                               required=spec.reference == "mean")
        times = reader.array("times.npy", np.float64, (n_samples,), required=dt is None)
        if times is not None and n_samples > 1 and (np.diff(times) <= 0).any():
            reader.fail("time stamps do not increase", "times.npy")
        if times is not None and (times[0] != t0 or np.abs(times).max() > MAX_TIME):
            reader.fail(f"time stamps run from {times[0]:g} s (t0 is {t0:g} s) to "
                        f"{times[-1]:g} s", "times.npy")
        for member, array in (("anchor.npy", anchor), ("offsets.npy", offsets)):
            if array is not None and array.size and np.abs(array).max() > MAX_COORDINATE:
                reader.fail(f"has a coordinate of {np.abs(array).max():g} m, beyond "
                            f"+-{MAX_COORDINATE:g} m", member)
        budget = document.get("budget", {})
        if not isinstance(budget, dict):
            reader.fail(f"field 'budget' is {budget!r}, expected an object", JSON_MEMBER)
        stats = document.get("stats", {})
        if not isinstance(stats, dict):
            reader.fail(f"field 'stats' is {stats!r}, expected an object", JSON_MEMBER)
        for key in ("rmse", "max_error"):  # reported by a transfer of the skill
            if key in stats and not (is_real_number(stats[key]) and stats[key] >= 0):
                reader.fail(f"field 'stats.{key}' is {stats[key]!r}, expected metres >= 0",
                            JSON_MEMBER)
        parameters = document.get("platform_parameters", {})
        if not isinstance(parameters, dict):
            reader.fail(f"field 'platform_parameters' is {parameters!r}, expected an object",
                        JSON_MEMBER)
        try:
            return Skill(dictionary_id, platform, frame, spec, t0, n_samples, dt, times, support,
                         values, anchor, offsets, budget, stats, parameters)
        except InputError as exc:
            reader.fail(exc.reason)



def _number(reader, document, key, name):
    """``document[key]`` as a finite float, or the reader's error naming field ``name``."""
    value = document.get(key)
    if not is_real_number(value):
        reader.fail(f"field {name!r} is {value!r}, expected a number", JSON_MEMBER)
    return float(value)
