"""Forward kinematics and Jacobians of serial chains of revolute joints.

A chain is ``base · Π_k [origin_k · Rot(axis_k, q_k + offset_k)] · tool``:
each joint rotates about a fixed unit axis of its own frame, and a fixed
transform (``origin``) leads from the previous joint's frame to it. Standard
Denavit-Hartenberg tables (thesis eqs. 3.1-3.7) are one way to build such a
chain (:func:`dh_chain`); the human arm's ASF bones are another.

Everything is vectorized over configurations: ``q`` has shape (..., dof) in
radians, lengths are metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ValidationError
from .validation import check_finite_array, frozen

_CHUNK = 65536  # configurations per block: keeps temporaries in cache


def rot_x(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def homogeneous(rotation, translation) -> np.ndarray:
    """4x4 matrix from a rotation (3, 3) and a translation (3,)."""
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m


def _times_matrix(rot: np.ndarray, a: np.ndarray) -> np.ndarray:
    """``rot @ a`` for a stack ``rot`` (n, 3, 3) and one fixed (3, 3) ``a``.

    Written as three broadcast multiply-adds rather than a matmul: BLAS
    threads a tall (3n, 3) x (3, 3) product, which is slower than this on a
    loaded machine and never faster.
    """
    return rot[:, :, 0:1] * a[0] + rot[:, :, 1:2] * a[1] + rot[:, :, 2:3] * a[2]


def _times_vector(rot: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``rot @ v`` for a stack ``rot`` (n, 3, 3) and one fixed (3,) ``v``: shape (n, 3)."""
    return rot[:, :, 0] * v[0] + rot[:, :, 1] * v[1] + rot[:, :, 2] * v[2]


def _z_to(axis) -> np.ndarray:
    """A rotation (3, 3) whose third column is the unit vector ``axis`` (identity for +z)."""
    z = np.asarray(axis, dtype=float)
    if np.allclose(z, (0, 0, 1)):
        return np.eye(3)
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True, eq=False)
class RevoluteJoint:
    """One revolute joint of a serial chain.

    Parameters
    ----------
    name : str
    origin : array-like, shape (4, 4)
        Fixed transform from the previous joint's frame (after its rotation;
        the chain's base for the first joint) to this joint's frame.
    axis : array-like, shape (3,)
        Rotation axis in this joint's frame (normalized here).
    offset : float
        Added to the joint variable: the rotation is by ``q + offset`` rad.
    """

    name: str
    origin: np.ndarray
    axis: np.ndarray = (0.0, 0.0, 1.0)
    offset: float = 0.0

    def __post_init__(self):
        origin = check_finite_array(self.origin, f"origin of joint {self.name!r}", (4, 4))
        axis = np.asarray(self.axis, dtype=float)
        norm = np.linalg.norm(axis)
        if axis.shape != (3,) or not np.isfinite(norm) or norm < 1e-12:
            raise ValidationError(f"joint {self.name!r}: axis must be a non-zero 3-vector")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "axis", frozen(axis / norm))
        object.__setattr__(self, "offset", float(self.offset))


class SerialChain:
    """A serial chain of revolute joints with a fixed base and tool transform.

    Parameters
    ----------
    joints : sequence of RevoluteJoint
    base : array-like, shape (4, 4), optional
        Platform base frame to the first joint's parent frame.
    tool : array-like, shape (4, 4), optional
        Last joint's frame to the tool frame (the end effector).
    """

    def __init__(self, joints, base=None, tool=None):
        self.joints = tuple(joints)
        if not self.joints:
            raise ValidationError("a chain needs at least one joint")
        self.base = frozen(np.eye(4) if base is None else check_finite_array(base, "base", (4, 4)))
        self.tool = frozen(np.eye(4) if tool is None else check_finite_array(tool, "tool", (4, 4)))
        self.joint_names = tuple(j.name for j in self.joints)
        self._offsets = np.array([j.offset for j in self.joints])
        # Each joint frame is turned by a fixed P_k so that its axis is local z:
        # Rot(axis_k, q) = P_k Rz(q) P_k^T, and the P's fold into the fixed
        # transforms between joints, which makes every joint a cheap z-rotation.
        turns = [_z_to(j.axis) for j in self.joints]
        self._unturn = [p.T for p in turns]
        self._fixed = []  # (rotation, translation) before each joint, then before the tool
        previous = np.eye(3)
        for joint, turn in zip(self.joints, turns):
            self._fixed.append((previous.T @ joint.origin[:3, :3] @ turn,
                                previous.T @ joint.origin[:3, 3]))
            previous = turn
        self._fixed.append((previous.T @ self.tool[:3, :3], previous.T @ self.tool[:3, 3]))

    @property
    def dof(self) -> int:
        return len(self.joints)

    # -- evaluation ---------------------------------------------------------
    def _as_batch(self, q) -> tuple[np.ndarray, tuple]:
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.dof,):
            raise ValidationError(f"joint vector has shape {q.shape}, expected (..., {self.dof})")
        return q.reshape(-1, self.dof) + self._offsets, q.shape[:-1]

    def _walk(self, q: np.ndarray, frames: bool):
        """Rotations (n, [dof+1,] 3, 3) and positions (n, [dof+1,] 3) for a flat batch q (n, dof)."""
        n = q.shape[0]
        rot = np.broadcast_to(self.base[:3, :3], (n, 3, 3)).copy()
        pos = np.broadcast_to(self.base[:3, 3], (n, 3)).copy()
        if frames:
            all_rot = np.empty((n, self.dof + 1, 3, 3))
            all_pos = np.empty((n, self.dof + 1, 3))
        for k in range(self.dof):
            fixed_r, fixed_t = self._fixed[k]
            pos = pos + _times_vector(rot, fixed_t)
            rot = _times_matrix(rot, fixed_r)
            c, s = np.cos(q[:, k])[:, None], np.sin(q[:, k])[:, None]
            x, y = rot[:, :, 0].copy(), rot[:, :, 1]
            rot[:, :, 0] = c * x + s * y       # rot @ Rz(q): turn columns x and y
            rot[:, :, 1] = c * y - s * x
            if frames:
                all_rot[:, k], all_pos[:, k] = _times_matrix(rot, self._unturn[k]), pos
        fixed_r, fixed_t = self._fixed[-1]
        pos = pos + _times_vector(rot, fixed_t)
        rot = _times_matrix(rot, fixed_r)
        if frames:
            all_rot[:, -1], all_pos[:, -1] = rot, pos
            return all_rot, all_pos
        return rot, pos

    def _chunked(self, q, frames: bool):
        flat, lead = self._as_batch(q)
        if flat.shape[0] <= _CHUNK:
            rot, pos = self._walk(flat, frames)
        else:
            parts = [self._walk(flat[i:i + _CHUNK], frames)
                     for i in range(0, flat.shape[0], _CHUNK)]
            rot = np.concatenate([p[0] for p in parts])
            pos = np.concatenate([p[1] for p in parts])
        return rot, pos, lead

    def tool_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """Tool rotation (..., 3, 3) and position (..., 3) in metres."""
        rot, pos, lead = self._chunked(q, frames=False)
        return rot.reshape(lead + (3, 3)), pos.reshape(lead + (3,))

    def fk(self, q) -> np.ndarray:
        """Tool pose as 4x4 matrices, shape (..., 4, 4)."""
        rot, pos = self.tool_pose(q)
        out = np.zeros(rot.shape[:-2] + (4, 4))
        out[..., :3, :3], out[..., :3, 3], out[..., 3, 3] = rot, pos, 1.0
        return out

    def tool_positions(self, q) -> np.ndarray:
        """Tool point only, shape (..., 3), metres."""
        return self.tool_pose(q)[1]

    def fk_all(self, q) -> np.ndarray:
        """Every joint's frame, then the tool frame: shape (..., dof + 1, 4, 4).

        Frame k (k < dof) sits on joint k's axis, after its rotation; its
        origin is the joint's position.
        """
        rot, pos, lead = self._chunked(q, frames=True)
        out = np.zeros(rot.shape[:-2] + (4, 4))
        out[..., :3, :3], out[..., :3, 3], out[..., 3, 3] = rot, pos, 1.0
        return out.reshape(lead + (self.dof + 1, 4, 4))

    def joint_axes(self, q) -> np.ndarray:
        """Each joint's rotation axis in the base frame, shape (..., dof, 3)."""
        rot, _, lead = self._chunked(q, frames=True)
        axes = np.stack([rot[:, k] @ self.joints[k].axis for k in range(self.dof)], axis=1)
        return axes.reshape(lead + (self.dof, 3))

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian of the tool frame, shape (..., 6, dof).

        Rows 0-2 map joint rates (rad/s) to the tool point's linear velocity
        (m/s), rows 3-5 to its angular velocity (rad/s), both in the base frame.
        """
        rot, pos, lead = self._chunked(q, frames=True)
        axes = np.stack([rot[:, k] @ self.joints[k].axis for k in range(self.dof)], axis=1)
        lever = pos[:, -1:, :] - pos[:, :-1, :]
        jac = np.concatenate([np.cross(axes, lever), axes], axis=2)  # (n, dof, 6)
        return np.swapaxes(jac, 1, 2).reshape(lead + (6, self.dof))

    def definition(self) -> dict:
        """Plain description (JSON-ready) that determines the kinematics, for hashing."""
        return {"base": self.base.tolist(), "tool": self.tool.tolist(),
                "joints": [{"name": j.name, "origin": j.origin.tolist(),
                            "axis": j.axis.tolist(), "offset": j.offset} for j in self.joints]}


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH link transform (thesis eq. 3.6), shape (4, 4)."""
    ct, st, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array([[ct, -st * ca, st * sa, a * ct],
                     [st, ct * ca, -ct * sa, a * st],
                     [0.0, sa, ca, d],
                     [0.0, 0.0, 0.0, 1.0]])


def dh_chain(names, rows, base=None, tool=None) -> SerialChain:
    """A chain from a standard Denavit-Hartenberg table (thesis eq. 3.1).

    Parameters
    ----------
    names : sequence of str, length dof
    rows : sequence of (theta_offset, d, a, alpha)
        One row per joint; ``theta = q + theta_offset`` (rad), ``d`` and ``a``
        in metres, ``alpha`` in rad. Link i is
        ``Trans_z(d) Rot_z(theta) Trans_x(a) Rot_x(alpha)``.
    base, tool : array-like, shape (4, 4), optional
        Fixed transforms before the first and after the last row.

    Each joint rotates about z of the previous DH frame, so joint k's frame
    (as reported by :meth:`SerialChain.fk_all`) is DH frame k-1, rotated.
    """
    names, rows = list(names), [tuple(float(v) for v in r) for r in rows]
    if len(names) != len(rows) or any(len(r) != 4 for r in rows):
        raise ValidationError("a DH table needs one (theta_offset, d, a, alpha) row per joint name")
    joints, origin = [], np.eye(4)
    for name, (offset, d, a, alpha) in zip(names, rows):
        joints.append(RevoluteJoint(name, origin, (0.0, 0.0, 1.0), offset))
        # Trans_z(d) commutes with Rot_z(theta), so it moves into the next origin.
        origin = dh_transform(0.0, d, a, alpha)
    tool = origin if tool is None else origin @ np.asarray(tool, dtype=float)
    return SerialChain(joints, base=base, tool=tool)
