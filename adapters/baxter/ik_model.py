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
responds to the arm's spare freedom (a trap on real motion capture), and
is left out where the path carries a Baxter program's own joints to follow
(the chain IK's posture term, which the program's straight wrist would
fight); and ``r_swivel`` (3,) pulls the elbow towards a target swivel angle
(see :mod:`.swivel`), weighted per frame.

:meth:`~stx.core.chain_problem.ChainProblem.build_step` turns a fixed number of
equality-constrained Gauss-Newton (SQP) iterations on that program into one
CasADi function: each iteration solves the KKT system by a Schur complement
with hand-written Cholesky factorizations (exact on the constraint, no
penalty), then a second pass with the joints that would leave their limits
fixed at the limit (a one-step active set), then clips to the limits.
:meth:`~stx.core.chain_problem.ChainProblem.build_nlp` states the same
program for IPOPT, which checks frames the fast step leaves unsolved.

Units: radians, metres. Matrices are column-major inside CasADi parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

from stx.core.chain_problem import ChainProblem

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
    posture : pull towards the path's posture (a Baxter program's joints), where it has one
    damping : Tikhonov term on the step and Schur regularization
    """

    prev: float = 1.0
    limit: float = 0.005
    swivel: float = 3.0
    wrist: float = 0.05
    posture: float = 10.0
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


class ProblemModel(ChainProblem):
    """Symbolic pieces of Baxter's IK problem for one arm model: the chain's
    problem (:class:`~stx.core.chain_problem.ChainProblem`) with the swivel and
    wrist terms added to its objective.

    Parameters
    ----------
    platform : ChainPlatform
        The arm (its chain and limits).
    weights : Weights
    """

    N_TARGET = 3 + 9 + 3  # position, rotation (column-major), swivel (cos, sin, sqrt weight)

    def __init__(self, platform, weights: Weights = Weights()):
        super().__init__(platform, weights, LIMIT_MARGIN)

    def objective_terms(self, q, anchor, origins, target, posture: bool = False):
        """(gradient (dof,1), Gauss-Newton Hessian (dof,dof), value) of H at q; with
        ``posture`` (a Baxter program's joints to follow) without the wrist bump."""
        ca, w = self.ca, self.weights
        r_sw = swivel_residual(origins, target[12:15], ca)
        j_sw = ca.jacobian(r_sw, q)
        inv_half2 = ca.DM(1.0 / self.half ** 2)
        bend = q[WRIST_PITCH] / WRIST_STRAIGHT
        bump = (0.0 if posture else w.wrist) * ca.exp(-bend ** 2)  # highest with it straight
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
