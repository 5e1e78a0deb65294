"""The data of a parsed ASF skeleton (SI units), shared by the parser, FK and the platform."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Bone:
    """One ASF bone (SI units).

    Attributes
    ----------
    name : str
    direction : ndarray, shape (3,)
        Unit vector from the bone's start to its end, global rest frame.
    length : float
        Metres.
    axis : ndarray, shape (3, 3)
        C, the bone's local axes in the global rest frame (columns).
    dofs : tuple of str
        Subset of rx ry rz tx ty tz l, in the order the AMC values appear.
    limits : tuple of (float, float)
        One (lower, upper) pair per dof; radians for rotations, metres for
        translations and ``l``; infinite bounds allowed.
    line : int
        Line of the bone's ``begin``.
    """

    name: str
    direction: np.ndarray
    length: float
    axis: np.ndarray
    dofs: tuple
    limits: tuple
    line: int = 0

    @property
    def offset(self) -> np.ndarray:
        """direction * length: the bone's rest vector, metres, shape (3,)."""
        return self.direction * self.length


@dataclass(frozen=True, eq=False)
class AsfSkeleton:
    """A parsed ASF file.

    Attributes
    ----------
    name : str
    source : str
        File the skeleton came from ("built-in" for stx's generic arm).
    metres_per_unit : float
        Metres per file length unit (CMU: 0.056444).
    angle_unit : {"deg", "rad"}
        Angle unit of the file (and the default of its AMC files).
    root_order : tuple of str
        Root dofs in AMC value order, lower case (CMU: tx ty tz rx ry rz).
    root_position : ndarray, shape (3,)
        Metres.
    root_axis : ndarray, shape (3, 3)
        C of the root, from ``orientation`` and ``axis``.
    bones : dict of str to Bone
        In file order.
    parent : dict of str to str
        Each bone's parent ("root" for the first level).
    """

    name: str
    source: str
    metres_per_unit: float
    angle_unit: str
    root_order: tuple
    root_position: np.ndarray
    root_axis: np.ndarray
    bones: dict
    parent: dict
    documentation: str = ""
    order: tuple = field(default=())

    def children(self, name: str) -> list:
        return [b for b, p in self.parent.items() if p == name]

    def chain_to(self, name: str) -> list:
        """Bones from the first level down to ``name`` (inclusive), parents first."""
        chain = [name]
        while self.parent[chain[-1]] != "root":
            chain.append(self.parent[chain[-1]])
        return chain[::-1]
