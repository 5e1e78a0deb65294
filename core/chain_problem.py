"""One frame of a serial chain's IK as a CasADi problem: the objective, the fast SQP step
and the same problem for IPOPT (:class:`ChainProblem`); :mod:`.chain_ik` solves it along
a path.

One frame of the path is the nonlinear program

    minimize    H(q) = w_prev/2 |q - q_anchor|^2 + w_limit/2 sum_j ((q_j - c_j) / half_j)^2
                       (+ a platform's own terms, see :meth:`ChainProblem.objective_terms`)
                       (+ w_posture/2 |q - q_posture|^2 where the path has a posture)
    subject to  task(q) = target          (position; orientation too when asked)
                lower + m <= q <= upper - m        (m: ``limit_margin``; the whole range
                                                    where the task needs it)

where ``q_anchor`` is the previous frame's solution (continuity) and ``c``
the platform's ``home`` pose, ``half_j`` each joint's half range: the spare
freedom keeps the joints near the previous frame and away from their limits.
``q_posture`` is the frame's joints in the robot program the path came from
(:class:`~stx.core.path.Posture`), where the IK drives that same arm.

Units: radians, metres. Matrices are column-major inside CasADi parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .symbolic_chain import bounded_step, task_error

#: How far (rad) inside its range the IK keeps every joint where the task allows (at
#: most a quarter of the range): a joint pinned at a limit makes a corner the retimer
#: must stop at (see the Baxter adapter's figures).
LIMIT_MARGIN = 0.02


@dataclass(frozen=True)
class ChainWeights:
    """Weights of the secondary objective (dimensionless per rad^2).

    prev : pull towards the previous frame's configuration
    limit : pull towards the home pose, well inside every joint's range
    posture : pull towards the path's posture, where it has one
    damping : Tikhonov term on the step and Schur regularization
    """

    prev: float = 1.0
    limit: float = 0.005
    posture: float = 10.0
    damping: float = 1e-9


class ChainProblem:
    """Symbolic pieces of one arm model's IK problem.

    Parameters
    ----------
    platform : ChainPlatform
        The arm (its ``chain``, ``limits`` and ``home``).
    weights : ChainWeights (or a subclass's weights with ``prev``, ``limit``, ``posture``,
        ``damping``)
    limit_margin : float
        rad, see :data:`LIMIT_MARGIN`.

    A frame's parameter column has ``rows`` = N_TARGET + dof + 1 entries: the
    task's and a subclass's N_TARGET, then the posture (dof) and its weight
    (0 where the path has none).
    """

    #: rows of a frame's parameter column: position (3), rotation (9, column-major)
    N_TARGET = 3 + 9

    def __init__(self, platform, weights=ChainWeights(), limit_margin: float = LIMIT_MARGIN):
        import casadi as ca

        self.ca = ca
        self.platform = platform
        self.weights = weights
        self.dof = platform.dof
        lim = platform.limits
        #: the joints' whole range, and the working range the fast pass keeps to
        self.range_lower, self.range_upper = np.asarray(lim.lower), np.asarray(lim.upper)
        margin = np.minimum(limit_margin, (self.range_upper - self.range_lower) / 4)
        self.lower, self.upper = self.range_lower + margin, self.range_upper - margin
        self.mid = np.asarray(platform.home, dtype=float)
        self.half = (self.range_upper - self.range_lower) / 2
        self.rows = self.N_TARGET + self.dof + 1
        #: where a column holds the frame's posture (rad) and its weight (0: none)
        self.posture_rows, self.weight_row = slice(self.N_TARGET, self.rows - 1), self.rows - 1

    def task(self, q, target, orientation: bool):
        """(error (3 or 6,1) = target - task(q), Jacobian, origins) for symbolic q."""
        return task_error(self.platform.chain, q, target, orientation, self.ca)

    def objective_terms(self, q, anchor, origins, target, posture: bool = False):
        """(gradient (dof,1), Gauss-Newton Hessian (dof,dof), value) of H at q.

        ``origins``: the joints' positions (symbolic); ``target``: the frame's
        whole parameter column, for a subclass's terms beyond the first 12 rows;
        ``posture``: the frames follow a posture (:meth:`objective` adds its pull),
        where a subclass may leave out terms that would choose a posture of their own.
        """
        ca, w = self.ca, self.weights
        inv_half2 = ca.DM(1.0 / self.half ** 2)
        grad = w.prev * (q - anchor) + w.limit * inv_half2 * (q - ca.DM(self.mid))
        hess = ca.diag(w.prev + w.limit * inv_half2 + w.damping)
        value = 0.5 * w.prev * ca.sumsqr(q - anchor) \
            + 0.5 * w.limit * ca.sumsqr((q - ca.DM(self.mid)) / ca.DM(self.half))
        return grad, hess, value

    def objective(self, q, anchor, origins, target, posture: bool = False):
        """:meth:`objective_terms`, with ``posture`` plus the pull towards the frame's
        posture (its rows N_TARGET.. of ``target``): (gradient, Hessian, value)."""
        ca = self.ca
        grad, hess, value = self.objective_terms(q, anchor, origins, target, posture)
        if not posture:
            return grad, hess, value
        reference, weight = target[self.posture_rows], target[self.weight_row]
        return (grad + weight * (q - reference), hess + weight * ca.DM.eye(self.dof),
                value + 0.5 * weight * ca.sumsqr(q - reference))

    def iteration(self, q, anchor, target, orientation: bool, max_step: float,
                  posture: bool = False):
        """One bounded SQP iteration: the new q (SX); ``posture``: the frame's posture
        is followed (the objective's term, the working range widened)."""
        err, jac, origins = self.task(q, target, orientation)
        grad, hess, _ = self.objective(q, anchor, origins, target, posture)
        damping = self.weights.damping + self.ca.sumsqr(err[0:3]) * 1e-2
        lower, upper = self.working_range(target) if posture else (self.lower, self.upper)
        return bounded_step(q, err, jac, grad, hess, lower, upper, damping, max_step, self.ca)

    def working_range(self, target):
        """(lower, upper) the fast pass keeps a frame to: the range less the margin,
        widened to take in the frame's posture (where its weight, the column's last
        row, is positive; still inside the whole range). Symbolic (SX) for a symbolic
        ``target``, else numpy (dof,)."""
        weight = target[self.weight_row]
        if isinstance(target, np.ndarray):
            if weight <= 0:
                return self.lower, self.upper
            inside = self.posture_in_range(target)
            return np.minimum(self.lower, inside), np.maximum(self.upper, inside)
        ca = self.ca
        inside = ca.fmin(ca.fmax(target[self.posture_rows], ca.DM(self.range_lower)),
                         ca.DM(self.range_upper))
        lower = ca.if_else(weight > 0, ca.fmin(ca.DM(self.lower), inside), ca.DM(self.lower))
        upper = ca.if_else(weight > 0, ca.fmax(ca.DM(self.upper), inside), ca.DM(self.upper))
        return lower, upper

    def posture_in_range(self, col: np.ndarray) -> np.ndarray:
        """The posture (dof,) of the column ``col`` (rows,), inside the joints' whole range."""
        return np.clip(col[self.posture_rows], self.range_lower, self.range_upper)

    def build_step(self, orientation: bool, iterations: int, max_step: float = 0.4,
                   posture: bool = False):
        """CasADi functions of ``iterations`` SQP iterations (following the frames'
        postures with ``posture``).

        Returns (refine, advance):

        * ``refine(q_init (dof), anchor (dof), target (rows)) -> q (dof)``;
        * ``advance(x (2 dof) = [q_prev; q_before], target (rows)) -> x_next``,
          warm-started by linear extrapolation ``2 q_prev - q_before``,
          anchored at ``q_prev``; ``x_next = [q; q_prev]``, made for
          ``Function.mapaccum`` along a path.
        """
        ca, n = self.ca, self.dof
        q0, anchor = ca.SX.sym("q0", n), ca.SX.sym("anchor", n)
        target = ca.SX.sym("target", self.rows)
        q_sym = ca.SX.sym("q", n)
        one = ca.Function("iteration", [q_sym, anchor, target],
                          [self.iteration(q_sym, anchor, target, orientation, max_step,
                                          posture)])
        q = q0
        for _ in range(iterations):
            q = one(q, anchor, target)
        refine = ca.Function("refine", [q0, anchor, target], [q])
        x = ca.SX.sym("x", 2 * n)
        guess = ca.fmin(ca.fmax(2 * x[:n] - x[n:], ca.DM(self.lower)), ca.DM(self.upper))
        q_new = refine(guess, x[:n], target)
        advance = ca.Function("advance", [x, target], [ca.vertcat(q_new, x[:n])])
        return refine, advance

    def build_nlp(self, orientation: bool, objective: str = "secondary", options=None,
                  posture: bool = False):
        """The same frame problem as an IPOPT ``nlpsol`` with parameters.

        ``objective="secondary"``: minimize H s.t. task(q) = target (the
        problem the fast step solves). ``objective="distance"``: minimize the
        task error squared (metres^2, plus rad^2 for orientation) with a tiny
        pull to the anchor, s.t. the limits only: the closest reachable pose,
        used to report unreachable frames. Parameters: [target (rows); anchor (dof)].
        ``options`` update the nlpsol/IPOPT options; ``posture`` as for :meth:`build_step`.
        """
        ca, n = self.ca, self.dof
        q = ca.SX.sym("q", n)
        par = ca.SX.sym("p", self.rows + n)
        target, anchor = par[:self.rows], par[self.rows:]
        err, _, origins = self.task(q, target, orientation)
        _, _, value = self.objective(q, anchor, origins, target, posture)
        opts = {"ipopt.print_level": 0, "print_time": 0, "ipopt.sb": "yes",
                "ipopt.tol": 1e-12, "ipopt.max_iter": 200, **(options or {})}
        if objective == "secondary":
            nlp = {"x": q, "p": par, "f": value, "g": err}
        else:
            nlp = {"x": q, "p": par, "f": ca.sumsqr(err) + 1e-10 * ca.sumsqr(q - anchor)}
        return ca.nlpsol(f"{self.platform.name}_ik_{objective}", "ipopt", nlp, opts)
