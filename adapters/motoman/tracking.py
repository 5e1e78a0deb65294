"""Position-only IK along a path by differential tracking (the ``free`` policy's engine).

A tool point fixes 3 of the HP3JC's 6 joint freedoms. The other 3 (the
approach direction and T, which does not move the tool point) are resolved
along the path, not per frame: each frame starts from the previous frame's
joints and moves them by

1. a null-space step: the gradient of a comfort cost (:data:`COMFORT`:
   joint-limit centring, the wrist away from B = 0, the wrist centre away
   from the S axis, the elbow away from full stretch), projected so that it
   does not move the tool point, at most ``kappa`` times each joint's speed
   limit;
2. :data:`ITERATIONS` Newton steps on the 3-D position error, minimum norm
   in time at full speed (weights ``v_j**2``, lowered near a joint limit),
   damped near singularities (adaptive damping on the smallest eigenvalue of
   ``J W J^T``), joints that would cross a limit held at it and the rest
   re-solved (one round of saturation), each step at most
   :data:`MAX_STEP` rad per joint.

Joint limits are never crossed. So the joints move continuously: a frame's
step is bounded by the target's motion through the damped inverse, and a
target out of reach is approached as closely as the arm can, without a
jump. The loop over frames runs in CasADi's virtual machine
(``Function.mapaccum``), about 100,000 frames/s; :func:`polish` then takes
the reachable frames to machine precision with vectorized Newton steps.

Units: metres, radians, seconds. Joint vectors (6,) or (n, 6) in the order
S, L, U, R, B, T.
"""

from __future__ import annotations

import json

import numpy as np

from .closed_form import HP3JCGeometry

#: Newton steps on the position per frame (after the null-space step).
ITERATIONS = 3
#: Largest change of any joint in one Newton step, radians.
MAX_STEP = 0.35
#: Fraction of each joint's speed limit the null-space motion may use (default).
NULL_SPEED = 0.2
#: Null-space steps the first frame is settled with before the path starts, and their dt (s).
SETTLE_STEPS, SETTLE_DT = 256, 0.03
#: Frames per mapaccum call: the CasADi function is built once per platform.
CHUNK = 256
#: Comfort cost weights: u = joint offset from mid-range / half range (R, T centred on 0).
COMFORT = {"limits": 1.0, "r_centre": 10.0, "limits_steep": 0.3, "wrist": 1.0, "wrist_width": 0.35,
           "shoulder": 2.0, "shoulder_width": 0.08, "elbow": 1.0, "elbow_width": 0.3}
#: Relative weight of each joint in the position steps (times v_j**2): the wrist's short
#: lever needs large angles for small moves, so it is used less and stays near its centre.
TASK_WEIGHT = (1.0, 1.0, 1.0, 0.25, 0.25, 1.0)
#: Within this fraction of a joint's range from a limit its weight falls (to PHI_MIN**2 at it).
LIMIT_ZONE, PHI_MIN = 0.08, 0.05
#: Damping: lambda^2 = DAMPING2 * (1 - s / SINGULAR2) where s, the smallest eigenvalue of
#: J W J^T ((m/s)^2), is below SINGULAR2.
SINGULAR2, DAMPING2 = 0.001, 0.001

_FUNCTIONS: dict = {}


def _min_eigenvalue(a, ca):
    """Smallest eigenvalue of a symmetric 3x3 SX matrix (trigonometric closed form)."""
    q = (a[0, 0] + a[1, 1] + a[2, 2]) / 3
    p1 = a[0, 1] ** 2 + a[0, 2] ** 2 + a[1, 2] ** 2
    p2 = (a[0, 0] - q) ** 2 + (a[1, 1] - q) ** 2 + (a[2, 2] - q) ** 2 + 2 * p1
    p = ca.sqrt(p2 / 6) + 1e-300
    b = (a - q * ca.DM.eye(3)) / p
    r = ca.fmin(ca.fmax(ca.det(b) / 2, -1), 1)
    phi = ca.acos(r) / 3
    return q + 2 * p * ca.cos(phi + 2 * np.pi / 3)


def _frames(chain, q, ca):
    """Joint origins, joint axes (base frame) and the tool point of a chain, symbolic."""
    rot, pos = ca.DM(chain.base[:3, :3]), ca.DM(chain.base[:3, 3])
    origins, axes = [], []
    for k, joint in enumerate(chain.joints):
        pos = pos + ca.mtimes(rot, ca.DM(joint.origin[:3, 3]))
        rot = ca.mtimes(rot, ca.DM(joint.origin[:3, :3]))
        origins.append(pos)
        axes.append(ca.mtimes(rot, ca.DM(joint.axis)))
        c, s = ca.cos(q[k] + joint.offset), ca.sin(q[k] + joint.offset)
        # rotation about the (unit) joint axis by Rodrigues' formula
        x, y, z = (float(v) for v in joint.axis)
        k_mat = ca.DM([[0, -z, y], [z, 0, -x], [-y, x, 0]])
        turn = ca.DM.eye(3) + s * k_mat + (1 - c) * ca.mtimes(k_mat, k_mat)
        rot = ca.mtimes(rot, turn)
    tool = pos + ca.mtimes(rot, ca.DM(chain.tool[:3, 3]))
    return origins, axes, tool


class _Model:
    """The symbolic pieces for one HP3JC model (chain and limits)."""

    def __init__(self, platform, ca):
        self.ca = ca
        geom = HP3JCGeometry(platform)
        lim = platform.limits
        self.lower, self.upper = np.asarray(lim.lower, float), np.asarray(lim.upper, float)
        self.velocity = np.asarray(lim.velocity, float)
        mid = (self.lower + self.upper) / 2
        mid[[3, 5]] = 0.0                # R and T: the zero pose, where the closed form puts them
        self.mid, self.half = mid, (self.upper - self.lower) / 2
        self.gamma = geom.gamma
        self.chain = platform.chain

    def tool_and_jacobian(self, q):
        ca = self.ca
        origins, axes, tool = _frames(self.chain, q, ca)
        jac = ca.horzcat(*[ca.cross(axes[k], tool - origins[k]) for k in range(len(axes))])
        return tool, jac, origins[4]      # origin of the B joint: the wrist centre

    def comfort(self, q, wrist):
        """The cost the null-space motion descends (dimensionless, SX)."""
        ca, w = self.ca, COMFORT
        u = (q - ca.DM(self.mid)) / ca.DM(self.half)
        cost = w["limits"] * ca.sumsqr(u) + w["limits_steep"] * ca.sum1(u ** 8)
        cost += w["r_centre"] * u[3] ** 2
        cost += w["wrist"] * ca.exp(-(q[4] / w["wrist_width"]) ** 2)
        cost += w["shoulder"] * ca.exp(-(wrist[0] ** 2 + wrist[1] ** 2) / w["shoulder_width"] ** 2)
        cost += w["elbow"] * ca.exp(-(ca.sin((self.gamma - q[2]) / 2) / w["elbow_width"]) ** 2)
        return cost

    def weights(self, q, direction=None):
        """Task weights (6,): ``v_j**2 * TASK_WEIGHT_j``, lowered within LIMIT_ZONE of a
        limit when ``direction`` (a tentative step) moves the joint towards it."""
        ca = self.ca
        to_lower = (q - ca.DM(self.lower)) / ca.DM(2 * self.half)
        to_upper = (ca.DM(self.upper) - q) / ca.DM(2 * self.half)
        if direction is None:
            margin = ca.fmin(to_lower, to_upper)
        else:
            margin = ca.if_else(direction > 0, to_upper, to_lower)
        phi = ca.fmax(ca.fmin(margin / LIMIT_ZONE, 1), PHI_MIN)
        return ca.DM(self.velocity ** 2 * np.asarray(TASK_WEIGHT)) * phi ** 2

    def damped_solve(self, jac, w, rhs):
        """``W J^T (J W J^T + lambda^2 I)^-1 rhs`` with adaptive damping."""
        ca = self.ca
        a = ca.mtimes([jac, ca.diag(w), jac.T])
        s = _min_eigenvalue(a, ca)
        lam2 = ca.if_else(s < SINGULAR2, DAMPING2 * (1 - s / SINGULAR2), 0)
        return w * ca.mtimes(jac.T, ca.solve(a + lam2 * ca.DM.eye(3), rhs))

    def clip(self, q):
        return self.ca.fmin(self.ca.fmax(q, self.ca.DM(self.lower)), self.ca.DM(self.upper))

    def step(self):
        """``step(q (6), [target (3), dt, kappa]) -> q (6)``: one frame."""
        ca = self.ca
        q = ca.SX.sym("q", 6)
        u = ca.SX.sym("u", 5)
        target, dt, kappa = u[0:3], u[3], u[4]
        tool, jac, wrist = self.tool_and_jacobian(q)
        grad = ca.gradient(self.comfort(q, wrist), q)
        push = ca.DM(self.velocity ** 2) * grad
        w = self.weights(q)
        null = -(push - self.damped_solve(jac, w, ca.mtimes(jac, push)))
        # speed-limited gradient flow: at most kappa of full speed, slower near the optimum
        t_full = ca.mmax(ca.fabs(null) / ca.DM(self.velocity))
        null = null * (kappa * dt * ca.fmin(1, t_full / 0.5) / ca.fmax(t_full, 1e-12))
        x = self.clip(q + null)
        lower, upper = ca.DM(self.lower), ca.DM(self.upper)
        for _ in range(ITERATIONS):
            tool, jac, _ = self.tool_and_jacobian(x)
            err = target - tool
            full = ca.DM(self.velocity ** 2 * np.asarray(TASK_WEIGHT))
            w = self.weights(x, self.damped_solve(jac, full, err))
            dq = self.damped_solve(jac, w, err)
            over = ca.logic_or(x + dq > upper, x + dq < lower)
            held = self.clip(x + dq) - x
            rest = err - ca.mtimes(jac, ca.if_else(over, held, 0))
            dq = ca.if_else(over, held, self.damped_solve(jac, ca.if_else(over, 0, w), rest))
            dq = dq * ca.fmin(1, MAX_STEP / ca.fmax(ca.mmax(ca.fabs(dq)), 1e-300))
            x = self.clip(x + dq)
        return ca.Function("track_step", [q, u], [x], {"cse": True})


def _key(platform) -> str:
    lim = platform.limits
    return json.dumps([platform.chain.definition(), lim.lower.tolist(), lim.upper.tolist(),
                       lim.velocity.tolist()])


def _functions(platform):
    """(one frame, CHUNK frames) CasADi functions for ``platform``, built once."""
    key = _key(platform)
    if key not in _FUNCTIONS:
        import casadi as ca

        step = _Model(platform, ca).step()
        _FUNCTIONS[key] = (step, step.mapaccum("track", CHUNK))
    return _FUNCTIONS[key]


def track(platform, q0, targets, dt, kappa: float = NULL_SPEED) -> np.ndarray:
    """Follow tool points from joints ``q0`` (6,), one frame after another.

    Parameters
    ----------
    targets : array, shape (n, 3)
        Tool points, metres, base frame.
    dt : array, shape (n,) or float
        Seconds from the previous frame to each frame (scales the null-space motion).
    kappa : float
        Null-space speed as a fraction of the joint speed limits.

    Returns q (n, 6), radians: frame k continues frame k-1 (``q0`` before frame 0).
    """
    _, chunk = _functions(platform)
    targets = np.asarray(targets, dtype=float)
    n = targets.shape[0]
    u = np.empty((5, n))
    u[:3] = targets.T
    u[3] = dt
    u[4] = kappa
    out = np.empty((n, 6))
    state = np.asarray(q0, dtype=float)
    for start in range(0, n, CHUNK):
        block = u[:, start:start + CHUNK]
        m = block.shape[1]
        if m < CHUNK:        # pad by holding the last target; the padding is dropped
            block = np.concatenate([block, np.repeat(block[:, -1:], CHUNK - m, axis=1)], axis=1)
        q = np.asarray(chunk(state, block))
        out[start:start + m] = q[:, :m].T
        state = q[:, m - 1]
    return out


def settle(platform, q0, target, kappa: float = NULL_SPEED) -> np.ndarray:
    """Joints (6,) reaching ``target`` (3,) from ``q0`` after the null-space motion has
    settled (:data:`SETTLE_STEPS` steps of :data:`SETTLE_DT` s on the one target)."""
    q = track(platform, q0, np.broadcast_to(np.asarray(target, float), (SETTLE_STEPS, 3)),
              SETTLE_DT, kappa)
    return q[-1]


def polish(platform, q, targets, iterations: int = 3, reach: float = 1e-3) -> np.ndarray:
    """Newton steps (minimum norm in time at full speed, vectorized over frames) that take
    the frames within ``reach`` metres of their target onto it; limits are kept."""
    q = np.array(q, dtype=float)
    targets = np.asarray(targets, dtype=float)
    lim = platform.limits
    w = lim.velocity ** 2
    for _ in range(iterations):
        err = targets - platform.tool_positions(q)
        size = np.linalg.norm(err, axis=1)
        todo = (size < reach) & (size > 1e-13)
        if not todo.any():
            break
        jac = platform.jacobian(q[todo])[:, :3, :]                     # (m, 3, 6)
        a = np.einsum("mij,j,mkj->mik", jac, w, jac)
        y = np.linalg.solve(a + 1e-12 * np.eye(3), err[todo][:, :, None])[:, :, 0]
        dq = w * np.einsum("mij,mi->mj", jac, y)
        q[todo] = np.clip(q[todo] + dq, lim.lower, lim.upper)
    return q
