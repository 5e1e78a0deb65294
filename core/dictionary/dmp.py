"""Discrete dynamic movement primitives (thesis section 3.4, eqs. 3.33-3.39).

Transformation system, canonical system and forcing term::

    tau v' = K (g - x) - D v + A f(s)            (3.33)
    tau x' = v                                    (3.34)
    tau s' = -alpha_s s,  s(0) = 1                (3.36)
    f(s)   = sum_i psi_i(s) w_i / sum_i psi_i(s) * s          (3.37)
    psi_i(s) = exp(-(s - c_i)^2 / (2 sigma_i^2))              (3.38)

with K = alpha_z beta_z and D = alpha_z (critically damped for beta_z =
alpha_z / 4). Fitting inverts eq. 3.33 for the forcing term along the
demonstration (eq. 3.39, ``f = A^-1 (tau v' - K (g - x) + D v)``) and
finds each kernel's parameters by locally weighted regression (Schaal,
Atkeson and Vijayakumar 2002). Each kernel holds a local linear model
``w_i + b_i (s - c_i)`` of the forcing term rather than eq. 3.37's constant
``w_i`` (the constant-only fit, ``w_i = (s^T Psi_i f) / (s^T Psi_i s)``, is
biased by the kernel width; the local slope removes most of that bias: on a
1,000-sample reach with 50 kernels the fit error falls from 0.1 mm to
0.005 mm, see benchmarks/bench_dmp.py).

``A`` is the amplitude of the forcing term. The thesis (eq. 3.37) uses
``A = diag(g - x0)``, each axis scaled by how far it moved: when an axis
that barely moved must move far, its forcing term (which carries the
path's wiggles on that axis) is blown up by the ratio and the path swings
off. ``scaling="similarity"`` instead scales the whole forcing vector by
the similarity ``M = s R`` that maps the demonstrated displacement
``g - x0`` onto the new one ``g' - x0'`` (R the smallest rotation, s the
ratio of lengths), as in Koutras and Doulgeri (2020); the generalised path
is then exactly ``x0' + M (x(t) - x0)``: the demonstration's shape, turned
and uniformly scaled. When the demonstration ends (almost) where it began,
no rotation is defined and ``M`` is the identity: the spring carries the
path to the new goal.

Rollouts start with the demonstration's initial velocity (mapped by ``M``),
so a window cut from the middle of a motion is reproduced from its first
sample. They integrate the ODE with classic Runge-Kutta on a fine grid and
interpolate with cubic Hermite polynomials (positions and velocities).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

SCALINGS = ("similarity", "axis")


def smallest_rotation(a, b) -> np.ndarray:
    """The rotation (d x d) that turns direction ``a`` onto ``b`` about their common plane.

    Both are non-zero vectors of length d. For opposite vectors any
    half-turn that maps one onto the other is returned.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a = a / np.linalg.norm(a)
    b = b / np.linalg.norm(b)
    d = a.size
    c = float(a @ b)
    if c < -1 + 1e-12:
        # a half-turn in the plane of a and any direction p perpendicular to it
        helper = np.eye(d)[int(np.argmin(np.abs(a)))]
        p = helper - (helper @ a) * a
        p /= np.linalg.norm(p)
        return np.eye(d) - 2 * np.outer(a, a) - 2 * np.outer(p, p)
    w = np.outer(b, a) - np.outer(a, b)
    return np.eye(d) + w + (w @ w) / (1 + c)


class DMP:
    """A discrete DMP of a d-dimensional demonstration.

    Parameters
    ----------
    n_kernels : int
        Gaussian kernels of the forcing term (eq. 3.38), spread evenly in time.
    alpha_z : float
        Damping D; the spring is K = alpha_z * beta_z.
    beta_z : float or None
        None: alpha_z / 4 (critical damping).
    alpha_s : float
        Decay of the canonical system (eq. 3.36); s falls from 1 to
        exp(-alpha_s) over the demonstration.
    scaling : {"similarity", "axis"}
        How the forcing term follows a new start and goal (see the module).
    width : float
        Kernel width as a multiple of the spacing of neighbouring centres.
    substeps : int
        Integration steps per demonstration sample interval.

    Attributes (after :meth:`fit`)
    ------------------------------
    weights_, slopes_ : ndarray, shape (n_kernels, d)
        The kernels' local linear models (locally weighted regression).
    start_, goal_ : ndarray, shape (d,)
    start_velocity_ : ndarray, shape (d,)
        Demonstrated velocity at t = 0 (units per second).
    duration_ : float
        Seconds.
    amplitude_ : ndarray, shape (d,)
        The diagonal of A for the demonstration.
    """

    def __init__(self, n_kernels: int = 50, alpha_z: float = 25.0, beta_z: float | None = None,
                 alpha_s: float = 2.0, scaling: str = "similarity", width: float = 0.35,
                 substeps: int = 2):
        if scaling not in SCALINGS:
            raise InputError(f"DMP scaling must be one of {SCALINGS}, got {scaling!r}")
        if int(n_kernels) < 1:
            raise InputError(f"a DMP needs at least one kernel, got {n_kernels!r}")
        self.n_kernels = int(n_kernels)
        self.alpha_z = float(alpha_z)
        self.beta_z = self.alpha_z / 4 if beta_z is None else float(beta_z)
        self.alpha_s = float(alpha_s)
        self.scaling = scaling
        self.width = float(width)
        self.substeps = int(substeps)
        times = np.linspace(0.0, 1.0, self.n_kernels)
        self.centers = np.exp(-self.alpha_s * times)
        spacing = np.abs(np.diff(self.centers))
        spacing = np.append(spacing, spacing[-1]) if spacing.size else np.array([1.0])
        self.sigmas = self.width * spacing

    # -- the model ----------------------------------------------------------------
    @property
    def spring(self) -> float:
        return self.alpha_z * self.beta_z

    def phase(self, t, tau):
        """Canonical state s at times t (eq. 3.36 solved): exp(-alpha_s t / tau)."""
        return np.exp(-self.alpha_s * np.asarray(t, dtype=float) / tau)

    def kernels(self, s) -> np.ndarray:
        """psi_i(s) of eq. 3.38, shape s.shape + (n_kernels,)."""
        s = np.asarray(s, dtype=float)[..., None]
        return np.exp(-((s - self.centers) ** 2) / (2 * self.sigmas ** 2))

    def forcing(self, s) -> np.ndarray:
        """f(s) of eq. 3.37 with the learned local models, shape s.shape + (d,).

        Each kernel carries a local linear model ``w_i + b_i (s - c_i)``
        (with ``b_i = 0`` this is eq. 3.37's constant weight ``w_i``).
        """
        s = np.asarray(s, dtype=float)
        psi = self.kernels(s)                                    # (..., N)
        offset = s[..., None] - self.centers                     # (..., N)
        # one vector-matrix product per sample (stacked): the same arithmetic, bit for bit,
        # as one sample at a time; and no multi-threaded BLAS call, whose spinning threads
        # slow the Runge-Kutta loop after it several times over on a busy machine
        local = np.matmul(psi[..., None, :], self.weights_)[..., 0, :] \
            + np.matmul((psi * offset)[..., None, :], self.slopes_)[..., 0, :]
        return local / np.maximum(psi.sum(axis=-1, keepdims=True), 1e-300) * s[..., None]

    def _amplitude(self, displacement, extent):
        floor = 1e-3 * max(float(extent), 1e-12)
        if self.scaling == "axis":
            return np.where(np.abs(displacement) > floor, displacement, 1.0)
        norm = float(np.linalg.norm(displacement))
        return np.full(displacement.shape, norm if norm > floor else 1.0)

    # -- fitting --------------------------------------------------------------------
    def fit(self, t, y) -> "DMP":
        """Learn from a demonstration ``y`` (n, d) at times ``t`` (n,) seconds; returns self."""
        from scipy.interpolate import CubicSpline

        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        if t.ndim != 1 or y.shape[0] != t.size or t.size < 4:
            raise InputError(f"a DMP demonstration needs matching times (n,) and values (n, d) "
                             f"with n >= 4, got {t.shape} and {y.shape}")
        if not (np.isfinite(t).all() and np.isfinite(y).all()):
            raise InputError("a DMP demonstration contains NaN or infinite values")
        if (np.diff(t) <= 0).any():
            raise InputError("a DMP demonstration's time stamps must increase")
        tau = float(t[-1] - t[0])
        rel = t - t[0]
        spline = CubicSpline(rel, y, axis=0)
        yd, ydd = spline(rel, 1), spline(rel, 2)
        self.start_, self.goal_ = y[0].copy(), y[-1].copy()
        self.start_velocity_ = yd[0].copy()
        self.duration_ = tau
        self.samples_ = t.size
        self.extent_ = float(np.ptp(y, axis=0).max())
        self.amplitude_ = self._amplitude(self.goal_ - self.start_, self.extent_)
        # eq. 3.39: f = A^-1 (tau^2 x'' - K (g - x) + D tau x')
        target = (tau ** 2 * ydd - self.spring * (self.goal_ - y) + self.alpha_z * tau * yd) \
            / self.amplitude_
        s = self.phase(rel, tau)
        self.weights_, self.slopes_ = self._regress(s, target)
        return self

    def _regress(self, s, target):
        """Locally weighted linear regression of ``target`` (n, d) on the phase ``s`` (n,).

        For each kernel i, weighted least squares (weights psi_i(s_t)) of
        ``target_t`` on ``s_t * (w_i + b_i (s_t - c_i))``; the constant-only
        model would be ``w_i = (s^T Psi_i f) / (s^T Psi_i s)``.
        """
        psi = self.kernels(s)                                    # (n, N)
        u = s[:, None]                                           # regressor of w_i
        v = s[:, None] * (s[:, None] - self.centers)             # regressor of b_i
        suu = (psi * u * u).sum(axis=0)
        suv = (psi * u * v).sum(axis=0)
        svv = (psi * v * v).sum(axis=0)
        su_f = (psi * u).T @ target                              # (N, d)
        sv_f = (psi * v).T @ target
        # ridge on the slope keeps kernels that see (almost) one sample well posed
        ridge = 1e-10 * np.maximum(svv, 1e-300) + 1e-300
        det_r = suu * (svv + ridge) - suv ** 2
        weights = ((svv + ridge)[:, None] * su_f - suv[:, None] * sv_f) / det_r[:, None]
        slopes = (suu[:, None] * sv_f - suv[:, None] * su_f) / det_r[:, None]
        return weights, slopes

    # -- generalisation ---------------------------------------------------------------
    def transform_for(self, start, goal) -> np.ndarray:
        """The matrix M (d x d) that maps demonstrated displacements to ones for a new start and goal."""
        old = self.goal_ - self.start_
        new = np.asarray(goal, dtype=float) - np.asarray(start, dtype=float)
        floor = 1e-3 * max(self.extent_, 1e-12)
        if self.scaling == "axis":
            ratio = np.where(np.abs(old) > floor, new / np.where(old == 0, 1.0, old), 1.0)
            return np.diag(ratio)
        norm_old, norm_new = np.linalg.norm(old), np.linalg.norm(new)
        if norm_old <= floor or norm_new <= floor:
            return np.eye(old.size)
        return (norm_new / norm_old) * smallest_rotation(old, new)

    def rollout(self, t=None, start=None, goal=None, tau=None, transform=None) -> np.ndarray:
        """Integrate the DMP and sample it.

        Parameters
        ----------
        t : array-like, shape (m,), optional
            Sample times from the start of the motion, seconds, in [0, tau];
            default: the demonstration's sample times scaled to ``tau``.
        start, goal : array-like, shape (d,), optional
            New start and goal; default the demonstrated ones.
        tau : float, optional
            Duration, seconds; default the demonstrated one (time scaling).
        transform : ndarray, shape (d, d), optional
            The map M of the forcing term; default from ``start`` and ``goal``
            by the DMP's scaling scheme. Give it to move several DMPs by one
            common similarity.

        Returns
        -------
        ndarray, shape (m, d).
        """
        path = self.rollout_function(start, goal, tau, transform)
        tau = path.x[-1]
        if t is None:
            t = np.linspace(0.0, tau, self.samples_)
        t = np.asarray(t, dtype=float)
        if t.size and (t.min() < -1e-9 * tau or t.max() > tau * (1 + 1e-9)):
            raise InputError(f"rollout times must lie in [0, {tau:g}] s")
        return path(np.clip(t, 0.0, tau))

    def rollout_function(self, start=None, goal=None, tau=None, transform=None):
        """The rollout as a function of time: a scipy ``CubicHermiteSpline`` on [0, tau].

        Integrates once (Runge-Kutta 4, ``substeps`` steps per demonstration
        sample interval) and interpolates positions with their velocities.
        Arguments as for :meth:`rollout`.
        """
        from scipy.interpolate import CubicHermiteSpline

        if not hasattr(self, "weights_"):
            raise InputError("the DMP has not been fitted")
        tau = self.duration_ if tau is None else float(tau)
        if not (np.isfinite(tau) and tau > 0):
            raise InputError(f"a DMP's duration must be positive, got {tau!r}")
        start = self.start_ if start is None else np.asarray(start, dtype=float)
        goal = self.goal_ if goal is None else np.asarray(goal, dtype=float)
        M = self.transform_for(start, goal) if transform is None else np.asarray(transform, float)
        steps = max(1, (self.samples_ - 1) * self.substeps)
        grid_t = np.linspace(0.0, tau, steps + 1)
        x, v = self._integrate(grid_t, start, goal, M, tau)
        return CubicHermiteSpline(grid_t, x, v / tau, axis=0)

    def _integrate(self, grid_t, start, goal, M, tau):
        """Runge-Kutta 4 on ``grid_t``; returns positions and scaled velocities v = tau x'."""
        K, D = self.spring, self.alpha_z
        drive = M * self.amplitude_[None, :]            # A_new = M A_demo
        h = grid_t[1] - grid_t[0] if grid_t.size > 1 else 0.0
        # the forcing term depends on time alone: A_new f(s(t)) at the start, middle and
        # end of every step, all at once, shape (steps, d) each
        first = grid_t[:-1]
        push = [np.matmul(drive, self.forcing(self.phase(time, tau))[:, :, None])[:, :, 0]
                for time in (first, first + h / 2, first + h)]

        def derivative(drive_f, x, v):
            return v / tau, (K * (goal - x) - D * v + drive_f) / tau

        x = np.empty((grid_t.size, start.size))
        v = np.empty_like(x)
        x[0] = start
        # v = tau x' is the velocity per unit of phase time: the same for any duration
        v[0] = self.duration_ * (M @ self.start_velocity_)
        for k in range(grid_t.size - 1):
            xk, vk = x[k], v[k]
            f0, f_half, f1 = push[0][k], push[1][k], push[2][k]
            a1, b1 = derivative(f0, xk, vk)
            a2, b2 = derivative(f_half, xk + h / 2 * a1, vk + h / 2 * b1)
            a3, b3 = derivative(f_half, xk + h / 2 * a2, vk + h / 2 * b2)
            a4, b4 = derivative(f1, xk + h * a3, vk + h * b3)
            x[k + 1] = xk + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
            v[k + 1] = vk + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        return x, v
