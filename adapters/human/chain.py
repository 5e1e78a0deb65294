"""A serial chain whose joint vector is in another order than its joints are applied.

An ASF bone turns by L = C Rz(rz) Ry(ry) Rx(rx) C^-1 (shared/reference/
cmu-asf-amc.md section 3), which is three revolute joints applied rz first,
about C's z, y and x columns, while the AMC lists the values rx ry rz. This
chain keeps the platform's joint order (the ASF dof order) on the outside and
the application order inside.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import ValidationError
from stx.core.kinematics import SerialChain


class PermutedChain(SerialChain):
    """A :class:`SerialChain` whose ``q`` columns are named ``joint_names`` (any order).

    Parameters
    ----------
    joints : sequence of RevoluteJoint
        In the order they are applied, base to tool.
    joint_names : sequence of str
        The same names in the order of the joint vector.
    base, tool : (4, 4), optional
    """

    def __init__(self, joints, joint_names, base=None, tool=None):
        super().__init__(joints, base=base, tool=tool)
        applied = self.joint_names
        names = tuple(joint_names)
        if sorted(names) != sorted(applied) or len(set(names)) != len(names):
            raise ValidationError(f"joint names {names} are not a reordering of {applied}")
        self.applied_names = applied
        self._to_chain = np.array([names.index(n) for n in applied])
        self._to_vector = np.array([applied.index(n) for n in names])
        self.joint_names = names

    def _as_batch(self, q):
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.dof,):
            raise ValidationError(f"joint vector has shape {q.shape}, expected (..., {self.dof})")
        return q.reshape(-1, self.dof)[:, self._to_chain] + self._offsets, q.shape[:-1]

    def fk_all(self, q) -> np.ndarray:
        """Frames of the joints in joint-vector order, then the tool: (..., dof + 1, 4, 4)."""
        frames = super().fk_all(q)
        return frames[..., np.append(self._to_vector, self.dof), :, :]

    def joint_axes(self, q) -> np.ndarray:
        return super().joint_axes(q)[..., self._to_vector, :]

    def jacobian(self, q) -> np.ndarray:
        return super().jacobian(q)[..., self._to_vector]

    def definition(self) -> dict:
        out = super().definition()
        out["joint_vector_order"] = list(self.joint_names)
        return out
