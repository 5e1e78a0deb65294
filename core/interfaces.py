"""The four interfaces every stage of stx is written against.

Units everywhere: metres, radians, seconds (SI). Arrays are numpy float64.
Frames: a platform's coordinates are in its base frame; ``A2B`` transforms
map frame A into frame B.

* :class:`Skeleton`: a platform's kinematic model.
* :class:`Registrar`: finds the similarity transform between two workspaces.
* :class:`Dictionary`: learns bases of motion windows and codes motions on them.
* :class:`Controller`: turns a Cartesian path into the platform's program.

They are :class:`typing.Protocol` classes: an adapter satisfies one by having
the attributes and methods, without inheriting from it. Registrar and
Dictionary follow scikit-learn's estimator conventions: hyper-parameters are
stored unchanged by ``__init__``, ``fit`` does the work and returns ``self``,
learned attributes end in ``_``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Protocol, Sequence, runtime_checkable

import numpy as np

from .limits import JointLimits
from .path import CartesianPath
from .recording import Recording
from .sim3 import Sim3
from .trajectory import JointTrajectory


@runtime_checkable
class Skeleton(Protocol):
    """A platform's kinematic model (a human arm, a robot arm).

    Attributes
    ----------
    name : str
        Registry name of the platform (``"motoman"``).
    joint_names : tuple of str, length dof
        In the order of the joint vector.
    limits : JointLimits
        Position (rad), velocity (rad/s), acceleration (rad/s^2) and jerk
        (rad/s^3) limits, in joint order.
    home : ndarray, shape (dof,)
        A neutral configuration inside the limits, radians.
    """

    name: str
    joint_names: tuple
    limits: JointLimits
    home: np.ndarray

    def fk(self, q) -> np.ndarray:
        """Tool (end-effector) pose for joint vectors ``q`` of shape (..., dof), radians.

        Returns 4x4 homogeneous matrices, shape (..., 4, 4), metres, base frame.
        """

    def fk_all(self, q) -> np.ndarray:
        """Frames of every joint and then of the tool, shape (..., dof + 1, 4, 4).

        The origin of frame k is joint k's position (metres, base frame).
        """

    def tool_positions(self, q) -> np.ndarray:
        """Tool point only, shape (..., 3), metres; the fast path of :meth:`fk`."""

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian of the tool frame, shape (..., 6, dof).

        Rows 0-2: linear velocity of the tool point (m/s per rad/s); rows
        3-5: angular velocity (rad/s per rad/s); base frame.
        """

    def potential_trajectories(self, n: int = 10000, samples: int = 100,
                               seed: int = 0) -> np.ndarray:
        """``n`` random smooth tool paths covering the workspace (thesis 3.1).

        Seeded and reproducible. Returns shape (n, samples, 3), metres.
        """

    def standard_motions(self) -> Mapping[str, JointTrajectory]:
        """Named motions in the platform's joint space (``"sweep"``, ``"reach"``, ...).

        Two platforms' motions of the same name are the same gesture; their
        tool paths seed registration.
        """

    def definition(self) -> dict:
        """JSON-ready description that fully determines the kinematics and
        limits; its content hash keys caches."""


class Registrar(Protocol):
    """Finds ``source2target``, the similarity that maps one point cloud onto another.

    Learned attributes after :meth:`fit`:

    transform_ : Sim3
        Maps source points (metres, source frame) into the target frame.
    rms_ : float
        RMS distance of the inlier correspondences after the fit, metres.
    inlier_fraction_ : float
        Fraction of source points kept as inliers, in [0, 1].
    n_iter_ : int
        Iterations run.
    """

    transform_: Sim3
    rms_: float
    inlier_fraction_: float
    n_iter_: int

    def fit(self, source, target, init: Sim3 | None = None) -> "Registrar":
        """Register ``source`` (n, 3) onto ``target`` (m, 3), metres; returns self.

        ``init`` is the starting guess; raises RegistrationError on divergence.
        """


class Dictionary(Protocol):
    """A learned set of motion bases; codes motion windows as sparse weights.

    Learned attribute after :meth:`fit`:

    components_ : ndarray, shape (n_bases, n_features)
        The bases; a window is a flattened (samples, 3) array of metres.
    """

    components_: np.ndarray

    def fit(self, X, y=None) -> "Dictionary":
        """Learn the bases from windows ``X`` of shape (n_windows, n_features); returns self."""

    def transform(self, X) -> np.ndarray:
        """Codes of windows ``X`` (n_windows, n_features): shape (n_windows, n_bases)."""

    def inverse_transform(self, codes) -> np.ndarray:
        """Windows rebuilt from ``codes`` (n_windows, n_bases): shape (n_windows, n_features)."""


class Controller(Protocol):
    """Turns a Cartesian path in its platform's base frame into that platform's program.

    Controller classes are provided through the ``stx_controllers`` hook and
    built as ``cls(platform)`` with a platform instance.

    Attributes
    ----------
    platform_name : str (class attribute)
        Name of the platform the controller drives.
    formats : tuple of str (class attribute)
        Output file suffixes it writes, lower case (``(".jbi",)``).
    platform : Skeleton
        The platform instance it drives.
    """

    platform_name: str
    formats: tuple
    platform: Skeleton

    def ik(self, path: CartesianPath, orientation: str = "fixed",
           allow_unreachable: bool = False) -> tuple:
        """Joint waypoints for ``path`` at its time stamps: ``(JointTrajectory, report)``.

        ``orientation``: ``source`` (the path's orientations), ``fixed`` (one
        tool orientation) or ``free`` (the platform's choice, away from joint
        limits). The report (JSON-ready dict) has at least
        ``reachable_fraction``, ``unreachable_count``, ``worst_distance``
        (metres outside the workspace) and ``max_joint_step`` (rad). Raises
        UnreachableError naming the count and worst distance unless
        ``allow_unreachable``. Optionally a controller also offers
        ``fit_workspace(source_path, source2target, orientation, progress=None)``
        returning an adjusted Sim3 and a report, for ``--fit-workspace``
        (``progress(fraction)`` is told how far it is).
        """

    def solve(self, path: CartesianPath, **options) -> JointTrajectory:
        """Inverse kinematics and retiming of ``path`` (metres, base frame).

        The result respects every joint's position, velocity, acceleration
        and jerk limit. Raises UnreachableError when the path leaves the
        workspace and LimitError when no limit-respecting timing exists.
        """

    def write(self, trajectory: JointTrajectory, destination: Path, **options) -> Sequence[Path]:
        """Write ``trajectory`` as the platform's own program or file(s), atomically.

        Returns the files written. Refuses (LimitError) a trajectory that
        breaks the platform's limits: such a program is never written.
        Optionally a controller also offers ``check_destination(destination,
        **options)``, raising InputError at once for a destination ``write``
        would refuse (a bad suffix or program name), so that a transfer fails
        before its long work rather than after it. A controller whose class
        attribute ``checks_cell`` is True takes ``cell=`` (a
        :class:`~stx.core.cell.Cell` or None) and refuses, writing nothing, a
        program whose motion between its points leaves it
        (:func:`stx.core.cell.check_program`).
        """

    def read(self, file: Path) -> JointTrajectory:
        """Read a program this controller writes back into a joint trajectory.

        Time stamps are the ones the program implies (for INFORM jobs, from
        each segment's VJ and the axis speeds). Bad files raise InputError
        naming the file and line.
        """


class Reader(Protocol):
    """Reads one file format into a :class:`~stx.core.recording.Recording`.

    Reader classes are provided through the ``stx_readers`` hook and built
    with no arguments.

    Attributes
    ----------
    name : str
        Format name (``"amc"``, ``"msrc12"``, ``"inform"``).
    platform_name : str
        Platform whose motion the files hold (``"human"``, ``"motoman"``).
    extensions : tuple of str
        Usual suffixes, lower case; a hint only, claims are by content.
    options : tuple of str, optional
        The keyword options ``read`` takes besides ``platform``; when a reader
        declares them, the transfer refuses any other by name. A reader without
        it gets whatever options its caller passes.
    """

    name: str
    platform_name: str
    extensions: tuple

    def claims(self, path: Path, head: bytes) -> bool:
        """True when the file is in this format, judged by ``head`` (its first
        4096 bytes) and, only as a tie-break, by its name."""

    def read(self, path: Path, platform=None, **options) -> Recording:
        """Read ``path``; ``platform`` is the source platform instance (None: the
        default model). Bad content raises InputError with file and line."""
