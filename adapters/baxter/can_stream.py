"""Streaming a joint trajectory to CAN-bus drives, CANopen style, with python-can.

Every cycle (period 1 / rate) the streamer sends, for each joint, one
synchronous RPDO with COB-ID ``0x200 + node_id`` whose 4 data bytes are the
target position in encoder counts (int32, little-endian), and then one SYNC
frame (COB-ID ``0x080``, no data). CANopen drives in synchronous mode latch
the RPDOs they received and act on them at the SYNC, so all joints of one
cycle move together; a receiver reads a cycle as "the PDOs up to a SYNC".

Nothing here is Baxter-specific: any platform and trajectory work. Defaults
(per robot, overridable with a JSON file, see :meth:`CanConfig.load`):

* node ids 1, 2, ... in the platform's joint order;
* 2^20 counts per revolution (a 20-bit encoder on the joint),
  ``counts_per_radian = 2**20 / (2 pi)`` = 166886.05;
* rate = the platform's ``controller_rate`` (100 Hz for Baxter).

The rate is bounded by what the bus carries: classic CAN runs at most
1 Mbit/s, and a cycle is ``dof`` RPDOs of 4 data bytes plus a SYNC of none.
With an 11-bit identifier a frame of n data bytes takes 47 + 8 n bits
(intermission included) plus at worst (34 + 8 n - 1) // 4 stuff bits: 95
bits per RPDO and 55 for the SYNC, so Baxter's 7 joints need 720 bits a
cycle and a 1 Mbit/s bus carries at most 1388 cycles per second
(:func:`max_rate_hz`; a real bus wants headroom for other traffic). A plan
holds at most :data:`MAX_CYCLES` cycles (a day at 100 Hz), so that one
long trajectory at a high rate cannot exhaust the memory.

Units: trajectories in radians and seconds; counts are integers.
"""

from __future__ import annotations

import math
import struct
import time
from dataclasses import dataclass, field, replace

import numpy as np

from stx.core.errors import InputError, LimitError, StxError
from stx.core.jsonfile import describe, kind, read_json
from stx.core.trajectory import JointTrajectory
from stx.core.verification import check_writable


SYNC_ID = 0x080
RPDO_BASE = 0x200
DEFAULT_COUNTS_PER_RADIAN = 2 ** 20 / (2 * math.pi)
INT32 = (-2 ** 31, 2 ** 31 - 1)
BUS_BITRATE = 1_000_000  # bit/s, classic CAN's highest
MAX_CYCLES = 86400 * 100  # a day at 100 Hz
#: Slowest stream, cycles/s: a drive interpolating between setpoints more than 0.1 s apart
#: would take each as a jump (CANopen interpolated position runs at 1-10 ms cycles).
MIN_RATE_HZ = 10.0


def frame_bits(data_bytes: int) -> int:
    """Worst-case bits of a classic CAN frame with an 11-bit identifier and
    ``data_bytes`` data bytes: 47 + 8 n bits with the 3-bit intermission,
    plus the stuff bits of its 34 + 8 n stuffed bits at worst."""
    return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) // 4


def max_rate_hz(dof: int) -> float:
    """Cycles per second that fill a 1 Mbit/s bus with ``dof`` RPDOs and a SYNC each."""
    return BUS_BITRATE / (dof * frame_bits(4) + frame_bits(0))


def rate_problem(rate, dof: int) -> str | None:
    """Why ``rate`` (cycles per second) is no CAN rate for ``dof`` joints, or None: it must
    be a number from MIN_RATE_HZ to what a 1 Mbit/s bus carries (:func:`max_rate_hz`)."""
    if not _positive(rate):
        return f"CAN rate must be a positive number of Hz, got {describe(rate)}"
    top = math.floor(max_rate_hz(dof))
    if rate < MIN_RATE_HZ:
        return (f"CAN rate {rate:g} Hz is below {MIN_RATE_HZ:g} Hz: a drive would take "
                "setpoints that far apart as jumps")
    if rate > top:
        return (f"CAN rate {rate:g} Hz is more than a 1 Mbit/s bus carries: {dof} RPDOs and a "
                f"SYNC take up to {dof * frame_bits(4) + frame_bits(0)} bits a cycle, at most "
                f"{top} cycles per second")
    return None


@dataclass(frozen=True)
class CanConfig:
    """How joints map onto the bus.

    joint_names : tuple of str, the platform's joint order
    node_ids : tuple of int (1..127), one per joint
    counts_per_radian : tuple of float (> 0), one per joint; a negative
        value is not allowed: flip a joint's direction on the drive
    rate_hz : cycles per second, at most :func:`max_rate_hz` for the joints
    sync_id, rpdo_base : COB-IDs of the SYNC frame and of RPDO1 (plus node id)
    source : the JSON file the config was loaded from, if any (for messages)
    """

    joint_names: tuple
    node_ids: tuple
    counts_per_radian: tuple
    rate_hz: float
    sync_id: int = SYNC_ID
    rpdo_base: int = RPDO_BASE
    source: str | None = field(default=None, compare=False)

    def __post_init__(self):
        n = len(self.joint_names)
        if len(self.node_ids) != n or len(self.counts_per_radian) != n:
            raise InputError(f"CAN config needs one node id and one counts_per_radian per joint ({n})")
        for joint, node in zip(self.joint_names, self.node_ids):
            if isinstance(node, bool) or not isinstance(node, int) or not 1 <= node <= 127:
                raise InputError(f"joint {joint!r}: CANopen node id must be an integer 1..127, "
                                 f"got {describe(node)}")
        if len(set(self.node_ids)) != n:
            raise InputError(f"CAN node ids must be distinct, got {list(self.node_ids)}")
        for joint, cpr in zip(self.joint_names, self.counts_per_radian):
            if not _positive(cpr):
                raise InputError(f"joint {joint!r}: counts_per_radian must be a positive number, "
                                 f"got {describe(cpr)}")
        problem = rate_problem(self.rate_hz, n)
        if problem:
            raise InputError(problem)
        for name, cob in (("sync_id", self.sync_id), ("rpdo_base", self.rpdo_base)):
            if isinstance(cob, bool) or not isinstance(cob, int) or not 0 < cob <= 0x7FF:
                raise InputError(f"{name} must be an 11-bit COB-ID, got {describe(cob)}")
        ids = [self.rpdo_base + k for k in self.node_ids]
        if max(ids) > 0x7FF or self.sync_id in ids:
            raise InputError("RPDO COB-IDs leave the 11-bit range or collide with the SYNC COB-ID")

    @classmethod
    def defaults(cls, platform) -> "CanConfig":
        dof = len(platform.joint_names)
        return cls(tuple(platform.joint_names), tuple(range(1, dof + 1)),
                   (DEFAULT_COUNTS_PER_RADIAN,) * dof, float(platform.controller_rate))

    @classmethod
    def load(cls, path, platform) -> "CanConfig":
        """Defaults overridden by a JSON file.

        The file is an object with any of ``node_ids``, ``counts_per_radian``
        (each a number for every joint, a list in joint order, or an object
        joint name -> value), ``rate_hz``, ``sync_id``, ``rpdo_base``; or an
        object of such objects keyed by robot name (``{"baxter": {...}}``),
        of which the platform's is used.
        """
        config = replace(cls.defaults(platform), source=str(path))
        data = read_json(path)
        if isinstance(data, dict) and platform.name in data:
            data = data[platform.name]
            if not isinstance(data, dict):
                raise InputError(f"the value for {platform.name!r} must be an object of CAN "
                                 f"settings, got {kind(data)}", source=path)
        if not isinstance(data, dict):
            raise InputError(f"a CAN config is a JSON object, got {kind(data)}", source=path)
        known = {"node_ids", "counts_per_radian", "rate_hz", "sync_id", "rpdo_base"}
        unknown = sorted(set(data) - known)
        if unknown and all(isinstance(v, dict) for v in data.values()):
            # keyed by robot name, but not this one's
            raise InputError(f"the CAN config has settings for {', '.join(map(repr, unknown))}, "
                             f"none for {platform.name!r}", source=path)
        if unknown:
            raise InputError(f"unknown CAN config key {unknown[0]!r}; known: {', '.join(sorted(known))}",
                             source=path)
        changes = {}
        for key in ("node_ids", "counts_per_radian"):
            if key in data:
                changes[key] = _per_joint(data[key], key, config, path)
        for key in ("rate_hz", "sync_id", "rpdo_base"):
            if key in data:
                changes[key] = data[key]
        try:
            return replace(config, **changes)
        except InputError as exc:
            raise InputError(exc.reason, source=path) from None

    def to_dict(self) -> dict:
        return {"rate_hz": self.rate_hz, "sync_id": self.sync_id, "rpdo_base": self.rpdo_base,
                "joints": {j: {"node_id": n, "counts_per_radian": c} for j, n, c in
                           zip(self.joint_names, self.node_ids, self.counts_per_radian)}}


def _positive(value) -> bool:
    """Whether ``value`` is a (non-boolean) number, finite as a float, and > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value) and value > 0
    except OverflowError:  # an int too large for a float
        return False


def _per_joint(value, key, config, source) -> tuple:
    names = config.joint_names
    if isinstance(value, dict):
        bad = sorted(set(value) - set(names))
        if bad:
            raise InputError(f"{key}: no joint {bad[0]!r}; joints are {list(names)}", source=source)
        old = list(getattr(config, key))
        return tuple(value.get(j, old[k]) for k, j in enumerate(names))
    if isinstance(value, list):
        if len(value) != len(names):
            raise InputError(f"{key} needs {len(names)} values, got {len(value)}", source=source)
        return tuple(value)
    return (value,) * len(names)


@dataclass(frozen=True, eq=False)
class StreamPlan:
    """What will be sent: cycle times t (m,) s from 0 and counts (m, dof) int64."""

    t: np.ndarray
    counts: np.ndarray
    config: CanConfig


def cycle_count(duration: float, rate_hz: float) -> int:
    """Cycles on the period grid within ``duration`` s (without a last partial one)."""
    return math.floor(duration * rate_hz + 1e-9) + 1


def setpoints(trajectory: JointTrajectory, rate_hz: float) -> JointTrajectory:
    """``trajectory`` sampled every 1/rate_hz s from its start (linear
    interpolation), plus its last sample when that falls between cycles."""
    period = 1.0 / rate_hz
    span = trajectory.duration
    k = np.arange(cycle_count(span, rate_hz))
    t = k * period
    if span - t[-1] > 1e-9 * max(1.0, span):
        t = np.append(t, span)
    src_t = trajectory.t - trajectory.t[0]
    q = np.column_stack([np.interp(t, src_t, trajectory.positions[:, j])
                         for j in range(trajectory.dof)])
    return JointTrajectory(t, q, trajectory.joint_names)


def plan_stream(trajectory: JointTrajectory, platform, config: CanConfig,
                source=None) -> StreamPlan:
    """Check and encode: LimitError when the trajectory (or its setpoints at the
    stream's rate) breaks the platform's position or velocity limits, or a
    position does not fit an int32 count (naming the config file, the joint
    and the cycle); InputError, naming ``source`` (the trajectory's file), when
    the stream would be more than :data:`MAX_CYCLES` cycles."""
    if tuple(trajectory.joint_names) != tuple(config.joint_names):
        raise InputError(f"trajectory joints {list(trajectory.joint_names)} are not the CAN "
                         f"config's {list(config.joint_names)}")
    cycles = cycle_count(trajectory.duration, config.rate_hz)
    if cycles > MAX_CYCLES:
        raise InputError(f"{trajectory.duration:.6g} s at {config.rate_hz:g} Hz is {cycles} "
                         f"cycles; a stream holds at most {MAX_CYCLES} (a day at 100 Hz): lower "
                         "the rate or split the motion", source=source)
    check_writable(trajectory, platform, "to stream the trajectory")
    points = setpoints(trajectory, config.rate_hz)
    check_writable(points, platform, f"to stream the trajectory at {config.rate_hz:g} Hz")
    cpr = np.asarray(config.counts_per_radian)
    raw = np.rint(points.positions * cpr)
    outside = (raw < INT32[0]) | (raw > INT32[1])
    if outside.any():
        k, j = (int(v) for v in np.argwhere(outside)[0])
        where = f"{config.source}: " if config.source else ""
        raise LimitError(f"{where}joint {config.joint_names[j]!r}: the target "
                         f"{points.positions[k, j]:.6g} rad at t = {points.t[k]:.3f} s (cycle {k}) "
                         f"is {raw[k, j]:.6g} counts at counts_per_radian {cpr[j]:g}, beyond the "
                         f"drives' int32 range [{INT32[0]}, {INT32[1]}]")
    return StreamPlan(points.t, raw.astype(np.int64), config)


def cycle_frames(counts_row, config: CanConfig) -> list:
    """The CAN messages of one cycle: one RPDO per joint, then SYNC."""
    import can

    frames = [can.Message(arbitration_id=config.rpdo_base + node, is_extended_id=False,
                          data=struct.pack("<i", int(c)))
              for node, c in zip(config.node_ids, counts_row)]
    frames.append(can.Message(arbitration_id=config.sync_id, is_extended_id=False, data=b""))
    return frames


def open_bus(interface: str, channel: str, **kwargs):
    """A python-can bus; any failure to open it is an InputError of one line."""
    import can

    try:
        return can.Bus(interface=interface, channel=channel, **kwargs)
    except (can.CanError, OSError, ValueError, ImportError, NotImplementedError) as exc:
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"cannot open CAN interface {interface!r} channel {channel!r}: {reason}") \
            from None


def send_plan(plan: StreamPlan, bus, realtime: bool = True, on_cycle=None) -> dict:
    """Send every cycle of ``plan`` on ``bus``; with ``realtime`` each cycle goes
    at its time from the start (absolute schedule, so lateness does not
    accumulate). Returns a report: ``cycles``, ``frames``, ``seconds`` (wall),
    ``planned_seconds``, ``late_cycles`` (sent over one period late) and
    ``max_lateness`` (s)."""
    import can

    period = 1.0 / plan.config.rate_hz
    start = time.perf_counter()
    late, worst, frames = 0, 0.0, 0
    for k, (t, row) in enumerate(zip(plan.t, plan.counts)):
        if realtime:
            wait = start + t - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
            lateness = time.perf_counter() - (start + t)
            worst = max(worst, lateness)
            late += lateness > period
        for msg in cycle_frames(row, plan.config):
            try:
                bus.send(msg, timeout=max(period, 0.1))
            except can.CanError as exc:
                raise StxError(f"CAN send failed at cycle {k} (t = {t:.3f} s): "
                               f"{' '.join(str(exc).split())}") from None
            frames += 1
        if on_cycle is not None:
            on_cycle(k)
    return {"cycles": int(len(plan.t)), "frames": frames,
            "seconds": time.perf_counter() - start, "planned_seconds": float(plan.t[-1]),
            "late_cycles": int(late), "max_lateness": worst if realtime else None}


class CycleDecoder:
    """Rebuilds setpoints from received frames: the RPDOs up to each SYNC are one cycle.

    Feed messages with :meth:`add`; :attr:`cycles` holds one int array of
    counts (dof,) per completed cycle. A cycle with a missing or repeated
    node, or an RPDO that is not 4 bytes, is an InputError naming the cycle.
    """

    def __init__(self, config: CanConfig):
        self.config = config
        self.cycles: list = []
        self._pending: dict = {}
        self._index = {config.rpdo_base + n: k for k, n in enumerate(config.node_ids)}

    def add(self, msg) -> None:
        cycle = len(self.cycles)
        if msg.arbitration_id == self.config.sync_id:
            if len(self._pending) != len(self._index):
                missing = [self.config.joint_names[k] for k in range(len(self._index))
                           if k not in self._pending]
                raise InputError(f"cycle {cycle}: SYNC before the RPDOs of {', '.join(missing)}")
            self.cycles.append(np.array([self._pending[k] for k in range(len(self._index))]))
            self._pending = {}
            return
        k = self._index.get(msg.arbitration_id)
        if k is None:
            return  # other traffic on the bus
        if k in self._pending:
            raise InputError(f"cycle {cycle}: two RPDOs for joint {self.config.joint_names[k]!r}")
        if len(msg.data) != 4:
            raise InputError(f"cycle {cycle}: RPDO 0x{msg.arbitration_id:03X} has {len(msg.data)} bytes, not 4")
        self._pending[k] = struct.unpack("<i", bytes(msg.data))[0]

    def positions(self) -> np.ndarray:
        """Decoded targets (cycles, dof) in radians."""
        return np.array(self.cycles, dtype=float).reshape(-1, len(self._index)) \
            / np.asarray(self.config.counts_per_radian)
