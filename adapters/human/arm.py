"""The right arm of an ASF skeleton as a serial chain (the ``human`` platform's kinematics).

Bones rclavicle, rhumerus, rradius, rwrist, rhand (rfingers and rthumb are
not captured by CMU). The platform frame has its origin at the start of
``rclavicle`` and the axes of the ASF global rest frame (y up, x to the
subject's left, z forward), with the root and spine held at rest. Each bone
contributes its rotation dofs as revolute joints about the columns of its
axis matrix C, applied in reverse dof order (rz, ry, rx for CMU), so that the
chain reproduces L = C M C^-1 composed down the hierarchy; the fixed
translation between two bones is the parent's rest vector direction * length.
"""

from __future__ import annotations

import numpy as np

from stx.core.errors import InputError
from stx.core.kinematics import RevoluteJoint, homogeneous

from .asf import ROTATION_DOFS, AsfSkeleton
from .chain import PermutedChain

ARM_BONES = ("rclavicle", "rhumerus", "rradius", "rwrist", "rhand")
ARM_DOFS = {"rclavicle": ("ry", "rz"), "rhumerus": ("rx", "ry", "rz"), "rradius": ("rx",),
            "rwrist": ("ry",), "rhand": ("rx", "rz")}
JOINT_NAMES = tuple(f"{bone}_{dof}" for bone in ARM_BONES for dof in ARM_DOFS[bone])
#: platform joint k reads AMC bone ``JOINT_SOURCES[k][0]``, value column of dof ``[1]``
JOINT_SOURCES = tuple((bone, dof) for bone in ARM_BONES for dof in ARM_DOFS[bone])


#: Length (m) of the arm from the shoulder to the end of the hand (rhumerus, rradius,
#: rwrist, rhand) that stx takes for a human one: CMU's subjects are about 0.6 to 0.8 m;
#: a zero-length arm coded into NaN, a 22 m one put the hand out of any robot's reach.
ARM_LENGTH_RANGE = (0.1, 2.0)


def check_arm(skeleton: AsfSkeleton) -> None:
    """Raise InputError unless ``skeleton`` has the CMU right arm (bones, hierarchy, dofs)
    of a human's length (ARM_LENGTH_RANGE)."""
    missing = [b for b in ARM_BONES if b not in skeleton.bones]
    if missing:
        raise InputError(f"the skeleton has no right-arm bone(s) {', '.join(missing)}",
                         source=skeleton.source)
    for parent, child in zip(ARM_BONES, ARM_BONES[1:]):
        if skeleton.parent[child] != parent:
            raise InputError(f"bone {child!r} hangs from {skeleton.parent[child]!r}, "
                             f"expected {parent!r}", source=skeleton.source,
                             line=skeleton.bones[child].line)
    for bone in ARM_BONES:
        dofs = skeleton.bones[bone].dofs
        if sorted(dofs) != sorted(ARM_DOFS[bone]):
            raise InputError(f"bone {bone!r} has dofs {' '.join(dofs) or 'none'}, the human arm "
                             f"needs {' '.join(ARM_DOFS[bone])}", source=skeleton.source,
                             line=skeleton.bones[bone].line)
    length = sum(float(np.linalg.norm(skeleton.bones[b].offset)) for b in ARM_BONES[1:])
    low, high = ARM_LENGTH_RANGE
    if not low <= length <= high:
        raise InputError(f"the right arm (rhumerus to rhand) is {length:.3g} m long; a human "
                         f"arm is {low:g} to {high:g} m", source=skeleton.source,
                         line=skeleton.bones["rhumerus"].line)


def arm_chain(skeleton: AsfSkeleton) -> PermutedChain:
    """The right arm of ``skeleton`` as a chain in the platform frame (metres, radians).

    The tool frame is the hand frame G_rhand C_rhand at the end point of rhand.
    """
    check_arm(skeleton)
    joints = []
    translation = np.zeros(3)
    for bone_name in ARM_BONES:
        bone = skeleton.bones[bone_name]
        rotations = [d for d in bone.dofs if d in ROTATION_DOFS][::-1]
        for k, dof in enumerate(rotations):
            origin = homogeneous(np.eye(3), translation if k == 0 else np.zeros(3))
            axis = bone.axis[:, "xyz".index(dof[1])]
            joints.append(RevoluteJoint(f"{bone_name}_{dof}", origin, axis))
        translation = bone.offset
    hand = skeleton.bones["rhand"]
    return PermutedChain(joints, JOINT_NAMES, tool=homogeneous(hand.axis, hand.offset))


def arm_angles(motion, frames=None) -> np.ndarray:
    """The platform joint vector of every frame of an AMC motion: (n, 9) radians."""
    take = slice(None) if frames is None else frames
    columns = []
    for bone, dof in JOINT_SOURCES:
        values = motion.values.get(bone)
        if values is None:
            raise InputError(f"the motion has no values for bone {bone!r}", source=motion.source)
        columns.append(values[take, motion.dofs[bone].index(dof)])
    return np.stack(columns, axis=1)
