"""Standard motions of the human arm: the same gestures the robot platforms perform.

Each is solved by inverse kinematics on the upper-arm (and forearm)
directions in the platform frame, sample by sample with a small pull toward
the previous solution (so the redundant humerus twist moves smoothly), within
the joint limits (bounded least squares). Timing follows a minimum-jerk
profile; 50 samples over 2 s.

* ``sweep``: the straight arm at shoulder height swept horizontally from
  pointing to the right side (-x) across the front of the body to 20 degrees
  past straight ahead (toward +x).
* ``reach``: upper arm 60 degrees below horizontal in front with the elbow
  bent 100 degrees (hand before the chest), extending to the arm straight
  ahead at shoulder height.
* ``raise``: the straight arm from hanging down to overhead, in front.
  With CMU's ASF limits (rhumerus rx at most 60 degrees) a straight arm
  cannot pass above horizontal in the sagittal plane, so the arm rises in
  the vertical plane closest to straight ahead that the limits allow (45
  degrees toward the right side for CMU skeletons, straight ahead for the
  built-in arm); ``raise_plane_azimuth`` reports it.
"""

from __future__ import annotations

import numpy as np

from stx.core.trajectory import JointTrajectory

SAMPLES = 50
DURATION = 2.0
HUMERUS = slice(2, 5)  # rhumerus rx ry rz in the joint vector
ELBOW = 5              # rradius rx
_RAISE_AZIMUTHS_DEG = (0, -15, -30, -45, -60, -75, -90)
_TOLERANCE_DEG = 2.0


def minimum_jerk(samples: int = SAMPLES) -> np.ndarray:
    """Progress s in [0, 1] at evenly spaced times: 10 u^3 - 15 u^4 + 6 u^5."""
    u = np.linspace(0.0, 1.0, samples)
    return u ** 3 * (10 - 15 * u + 6 * u ** 2)


def planar(azimuth: float, elevation) -> np.ndarray:
    """Unit vectors (n, 3) at ``elevation`` (n,) rad above horizontal, ``azimuth`` rad from
    straight ahead (+z) toward the subject's left (+x)."""
    elevation = np.asarray(elevation, dtype=float)
    return np.stack([np.sin(azimuth) * np.cos(elevation), np.sin(elevation),
                     np.cos(azimuth) * np.cos(elevation)], axis=-1)


class ArmDirectionIK:
    """Joint vectors that point the upper arm (and forearm) along given directions.

    Only rhumerus (and, when a forearm direction is given, rradius) move;
    the other joints stay at 0 clipped into the limits. A small projected
    Levenberg-Marquardt solver; the Jacobian comes from one batched forward
    kinematics call with finite differences.
    """

    STEP = 1e-7

    def __init__(self, platform):
        self.platform = platform
        limits = platform.limits
        self.lower, self.upper = limits.lower, limits.upper
        self.rest = np.clip(np.zeros(platform.dof), self.lower, self.upper)
        names = platform.joint_names
        self._points = [names.index("rhumerus_rx"), names.index("rradius_rx"),
                        names.index("rhand_rx")]

    def _directions(self, q):
        """Unit upper-arm and forearm directions of joint vectors q (m, dof): (m, 2, 3)."""
        frames = self.platform.fk_all(q)
        points = frames[:, self._points][..., :3, 3]
        seg = np.diff(points, axis=1)
        return seg / np.linalg.norm(seg, axis=2, keepdims=True)

    def _residual_and_jacobian(self, q, idx, targets, previous, pull):
        batch = np.repeat(q[None], len(idx) + 1, axis=0)
        batch[np.arange(1, len(idx) + 1), idx] += self.STEP
        dirs = self._directions(batch)[:, :len(targets)].reshape(len(idx) + 1, -1)
        r = np.concatenate([dirs[0] - targets.ravel(), pull * (q[idx] - previous)])
        jac = np.vstack([((dirs[1:] - dirs[0]) / self.STEP).T, pull * np.eye(len(idx))])
        return r, jac

    @staticmethod
    def _step(jac, r, damping, x, lo, hi):
        """Damped Gauss-Newton step; variables on a bound that the step pushes outward are held."""
        free = np.ones(x.size, dtype=bool)
        for _ in range(2):
            j = jac[:, free]
            step = np.zeros(x.size)
            step[free] = np.linalg.solve(j.T @ j + damping * np.eye(j.shape[1]), -j.T @ r)
            blocked = ((x <= lo + 1e-12) & (step < 0)) | ((x >= hi - 1e-12) & (step > 0))
            if not (blocked & free).any():
                break
            free &= ~blocked
            if not free.any():
                return np.zeros(x.size)
        return step

    def _solve(self, q, idx, targets, previous, pull, iterations=60):
        lo, hi = self.lower[idx], self.upper[idx]
        q = q.copy()
        q[idx] = np.clip(q[idx], lo, hi)
        r, jac = self._residual_and_jacobian(q, idx, targets, previous, pull)
        cost, damping = r @ r, 1e-3
        for _ in range(iterations):
            step = self._step(jac, r, damping, q[idx], lo, hi)
            trial = q.copy()
            trial[idx] = np.clip(q[idx] + step, lo, hi)
            r_new, jac_new = self._residual_and_jacobian(trial, idx, targets, previous, pull)
            cost_new = r_new @ r_new
            if cost_new < cost:
                moved = np.abs(trial[idx] - q[idx]).max()
                q, r, jac, damping = trial, r_new, jac_new, max(damping / 3, 1e-9)
                done = cost - cost_new < 1e-16 or moved < 1e-10
                cost = cost_new
                if done:
                    break
            else:
                damping *= 10
                if damping > 1e8:
                    break
        return q, cost

    def track(self, upper_targets, fore_targets=None, pull: float = 0.05,
              give_up_deg: float = np.inf):
        """Joint vectors (n, dof) and the worst direction error (degrees) along targets (n, 3).

        Stops early (returning what it has) once an error exceeds ``give_up_deg``.
        """
        idx = list(range(HUMERUS.start, HUMERUS.stop)) + ([ELBOW] if fore_targets is not None else [])
        idx = np.array(idx)
        targets = np.stack([upper_targets] + ([] if fore_targets is None else [fore_targets]), 1)
        q = self.rest.copy()
        q[ELBOW] = np.clip(0.0, self.lower[ELBOW], self.upper[ELBOW])
        q = self._first_guess(q, idx, targets[0])
        out, worst = [], 0.0
        for target in targets:
            q, _ = self._solve(q, idx, target, q[idx].copy(), pull)
            dirs = self._directions(q[None])[0, :len(target)]
            worst = max(worst, max(_angle(d, t) for d, t in zip(dirs, target)))
            out.append(q.copy())
            if worst > give_up_deg:
                break
        return np.array(out), worst

    def _first_guess(self, q, idx, target, keep: int = 3):
        """Best of a grid of starts over the limits: the grid is scored in one batch and the
        ``keep`` best are refined; ties go to the least twisted solution."""
        lo, hi = self.lower[idx], self.upper[idx]
        axes = [np.linspace(0.0, 1.0, 7)] * len(idx)
        grid = np.stack(np.meshgrid(*axes), -1).reshape(-1, len(idx))
        batch = np.repeat(q[None], len(grid), axis=0)
        batch[:, idx] = lo + grid * (hi - lo)
        dirs = self._directions(batch)[:, :len(target)]
        score = ((dirs - target) ** 2).sum(axis=(1, 2))
        best, best_cost = q, np.inf
        for k in np.argsort(score)[:keep]:
            fit, cost = self._solve(batch[k], idx, target, batch[k, idx], 0.0)
            cost += 1e-4 * float(np.sum(fit[idx] ** 2))
            if cost < best_cost - 1e-12:
                best, best_cost = fit, cost
        return best


def _angle(a, b) -> float:
    return float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))


def _trajectory(platform, q) -> JointTrajectory:
    return JointTrajectory(np.linspace(0.0, DURATION, len(q)), q, platform.joint_names)


def hanging_home(platform) -> np.ndarray:
    """Joint vector with the straight arm hanging down (dof,), radians."""
    ik = ArmDirectionIK(platform)
    q, _ = ik.track(planar(0.0, [-np.pi / 2]))
    return q[0]


def standard_motions(platform) -> dict:
    """``{"sweep", "reach", "raise"}`` as JointTrajectory objects (50 samples, 2 s)."""
    ik = ArmDirectionIK(platform)
    s = minimum_jerk()
    sweep_az = np.radians(-90 + 110 * s)
    sweep, _ = ik.track(np.stack([np.sin(sweep_az), 0 * s, np.cos(sweep_az)], axis=1))
    reach, _ = ik.track(planar(0.0, np.radians(-60 + 60 * s)),
                        planar(0.0, np.radians(40 - 40 * s)))
    raised, azimuth = raise_motion(platform, ik, s)
    platform.raise_plane_azimuth = azimuth
    return {"sweep": _trajectory(platform, sweep), "reach": _trajectory(platform, reach),
            "raise": _trajectory(platform, raised)}


def raise_motion(platform, ik, s):
    """The raise in the vertical plane closest to straight ahead that the limits allow."""
    elevation = np.radians(-90 + 180 * s)
    best = None
    for az in _RAISE_AZIMUTHS_DEG:
        q, worst = ik.track(planar(np.radians(az), elevation), give_up_deg=_TOLERANCE_DEG)
        if worst <= _TOLERANCE_DEG:
            return q, float(np.radians(az))
        if len(q) == len(s) and (best is None or worst < best[2]):
            best = (q, float(np.radians(az)), worst)
    if best is None:  # no plane works to the end: the most lenient, tracked in full
        q, _ = ik.track(planar(np.radians(_RAISE_AZIMUTHS_DEG[-1]), elevation))
        return q, float(np.radians(_RAISE_AZIMUTHS_DEG[-1]))
    return best[0], best[1]
