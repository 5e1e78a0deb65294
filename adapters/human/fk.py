"""Forward kinematics of a whole ASF skeleton, the CMU player's convention.

shared/reference/cmu-asf-amc.md section 3: per bone C (from ``axis``), per
frame M (the dof rotations, Rz Ry Rx for CMU's ``rx ry rz``), local rotation
in global axes L = C M C^-1, composed down the hierarchy G_child = G_parent L,
and p_end(child) = p_end(parent) + G_child (direction * length). The root is
at ``root position`` + (tx, ty, tz) with G_root = C_root M_root C_root^-1.

Translation dofs of bones (``tx ty tz``, not used by CMU) move the bone's
start along its own axes C before its rotation: p_start = p_end(parent) +
G_parent C t. The ``l`` dof (length stretch) adds to the bone's length.
All vectorized over frames; metres, radians, global rest frame (y up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .amc import AmcMotion
from .asf import AsfSkeleton
from .rotations import dof_rotations


@dataclass(frozen=True, eq=False)
class BonePoses:
    """Global poses of one bone over n frames.

    rotation : (n, 3, 3) G, the bone's accumulated rotation (global rest axes).
    start, end : (n, 3) metres.
    """

    rotation: np.ndarray
    start: np.ndarray
    end: np.ndarray


def _translation(values: np.ndarray, dofs) -> np.ndarray:
    out = np.zeros((values.shape[0], 3))
    for k, dof in enumerate(dofs):
        if dof in ("tx", "ty", "tz"):
            out[:, "xyz".index(dof[1])] = values[:, k]
    return out


def skeleton_fk(skeleton: AsfSkeleton, motion: AmcMotion | None = None, frames=None,
                at_rest=(), bones=None) -> dict:
    """Poses of every bone (or of ``bones`` and their ancestors) in every frame.

    Parameters
    ----------
    skeleton : AsfSkeleton
    motion : AmcMotion, optional
        None gives the rest pose (one frame).
    frames : slice or index array, optional
        Frames of ``motion`` to evaluate (all by default).
    at_rest : iterable of str
        Bones (``"root"`` included) held at their rest pose, e.g. the root
        and spine for an arm seen from the body.
    bones : iterable of str, optional
        Only these bones (and what they hang from) are computed.

    Returns
    -------
    dict of str to BonePoses, with ``"root"`` (start = end = root position).
    """
    rest = set(at_rest)
    if motion is None:
        n, take = 1, None
    else:
        take = slice(None) if frames is None else frames
        n = len(np.arange(motion.frames)[take])

    def values(name):
        if motion is None or name in rest or name not in motion.values:
            return None
        return motion.values[name][take]

    wanted = None
    if bones is not None:
        wanted = set()
        for b in bones:
            wanted.update(skeleton.chain_to(b))

    root_vals = values("root")
    c_root = skeleton.root_axis
    position = np.broadcast_to(skeleton.root_position, (n, 3)).copy()
    g_root = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    if root_vals is not None:
        order = skeleton.root_order
        position += _translation(root_vals, order)
        g_root = c_root @ dof_rotations(root_vals, order) @ c_root.T
    out = {"root": BonePoses(g_root, position, position)}
    for name in skeleton.order:
        if wanted is not None and name not in wanted:
            continue
        bone = skeleton.bones[name]
        parent = out[skeleton.parent[name]]
        vals = values(name)
        start = parent.end
        length = bone.length
        if vals is None or not bone.dofs:
            g = parent.rotation
            end = start + g @ bone.offset
        else:
            local = bone.axis @ dof_rotations(vals, bone.dofs) @ bone.axis.T
            g = parent.rotation @ local
            if any(d in ("tx", "ty", "tz") for d in bone.dofs):
                shift = _translation(vals, bone.dofs) @ bone.axis.T
                start = start + np.einsum("nij,nj->ni", parent.rotation, shift)
            if "l" in bone.dofs:
                length = length + vals[:, bone.dofs.index("l")][:, None]
            end = start + np.einsum("nij,j->ni", g, bone.direction) * length
        out[name] = BonePoses(g, start, end)
    return out
