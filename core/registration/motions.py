"""Standard motions: the named gestures two platforms both perform.

Every platform that takes part in a registration pair provides
``standard_motions()``: a mapping from a motion name to a
:class:`~stx.core.trajectory.JointTrajectory` in its own joint space. The
names and their meaning are shared by all platforms (the human platform's
are in :mod:`stx.adapters.human.motions`), so that motions of the same name
are the same gesture, sampled at the same phases (:data:`SAMPLES` samples,
minimum-jerk progress), and sample ``i`` of one platform's motion
corresponds to sample ``i`` of another's (the ordered correspondences of
thesis section 3.2):

``"sweep"``
    The straight arm, horizontal at shoulder height, swept across the front
    from pointing to the right side (-90 degrees) to 20 degrees left of
    straight ahead.
``"reach"``
    A forward reach: the hand (tool) moves from in front of the chest to the
    straight arm pointing ahead at shoulder height. For a human (upper arm
    60 degrees below horizontal, elbow bent 100 degrees, equal segments) the
    hand starts 63 % of the arm's length ahead and 11 % below the shoulder;
    robots move their tool on the straight line from that point.
``"raise"``
    The straight arm, pointing ahead, raised from low to high. Robots raise
    it from 45 degrees below the horizontal to 45 degrees above; the human
    arm from hanging down to overhead, a span no robot's joint limits allow,
    so pairs with the human match "sweep" and "reach" only.

"Right", "left", "ahead" are the platform's own. This module also holds the
small numerical helpers the robot adapters use to build their tables:
position-only inverse kinematics on chosen joints, root finding, and a
matched pair of tool paths.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..errors import InputError
from ..trajectory import JointTrajectory

#: Shared motion names, in their canonical order.
STANDARD_MOTIONS = ("sweep", "reach", "raise")
#: Samples per standard motion.
SAMPLES = 50
#: Duration of a robot's standard motion, seconds (registration uses only
#: the order of the samples; 4 s keeps every robot below its speed limits).
DURATION = 4.0
#: The sweep's azimuths (0 ahead, positive to the left), radians.
SWEEP_FROM, SWEEP_TO = np.radians(-90.0), np.radians(20.0)
#: The robots' raise: elevations, radians.
RAISE_FROM, RAISE_TO = np.radians(-45.0), np.radians(45.0)
#: Where the reach starts, as shares of the straight arm's length (ahead, up).
REACH_START = (0.63, -0.11)


def progress(samples: int = SAMPLES) -> np.ndarray:
    """Phase of each sample in [0, 1]: minimum jerk, 10 u^3 - 15 u^4 + 6 u^5 at even times."""
    u = np.linspace(0.0, 1.0, samples)
    return u ** 3 * (10 - 15 * u + 6 * u ** 2)


def reach_targets(shoulder, end, phase) -> np.ndarray:
    """Tool targets (n, 3) of a robot's reach, metres: from REACH_START (shares of
    the straight arm's length ahead of and above ``shoulder``) to the straight
    arm's tool point ``end``, at each ``phase`` (n,) in [0, 1]."""
    shoulder, end = np.asarray(shoulder, dtype=float), np.asarray(end, dtype=float)
    length = np.linalg.norm(end - shoulder)
    ahead = (end - shoulder) / length
    start = shoulder + length * (REACH_START[0] * ahead
                                 + REACH_START[1] * np.array([0.0, 0.0, 1.0]))
    return start + np.outer(phase, end - start)


def trajectory(positions, joint_names) -> JointTrajectory:
    """A standard motion from joint positions (SAMPLES, dof), radians."""
    positions = np.asarray(positions, dtype=float)
    return JointTrajectory(np.linspace(0.0, DURATION, len(positions)), positions, joint_names)


def solve_positions(platform, targets, q_start, joints: Sequence[int],
                    tol: float = 1e-9, max_iter: int = 100) -> np.ndarray:
    """Joint vectors whose tool points reach ``targets``, moving only ``joints``.

    Damped Gauss-Newton on the tool position, warm-started from the previous
    sample. Parameters: ``targets`` (n, 3) metres, base frame; ``q_start``
    (dof,) radians, the first guess; ``joints`` indices of the joints that
    move. Returns (n, dof) radians. Raises InputError when a target is not
    reached to 1e-6 m or a solution leaves the joint limits: a standard
    motion must be feasible.
    """
    targets = np.asarray(targets, dtype=float)
    joints = list(joints)
    q = np.array(q_start, dtype=float)
    out = np.empty((len(targets), q.size))
    limits = platform.limits
    for i, target in enumerate(targets):
        for _ in range(max_iter):
            error = target - platform.tool_positions(q)
            if np.linalg.norm(error) < tol:
                break
            jac = platform.jacobian(q)[:3, joints]
            damping = 1e-6
            step = np.linalg.solve(jac.T @ jac + damping * np.eye(len(joints)), jac.T @ error)
            q[joints] += step
        residual = float(np.linalg.norm(target - platform.tool_positions(q)))
        if not residual <= 1e-6:
            raise InputError(f"{platform.name}: standard motion sample {i} is unreachable "
                             f"(off by {residual:.3g} m)")
        out[i] = q
    bad = (out < limits.lower - 1e-9) | (out > limits.upper + 1e-9)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise InputError(f"{platform.name}: standard motion sample {i} puts joint "
                         f"{limits.joint_names[j]!r} outside its limits")
    return out


def root(fn, lo: float, hi: float, what: str, tol: float = 1e-12) -> float:
    """The root of ``fn`` in [lo, hi] by bisection (a sign change is required)."""
    f_lo = fn(lo)
    if np.sign(f_lo) == np.sign(fn(hi)):
        raise InputError(f"no {what} in [{lo:.4g}, {hi:.4g}]")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        f_mid = fn(mid)
        if np.sign(f_mid) == np.sign(f_lo):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def maximise(fn, lo: float, hi: float, tol: float = 1e-10) -> float:
    """The maximiser of a unimodal ``fn`` on [lo, hi] (golden-section search)."""
    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = fn(c), fn(d)
    while b - a > tol:
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = fn(c)
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = fn(d)
    return 0.5 * (a + b)


def tool_path(platform, motion: JointTrajectory) -> np.ndarray:
    """Tool points (n, 3), metres, of ``platform`` along a standard motion."""
    if tuple(motion.joint_names) != tuple(platform.joint_names):
        raise InputError(f"{platform.name}: a standard motion has joints "
                         f"{list(motion.joint_names)}, expected {list(platform.joint_names)}")
    return platform.tool_positions(motion.positions)


def matched_paths(source, target, names: Sequence[str] | None = None):
    """The two platforms' standard motions of ``names`` as ordered correspondences.

    Returns (source_points, target_points, names): arrays (n, 3) in metres,
    each platform in its own base frame, the motions concatenated in the
    order of ``names`` (default: every name both platforms have, in
    :data:`STANDARD_MOTIONS` order, then others alphabetically). Raises
    InputError when a name is missing on either side or two motions of a
    name have different sample counts.
    """
    src_motions = dict(source.standard_motions())
    dst_motions = dict(target.standard_motions())
    if names is None:
        common = set(src_motions) & set(dst_motions)
        names = [n for n in STANDARD_MOTIONS if n in common]
        names += sorted(common - set(STANDARD_MOTIONS))
    names = list(names)
    if not names:
        raise InputError(f"platforms {source.name!r} and {target.name!r} share no standard "
                         "motion; registration needs at least one matched motion")
    src_paths, dst_paths = [], []
    for name in names:
        for platform, motions in ((source, src_motions), (target, dst_motions)):
            if name not in motions:
                have = ", ".join(sorted(motions)) or "none"
                raise InputError(f"platform {platform.name!r} has no standard motion {name!r} "
                                 f"(it has: {have})")
        a, b = src_motions[name], dst_motions[name]
        if len(a) != len(b):
            raise InputError(f"standard motion {name!r} has {len(a)} samples on "
                             f"{source.name!r} and {len(b)} on {target.name!r}; "
                             "matched motions need equal counts")
        src_paths.append(tool_path(source, a))
        dst_paths.append(tool_path(target, b))
    return np.concatenate(src_paths), np.concatenate(dst_paths), names
