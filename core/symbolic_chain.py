"""CasADi expressions of a serial chain's inverse-kinematics step, shared by the IK solvers.

Every function takes the ``casadi`` module as its last argument ``ca`` (the
caller imports it), so that importing stx.core stays light. Units: radians,
metres. A frame's problem is

    minimize    1/2 dq' H dq + g' dq
    subject to  J dq = e                 (the linearised task: position, maybe orientation)
                lower <= q + dq <= upper

and :func:`bounded_step` takes one step of it: the equality-constrained
Gauss-Newton (SQP) step by a Schur complement with unrolled Cholesky
factorisations, then again with the joints that would leave their range held
at the limit (a one-step active set), shortened to ``max_step`` and clipped.
"""

from __future__ import annotations

import numpy as np


def rotation_about(axis, angle, ca):
    """Rotation matrix (SX, 3 x 3) about a constant unit ``axis`` (3,) by symbolic ``angle``."""
    c, s = ca.cos(angle), ca.sin(angle)
    if np.allclose(axis, (0, 0, 1)):
        return ca.vertcat(ca.horzcat(c, -s, 0), ca.horzcat(s, c, 0), ca.horzcat(0, 0, 1))
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return ca.DM(np.eye(3)) + s * ca.DM(k) + (1 - c) * ca.DM(k @ k)


def chain_frames(chain, q, ca):
    """Symbolic FK of a :class:`~stx.core.kinematics.SerialChain` at joint vector ``q`` (SX).

    Returns (joint positions list of (3,1), joint axes list of (3,1),
    tool position (3,1), tool rotation (3,3)), in the chain's base frame.
    """
    rot = ca.DM(chain.base[:3, :3])
    pos = ca.DM(chain.base[:3, 3])
    origins, axes = [], []
    for k, joint in enumerate(chain.joints):
        pos = pos + ca.mtimes(rot, ca.DM(joint.origin[:3, 3]))
        rot = ca.mtimes(rot, ca.DM(joint.origin[:3, :3]))
        rot = ca.mtimes(rot, rotation_about(joint.axis, q[k] + joint.offset, ca))
        origins.append(pos)
        axes.append(ca.mtimes(rot, ca.DM(joint.axis)))
    tool_pos = pos + ca.mtimes(rot, ca.DM(chain.tool[:3, 3]))
    tool_rot = ca.mtimes(rot, ca.DM(chain.tool[:3, :3]))
    return origins, axes, tool_pos, tool_rot


def task_error(chain, q, target, orientation: bool, ca):
    """(error, Jacobian, joint origins) of the tool task at symbolic ``q``.

    ``target`` (SX, at least 3 or 12 long): the tool position (m), then, with
    ``orientation``, its rotation matrix column-major. The error (3 or 6, 1)
    is target minus tool: the position difference, then the orientation
    error ``1/2 sum_i x_i x t_i`` over the columns (its first-order rotation
    vector); the Jacobian (3 or 6, dof) is the geometric one of the same rows.
    """
    origins, axes, p, rot = chain_frames(chain, q, ca)
    err = target[0:3] - p
    jac = ca.horzcat(*[ca.cross(z, p - o) for z, o in zip(axes, origins)])
    if orientation:
        rt = ca.reshape(target[3:12], 3, 3)
        e_rot = 0.5 * sum(ca.cross(rot[:, i], rt[:, i]) for i in range(3))
        err = ca.vertcat(err, e_rot)
        jac = ca.vertcat(jac, ca.horzcat(*axes))
    return err, jac, origins


def cholesky_solve(a, b, ca):
    """Solve a b-by-columns SPD system with an unrolled Cholesky factorization (SX)."""
    n = a.shape[0]
    low = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            acc = a[i, j]
            for k in range(j):
                acc = acc - low[i][k] * low[j][k]
            low[i][j] = ca.sqrt(acc) if i == j else acc / low[j][j]
    cols = []
    for c in range(b.shape[1]):
        y = [None] * n
        for i in range(n):
            acc = b[i, c]
            for k in range(i):
                acc = acc - low[i][k] * y[k]
            y[i] = acc / low[i][i]
        x = [None] * n
        for i in reversed(range(n)):
            acc = y[i]
            for k in range(i + 1, n):
                acc = acc - low[k][i] * x[k]
            x[i] = acc / low[i][i]
        cols.append(ca.vertcat(*x))
    return ca.horzcat(*cols)


def kkt_step(hess, grad, jac, err, damping, ca):
    """Step of min 1/2 dq'H dq + g'dq s.t. J dq = e, by the Schur complement."""
    m = jac.shape[0]
    sol = cholesky_solve(hess, ca.horzcat(jac.T, grad), ca)
    h_jt, h_g = sol[:, :m], sol[:, m]
    schur = ca.mtimes(jac, h_jt) + damping * ca.DM.eye(m)
    nu = cholesky_solve(schur, err + ca.mtimes(jac, h_g), ca)
    return ca.mtimes(h_jt, nu) - h_g


def bounded_step(q, err, jac, grad, hess, lower, upper, damping, max_step, ca):
    """One bounded SQP iteration from symbolic ``q``: the new q (SX, dof x 1).

    ``lower``, ``upper`` (dof,) the joint range the step keeps to (rad; numbers, or
    symbolic where they vary by frame); ``damping`` regularises the Schur complement
    (singular poses, targets out of reach); ``max_step`` (rad) bounds the largest
    joint change.
    """
    lb, ub = (b if isinstance(b, (ca.SX, ca.MX)) else ca.DM(b) for b in (lower, upper))
    dq0 = kkt_step(hess, grad, jac, err, damping, ca)
    # joints that would leave their range are fixed at the limit; re-solve for the rest
    trial = q + dq0
    fixed = ca.logic_or(trial > ub, trial < lb)
    free = 1 - fixed
    d_fix = fixed * (ca.fmin(ca.fmax(trial, lb), ub) - q)
    hess_f = ca.mtimes(ca.mtimes(ca.diag(free), hess), ca.diag(free)) + ca.diag(fixed)
    grad_f = free * (grad + ca.mtimes(hess, d_fix))
    jac_f = ca.mtimes(jac, ca.diag(free))
    dq = free * kkt_step(hess_f, grad_f, jac_f, err - ca.mtimes(jac, d_fix), damping, ca) + d_fix
    scale = ca.fmin(1.0, max_step / (ca.mmax(ca.fabs(dq)) + 1e-300))
    return ca.fmin(ca.fmax(q + scale * dq, lb), ub)
