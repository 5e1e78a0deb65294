"""Conformance checks that plugin authors run in their own tests.

::

    from stx.plugins.testing import check_platform_class, check_skeleton

    def test_my_robot_conforms():
        check_platform_class(MyRobot)
        check_skeleton(MyRobot())

Each check raises AssertionError with a message saying what is wrong.
"""

from __future__ import annotations

import json

import numpy as np

from stx.core.interfaces import Skeleton
from stx.core.limits import JointLimits
from stx.core.trajectory import JointTrajectory


def _fail(message: str):
    raise AssertionError(message)


def check_platform_class(cls) -> None:
    """The class attributes the registry reads: name, aliases, joint_names, description."""
    name = getattr(cls, "name", None)
    if not isinstance(name, str) or not name or name != name.lower() or " " in name:
        _fail(f"{cls!r}.name must be a non-empty lower-case word, got {name!r}")
    aliases = getattr(cls, "aliases", ())
    if not isinstance(aliases, tuple) or not all(isinstance(a, str) and a for a in aliases):
        _fail(f"{name}: aliases must be a tuple of non-empty strings, got {aliases!r}")
    joints = getattr(cls, "joint_names", None)
    if not isinstance(joints, tuple) or not joints or len(set(joints)) != len(joints):
        _fail(f"{name}: joint_names must be a non-empty tuple of unique names, got {joints!r}")
    if not isinstance(getattr(cls, "description", ""), str):
        _fail(f"{name}: description must be a string")


def _random_configs(limits: JointLimits, n: int, rng) -> np.ndarray:
    # Stay 5 % inside the limits so finite differences do not cross them.
    span = limits.upper - limits.lower
    return rng.uniform(limits.lower + 0.05 * span, limits.upper - 0.05 * span,
                       size=(n, limits.dof))


def _rotation_log(r: np.ndarray) -> np.ndarray:
    """Axis-angle vector (..., 3) of rotations (..., 3, 3), for small angles."""
    skew = (r - np.swapaxes(r, -1, -2)) / 2
    return np.stack([skew[..., 2, 1], skew[..., 0, 2], skew[..., 1, 0]], axis=-1)


def check_skeleton(skeleton, n_configs: int = 20, seed: int = 0,
                   jacobian_tol: float = 1e-6) -> None:
    """Check that ``skeleton`` honours the :class:`~stx.core.interfaces.Skeleton` contract.

    Shapes of every method, proper rotations, agreement between fk, fk_all and
    tool_positions, the Jacobian against central finite differences (relative
    ``jacobian_tol`` of the largest entry), seeded potential trajectories, a
    JSON-ready definition, standard motions within the limits.
    """
    if not isinstance(skeleton, Skeleton):
        missing = [m for m in ("name", "joint_names", "limits", "home", "fk", "fk_all",
                               "tool_positions", "jacobian", "potential_trajectories",
                               "standard_motions", "definition") if not hasattr(skeleton, m)]
        _fail(f"{skeleton!r} lacks Skeleton members: {missing}")
    name = skeleton.name
    limits = skeleton.limits
    if not isinstance(limits, JointLimits):
        _fail(f"{name}: limits must be a JointLimits, got {type(limits).__name__}")
    if tuple(limits.joint_names) != tuple(skeleton.joint_names):
        _fail(f"{name}: limits are for joints {limits.joint_names}, not {skeleton.joint_names}")
    dof = limits.dof
    home = np.asarray(skeleton.home, dtype=float)
    if home.shape != (dof,) or (home < limits.lower).any() or (home > limits.upper).any():
        _fail(f"{name}: home {home} is not a ({dof},) vector inside the limits")

    rng = np.random.default_rng(seed)
    q = _random_configs(limits, n_configs, rng)
    poses = np.asarray(skeleton.fk(q))
    if poses.shape != (n_configs, 4, 4):
        _fail(f"{name}: fk of ({n_configs}, {dof}) gave shape {poses.shape}, "
              f"expected ({n_configs}, 4, 4)")
    if not np.allclose(poses[:, 3], [0, 0, 0, 1]):
        _fail(f"{name}: fk last rows are not (0, 0, 0, 1)")
    rot = poses[:, :3, :3]
    if not np.allclose(rot @ np.swapaxes(rot, 1, 2), np.eye(3), atol=1e-9) or \
            not np.allclose(np.linalg.det(rot), 1.0, atol=1e-9):
        _fail(f"{name}: fk rotations are not proper rotations")
    single = np.asarray(skeleton.fk(q[0]))
    if single.shape != (4, 4) or not np.allclose(single, poses[0], atol=1e-12):
        _fail(f"{name}: fk of one (dof,) vector differs from the batched result")
    frames = np.asarray(skeleton.fk_all(q))
    if frames.shape != (n_configs, dof + 1, 4, 4):
        _fail(f"{name}: fk_all gave shape {frames.shape}, expected ({n_configs}, {dof + 1}, 4, 4)")
    if not np.allclose(frames[:, -1], poses, atol=1e-12):
        _fail(f"{name}: the last frame of fk_all is not the fk tool pose")
    tips = np.asarray(skeleton.tool_positions(q))
    if tips.shape != (n_configs, 3) or not np.allclose(tips, poses[:, :3, 3], atol=1e-12):
        _fail(f"{name}: tool_positions disagrees with fk")

    jac = np.asarray(skeleton.jacobian(q))
    if jac.shape != (n_configs, 6, dof):
        _fail(f"{name}: jacobian gave shape {jac.shape}, expected ({n_configs}, 6, {dof})")
    h = 1e-6
    numeric = np.empty_like(jac)
    for k in range(dof):
        step = np.zeros(dof)
        step[k] = h
        plus, minus = np.asarray(skeleton.fk(q + step)), np.asarray(skeleton.fk(q - step))
        numeric[:, :3, k] = (plus[:, :3, 3] - minus[:, :3, 3]) / (2 * h)
        delta = plus[:, :3, :3] @ np.swapaxes(minus[:, :3, :3], 1, 2)
        numeric[:, 3:, k] = _rotation_log(delta) / (2 * h)
    err = np.abs(jac - numeric).max()
    scale = max(np.abs(numeric).max(), 1e-3)
    if err > jacobian_tol * scale + 1e-8:
        _fail(f"{name}: jacobian differs from finite differences by {err:.3g} "
              f"(largest entry {scale:.3g})")

    trajs = np.asarray(skeleton.potential_trajectories(n=8, samples=16, seed=seed))
    if trajs.shape != (8, 16, 3) or not np.isfinite(trajs).all():
        _fail(f"{name}: potential_trajectories(n=8, samples=16) gave shape {trajs.shape}")
    again = np.asarray(skeleton.potential_trajectories(n=8, samples=16, seed=seed))
    other = np.asarray(skeleton.potential_trajectories(n=8, samples=16, seed=seed + 1))
    if not np.array_equal(trajs, again):
        _fail(f"{name}: potential_trajectories is not reproducible for a given seed")
    if np.allclose(trajs, other):
        _fail(f"{name}: potential_trajectories ignores its seed")

    definition = skeleton.definition()
    try:
        json.dumps(definition)
    except (TypeError, ValueError) as exc:
        _fail(f"{name}: definition() is not JSON-ready: {exc}")

    for motion_name, motion in skeleton.standard_motions().items():
        if not isinstance(motion, JointTrajectory):
            _fail(f"{name}: standard motion {motion_name!r} is not a JointTrajectory")
        if motion.joint_names != tuple(skeleton.joint_names):
            _fail(f"{name}: standard motion {motion_name!r} has joints {motion.joint_names}")
        outside = (motion.positions < limits.lower - 1e-9) | (motion.positions > limits.upper + 1e-9)
        if outside.any():
            _fail(f"{name}: standard motion {motion_name!r} leaves the joint limits")
