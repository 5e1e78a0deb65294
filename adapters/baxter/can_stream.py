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

Units: trajectories in radians and seconds; counts are integers.
"""

from __future__ import annotations

import json
import math
import struct
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from stx.core.errors import InputError, LimitError, StxError
from stx.core.trajectory import JointTrajectory

from .playback import check_writable

SYNC_ID = 0x080
RPDO_BASE = 0x200
DEFAULT_COUNTS_PER_RADIAN = 2 ** 20 / (2 * math.pi)
INT32 = (-2 ** 31, 2 ** 31 - 1)


@dataclass(frozen=True)
class CanConfig:
    """How joints map onto the bus.

    joint_names : tuple of str, the platform's joint order
    node_ids : tuple of int (1..127), one per joint
    counts_per_radian : tuple of float (> 0), one per joint; a negative
        value is not allowed: flip a joint's direction on the drive
    rate_hz : cycles per second
    sync_id, rpdo_base : COB-IDs of the SYNC frame and of RPDO1 (plus node id)
    """

    joint_names: tuple
    node_ids: tuple
    counts_per_radian: tuple
    rate_hz: float
    sync_id: int = SYNC_ID
    rpdo_base: int = RPDO_BASE

    def __post_init__(self):
        n = len(self.joint_names)
        if len(self.node_ids) != n or len(self.counts_per_radian) != n:
            raise InputError(f"CAN config needs one node id and one counts_per_radian per joint ({n})")
        for joint, node in zip(self.joint_names, self.node_ids):
            if isinstance(node, bool) or not isinstance(node, int) or not 1 <= node <= 127:
                raise InputError(f"joint {joint!r}: CANopen node id must be an integer 1..127, got {node!r}")
        if len(set(self.node_ids)) != n:
            raise InputError(f"CAN node ids must be distinct, got {list(self.node_ids)}")
        for joint, cpr in zip(self.joint_names, self.counts_per_radian):
            if not isinstance(cpr, (int, float)) or isinstance(cpr, bool) or not math.isfinite(cpr) or cpr <= 0:
                raise InputError(f"joint {joint!r}: counts_per_radian must be a positive number, got {cpr!r}")
        if not isinstance(self.rate_hz, (int, float)) or not math.isfinite(self.rate_hz) or self.rate_hz <= 0:
            raise InputError(f"CAN rate must be a positive number of Hz, got {self.rate_hz!r}")
        ids = [self.rpdo_base + k for k in self.node_ids]
        for name, cob in (("sync_id", self.sync_id), ("rpdo_base", self.rpdo_base)):
            if isinstance(cob, bool) or not isinstance(cob, int) or not 0 < cob <= 0x7FF:
                raise InputError(f"{name} must be an 11-bit COB-ID, got {cob!r}")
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
        config = cls.defaults(platform)
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise InputError(f"not JSON: {exc.msg}", source=path, line=exc.lineno) from None
        except UnicodeDecodeError:
            raise InputError("not a text file", source=path) from None
        if isinstance(data, dict) and platform.name in data and isinstance(data[platform.name], dict):
            data = data[platform.name]
        if not isinstance(data, dict):
            raise InputError("a CAN config is a JSON object", source=path)
        known = {"node_ids", "counts_per_radian", "rate_hz", "sync_id", "rpdo_base"}
        unknown = sorted(set(data) - known)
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


def setpoints(trajectory: JointTrajectory, rate_hz: float) -> JointTrajectory:
    """``trajectory`` sampled every 1/rate_hz s from its start (linear
    interpolation), plus its last sample when that falls between cycles."""
    period = 1.0 / rate_hz
    span = trajectory.duration
    k = np.arange(int(math.floor(span / period + 1e-9)) + 1)
    t = k * period
    if span - t[-1] > 1e-9 * max(1.0, span):
        t = np.append(t, span)
    src_t = trajectory.t - trajectory.t[0]
    q = np.column_stack([np.interp(t, src_t, trajectory.positions[:, j])
                         for j in range(trajectory.dof)])
    return JointTrajectory(t, q, trajectory.joint_names)


def plan_stream(trajectory: JointTrajectory, platform, config: CanConfig) -> StreamPlan:
    """Check and encode: LimitError when the trajectory (or its setpoints at the
    stream's rate) breaks the platform's position or velocity limits, or a
    position does not fit an int32 count."""
    if tuple(trajectory.joint_names) != tuple(config.joint_names):
        raise InputError(f"trajectory joints {list(trajectory.joint_names)} are not the CAN "
                         f"config's {list(config.joint_names)}")
    check_writable(trajectory, platform, "to stream the trajectory")
    points = setpoints(trajectory, config.rate_hz)
    check_writable(points, platform, f"to stream the trajectory at {config.rate_hz:g} Hz")
    raw = np.rint(points.positions * np.asarray(config.counts_per_radian))
    if (raw < INT32[0]).any() or (raw > INT32[1]).any():
        raise LimitError("a target position does not fit the drives' int32 encoder counts")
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
