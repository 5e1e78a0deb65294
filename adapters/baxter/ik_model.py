"""The CasADi expressions of Baxter's IK problem, built once per arm model.

One frame of the path is the nonlinear program

    minimize    H(q) = w_prev/2 |q - q_anchor|^2
                     + w_limit/2 sum_j ((q_j - c_j) / half_j)^2
                     + w_wrist exp(-(q_w1 / 0.3)^2)
                     + 1/2 |r_swivel(q)|^2
    subject to  task(q) = target          (position; orientation too when asked)
                lower + m <= q <= upper - m        (m: LIMIT_MARGIN; the whole range
                                                    where the task needs it)

where ``q_anchor`` is the previous frame's solution (continuity); the second
term keeps the joints away from their limits, each scaled by its half range
``half_j``, around Baxter's neutral pose ``c`` (``move_to_neutral``: the
exact middle of the s0, s1, e0, w0 and w2 ranges, and the elbow and wrist
bent, away from the straight-arm and straight-wrist singularities); the
third keeps w1 off zero, where w0 and w2 align and the elbow's swivel barely
responds to the arm's spare freedom (a trap on real motion capture); and
``r_swivel`` (3,) pulls the elbow towards a target swivel angle (see
:mod:`.swivel`), weighted per frame.

:func:`build_step` turns a fixed number of equality-constrained Gauss-Newton
(SQP) iterations on that program into one CasADi function: each iteration
solves the KKT system by a Schur complement with hand-written Cholesky
factorizations (exact on the constraint, no penalty), then a second pass
with the joints that would leave their limits fixed at the limit (a one-step
active set), then clips to the limits. :func:`build_nlp` states the same
program for IPOPT, which checks frames the fast step leaves unsolved.

Units: radians, metres. Matrices are column-major inside CasADi parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from stx.core.symbolic_chain import bounded_step, task_error

#: fk_all frame indices of the points that define Baxter's arm plane
SHOULDER, ELBOW, WRIST = 1, 3, 5
#: index of w1, whose zero is the wrist singularity (w0 and w2 aligned), and the
#: width (rad) of the bump that keeps the wrist from resting straight
WRIST_PITCH, WRIST_STRAIGHT = 5, 0.3
#: reference direction of Baxter's swivel angle: straight up, where its neutral
#: pose holds the elbow (see :mod:`.swivel`)
ROBOT_REFERENCE = (0.0, 0.0, 1.0)
#: elbow offset (a fraction of the upper arm) below which the arm counts as straight
STRAIGHT = 0.1
#: sine of the shoulder-wrist line's angle to the vertical below which the
#: swivel angle (measured from a vertical plane) fades out
VERTICAL = 0.25
#: How far (rad) inside its range the IK keeps every joint where the task allows (at
#: most a quarter of the range). A joint the IK pins at a limit follows it flat and then
#: leaves it: a corner the retimer's spline rounds by bulging past the limit (up to
#: 8 mrad on 13_17), so the motion stops there instead (13_17 to Baxter: 211 stops on
#: the way, 336 s; with this margin none, 295 s). Frames the task cannot meet inside
#: it use the whole range (see BaxterIK._rescue).
LIMIT_MARGIN = 0.02


@dataclass(frozen=True)
class Weights:
    """Weights of the secondary objective (all dimensionless per rad^2).

    prev : pull towards the previous frame's configuration
    limit : pull towards the neutral pose, well inside every joint's range
    wrist : height of the bump that keeps w1 away from the straight wrist
    swivel : pull of the elbow's swivel angle towards its target (per frame
        it is multiplied by the target's confidence in [0, 1])
    damping : Tikhonov term on the step and Schur regularization
    """

    prev: float = 1.0
    limit: float = 0.005
    swivel: float = 3.0
    wrist: float = 0.05
    damping: float = 1e-9


def swivel_residual(origins, swivel_params, ca):
    """Residual (3,1) pulling Baxter's elbow towards a target swivel angle.

    ``n`` is the elbow's offset from the shoulder-wrist line, ``L`` the
    upper-arm length, ``m`` the unit direction at the target angle psi*
    (measured from the reference plane through the line and straight up);
    ``swivel_params`` is (cos psi*, sin psi*, sqrt(w)). The residual is
    ``sqrt(w) (n / sqrt(|n|^2 + (c L)^2) - m)``, c = :data:`STRAIGHT`: for a
    bent arm its square is w 4 sin^2(dpsi/2), about w dpsi^2; as the arm
    straightens and the angle loses its meaning it tends to sqrt(w) m, a cost
    of w whatever the angle, so straightening the arm is no way out. The
    whole residual fades (factor sin / sqrt(sin^2 + VERTICAL^2) of the line's
    angle to the vertical) as the shoulder-wrist line turns vertical, where
    the reference plane, and with it the angle, is undefined.
    """
    s, e, w = origins[SHOULDER], origins[ELBOW], origins[WRIST]
    u = (w - s) / ca.norm_2(w - s)
    ref = ca.DM(ROBOT_REFERENCE)
    r_perp = ref - ca.dot(ref, u) * u
    tilt2 = ca.dot(r_perp, r_perp)  # sin^2 of the line's angle to the vertical
    r_perp = r_perp / ca.sqrt(tilt2 + 1e-12)
    n = (e - s) - ca.dot(e - s, u) * u
    length = ca.norm_2(e - s)
    target_dir = swivel_params[0] * r_perp + swivel_params[1] * ca.cross(u, r_perp)
    unit = n / ca.sqrt(ca.dot(n, n) + (STRAIGHT * length) ** 2)
    fade = ca.sqrt(tilt2 / (tilt2 + VERTICAL ** 2))
    return swivel_params[2] * fade * (unit - target_dir)


class ProblemModel:
    """Symbolic pieces of the IK problem for one arm model.

    Parameters
    ----------
    platform : ChainPlatform
        The arm (its chain and limits).
    weights : Weights
    """

    N_TARGET = 3 + 9 + 3  # position, rotation (column-major), swivel (cos, sin, sqrt weight)

    def __init__(self, platform, weights: Weights = Weights()):
        import casadi as ca

        self.ca = ca
        self.platform = platform
        self.weights = weights
        self.dof = platform.dof
        lim = platform.limits
        #: the joints' whole range, and the working range the fast pass keeps to
        self.range_lower, self.range_upper = np.asarray(lim.lower), np.asarray(lim.upper)
        margin = np.minimum(LIMIT_MARGIN, (self.range_upper - self.range_lower) / 4)
        self.lower, self.upper = self.range_lower + margin, self.range_upper - margin
        self.mid = np.asarray(platform.home, dtype=float)  # the neutral pose (see above)
        self.half = (self.range_upper - self.range_lower) / 2

    def task(self, q, target, orientation: bool):
        """(error (3 or 6,1) = target - task(q), Jacobian, origins) for symbolic q."""
        return task_error(self.platform.chain, q, target, orientation, self.ca)

    def objective_terms(self, q, anchor, origins, swivel_params):
        """(gradient (dof,1), Gauss-Newton Hessian (dof,dof), value) of H at q."""
        ca, w = self.ca, self.weights
        r_sw = swivel_residual(origins, swivel_params, ca)
        j_sw = ca.jacobian(r_sw, q)
        inv_half2 = ca.DM(1.0 / self.half ** 2)
        bend = q[WRIST_PITCH] / WRIST_STRAIGHT
        bump = w.wrist * ca.exp(-bend ** 2)        # highest with the wrist straight
        grad = w.prev * (q - anchor) + w.limit * inv_half2 * (q - ca.DM(self.mid)) \
            + ca.mtimes(j_sw.T, r_sw)
        grad[WRIST_PITCH] = grad[WRIST_PITCH] - 2 * bend / WRIST_STRAIGHT * bump
        # the bump's curvature is negative near 0: left out so the Hessian stays positive
        diag = w.prev + w.limit * inv_half2 + w.damping
        hess = ca.diag(diag) + ca.mtimes(j_sw.T, j_sw)
        value = 0.5 * w.prev * ca.sumsqr(q - anchor) \
            + 0.5 * w.limit * ca.sumsqr((q - ca.DM(self.mid)) / ca.DM(self.half)) \
            + 0.5 * ca.sumsqr(r_sw) + bump
        return grad, hess, value

    def iteration(self, q, anchor, target, orientation: bool, max_step: float):
        """One bounded SQP iteration: the new q (SX)."""
        err, jac, origins = self.task(q, target, orientation)
        grad, hess, _ = self.objective_terms(q, anchor, origins, target[12:15])
        damping = self.weights.damping + self.ca.sumsqr(err[0:3]) * 1e-2
        return bounded_step(q, err, jac, grad, hess, self.lower, self.upper, damping, max_step,
                            self.ca)

    def build_step(self, orientation: bool, iterations: int, max_step: float = 0.4):
        """CasADi functions of ``iterations`` SQP iterations.

        Returns (refine, advance):

        * ``refine(q_init (dof), anchor (dof), target (15)) -> q (dof)``;
        * ``advance(x (2 dof) = [q_prev; q_before], target (15)) -> x_next``,
          warm-started by linear extrapolation ``2 q_prev - q_before``,
          anchored at ``q_prev``; ``x_next = [q; q_prev]``, made for
          ``Function.mapaccum`` along a path.
        """
        ca, n = self.ca, self.dof
        q0, anchor = ca.SX.sym("q0", n), ca.SX.sym("anchor", n)
        target = ca.SX.sym("target", self.N_TARGET)
        q_sym = ca.SX.sym("q", n)
        one = ca.Function("iteration", [q_sym, anchor, target],
                          [self.iteration(q_sym, anchor, target, orientation, max_step)])
        q = q0
        for _ in range(iterations):
            q = one(q, anchor, target)
        refine = ca.Function("refine", [q0, anchor, target], [q])
        x = ca.SX.sym("x", 2 * n)
        guess = ca.fmin(ca.fmax(2 * x[:n] - x[n:], ca.DM(self.lower)), ca.DM(self.upper))
        q_new = refine(guess, x[:n], target)
        advance = ca.Function("advance", [x, target], [ca.vertcat(q_new, x[:n])])
        return refine, advance

    def build_nlp(self, orientation: bool, objective: str = "secondary", options=None):
        """The same frame problem as an IPOPT ``nlpsol`` with parameters.

        ``objective="secondary"``: minimize H s.t. task(q) = target (the
        problem the fast step solves). ``objective="distance"``: minimize the
        task error squared (metres^2, plus rad^2 for orientation) with a tiny
        pull to the anchor, s.t. the limits only: the closest reachable pose,
        used to report unreachable frames. Parameters: [target (15); anchor (dof)].
        ``options`` update the nlpsol/IPOPT options.
        """
        ca, n = self.ca, self.dof
        q = ca.SX.sym("q", n)
        par = ca.SX.sym("p", self.N_TARGET + n)
        target, anchor = par[:self.N_TARGET], par[self.N_TARGET:]
        err, _, origins = self.task(q, target, orientation)
        _, _, value = self.objective_terms(q, anchor, origins, target[12:15])
        opts = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
                "ipopt.tol": 1e-12, "ipopt.max_iter": 200, **(options or {})}
        if objective == "secondary":
            nlp = {"x": q, "p": par, "f": value, "g": err}
        else:
            nlp = {"x": q, "p": par, "f": ca.sumsqr(err) + 1e-10 * ca.sumsqr(q - anchor)}
        return ca.nlpsol(f"baxter_ik_{objective}", "ipopt", nlp, opts)
