"""A platform built from a serial chain: the common base of the built-in adapters.

Adapters subclass :class:`ChainPlatform`, set the class attributes ``name``,
``aliases``, ``joint_names`` and ``description``, and build their chain and
limits from their own parameter tables. The result satisfies
:class:`stx.core.interfaces.Skeleton`.
"""

from __future__ import annotations

from typing import ClassVar, Mapping

import numpy as np

from .hashing import content_hash
from .kinematics import SerialChain
from .limits import JointLimits
from .potential import potential_trajectories
from .trajectory import JointTrajectory
from .validation import frozen


class ChainPlatform:
    """A platform whose kinematics is one :class:`SerialChain`.

    Parameters
    ----------
    chain : SerialChain
    limits : JointLimits
        In the chain's joint order.
    parameters : dict
        The constructor's keyword parameters, JSON-ready (part of :meth:`definition`).
    home : array-like, shape (dof,), optional
        Neutral configuration, radians; the middle of the limits by default.
    """

    name: ClassVar[str] = ""
    aliases: ClassVar[tuple] = ()
    joint_names: ClassVar[tuple] = ()
    description: ClassVar[str] = ""
    #: Hz at which the platform's controller takes setpoints; retimed
    #: trajectories are sampled at this rate unless asked otherwise.
    controller_rate: ClassVar[float] = 100.0
    #: Whether the platform runs programs. One with no controller of its own is
    #: then driven by the generic one (``stx.adapters.generic``: the chain IK,
    #: trajectory CSV and ROS JSON); a human arm is not.
    programmable: ClassVar[bool] = True
    #: For the default standard motions: the joint whose frame origin is the
    #: shoulder, and the horizontal direction the arm calls ahead (base frame).
    shoulder_joint: ClassVar[int] = 1
    ahead: ClassVar[tuple] = (1.0, 0.0, 0.0)

    def __init__(self, chain: SerialChain, limits: JointLimits, parameters: dict, home=None):
        if chain.joint_names != tuple(self.joint_names) or limits.joint_names != chain.joint_names:
            raise ValueError(f"{type(self).__name__}: chain, limits and joint_names disagree")
        self.chain = chain
        self.limits = limits
        self.parameters = dict(parameters)
        self.home = frozen((limits.lower + limits.upper) / 2 if home is None else home)

    @property
    def dof(self) -> int:
        return self.chain.dof

    def fk(self, q) -> np.ndarray:
        return self.chain.fk(q)

    def fk_all(self, q) -> np.ndarray:
        return self.chain.fk_all(q)

    def tool_positions(self, q) -> np.ndarray:
        return self.chain.tool_positions(q)

    def jacobian(self, q) -> np.ndarray:
        return self.chain.jacobian(q)

    def potential_trajectories(self, n: int = 10000, samples: int = 100,
                               seed: int = 0) -> np.ndarray:
        return potential_trajectories(self, n, samples, seed=seed)

    def standard_motions(self) -> Mapping[str, JointTrajectory]:
        """The shared gestures (:mod:`stx.core.registration.motions`) for registration: by
        default built from the chain (:mod:`stx.core.registration.chain_motions`), once."""
        if "_standard_motions" not in self.__dict__:
            from .registration.chain_motions import chain_standard_motions

            self._standard_motions = chain_standard_motions(self)
        return dict(self._standard_motions)

    def definition(self) -> dict:
        return {"name": self.name, "parameters": self.parameters,
                "chain": self.chain.definition(), "limits": self.limits.to_dict()}

    def definition_hash(self) -> str:
        return content_hash(self.definition())

    def __repr__(self) -> str:
        params = ", ".join(f"{k}={v!r}" for k, v in self.parameters.items())
        return f"{type(self).__name__}({params})"
