"""Sim(3) motion averaging: consistent transforms for a graph of registrations.

Registrations around a loop (human -> baxter -> motoman -> human) never
compose exactly to the identity. Motion averaging (Govindu 2001/2004,
"Lie-algebraic averaging for globally consistent motion estimation"; the
thesis names it as future work) finds one pose ``G_i`` per platform, mapping
its frame into a reference frame, that agrees best with every measured
``M_ij`` (frame i -> frame j), so that ``M_ij ~ G_j^-1 G_i``. The averaged
edges ``G_j^-1 G_i`` then compose to the identity around every loop.

A similarity splits into parts that can be averaged one after another:
``G_j M_ij = G_i`` holds when

* scales: ``log S_i - log S_j = log s_ij``, a linear least-squares problem;
* rotations: ``Q_i = Q_j R_ij``, averaged on SO(3) by Govindu's iteration
  (linearise the world-frame residual ``log(Q_j R_ij Q_i^T)``, solve for
  corrections on the tree of unknowns, repeat);
* translations: ``p_i - p_j = S_j Q_j t_ij``, linear once scales and
  rotations are fixed.

Each edge has a weight (the caller uses 1 / relative residual squared).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..errors import InputError
from ..sim3 import Sim3
from .steps import exp_rotation, log_rotation


def loop_inconsistency(transforms: Sequence[Sim3]) -> dict:
    """How far a loop of transforms is from closing.

    ``transforms`` are the edges in order (the first applied first); their
    composition maps the loop's first frame to itself. Returns
    ``{"rotation_deg", "scale", "translation"}``: the composition's rotation
    angle in degrees, ``|scale - 1|`` and translation norm in metres (the
    first frame's units).
    """
    total = Sim3.identity()
    for transform in transforms:
        total = transform @ total
    return {"rotation_deg": float(np.degrees(total.rotation_angle())),
            "scale": abs(total.scale - 1.0),
            "translation": float(np.linalg.norm(total.translation))}


def average_sim3(nodes: Sequence[str], edges: Sequence[tuple], iterations: int = 50,
                 tol: float = 1e-12) -> dict:
    """Consistent poses for the nodes of a connected graph of similarity edges.

    Parameters
    ----------
    nodes : sequence of str
        The first is the reference (its pose is the identity).
    edges : sequence of (i, j, Sim3 i2j, weight)
        Measured transforms between node names; weight > 0.

    Returns
    -------
    dict node -> Sim3 pose (node frame -> reference frame). Raises
    InputError when the edges do not connect every node.
    """
    index = {n: k for k, n in enumerate(nodes)}
    if len(index) != len(nodes):
        raise InputError("node names must be unique")
    rows = []
    for i, j, transform, weight in edges:
        if i not in index or j not in index:
            raise InputError(f"edge {i!r} -> {j!r} names an unknown node")
        if not weight > 0:
            raise InputError(f"edge {i!r} -> {j!r} has a non-positive weight")
        rows.append((index[i], index[j], transform, float(weight)))
    _check_connected(len(nodes), rows, nodes)
    n = len(nodes)

    log_s = _solve_tree_system(n, [(i, j, np.log(m.scale), w) for i, j, m, w in rows], 1)[:, 0]
    rotations = _average_rotations(n, rows, iterations, tol)
    scales = np.exp(log_s)
    translations = _solve_tree_system(
        n, [(i, j, scales[j] * rotations[j] @ m.translation, w) for i, j, m, w in rows], 3)
    return {name: Sim3(scales[k], rotations[k], translations[k]) for name, k in index.items()}


def averaged_edges(poses: dict, pairs: Sequence[tuple]) -> list:
    """The consistent edge ``G_j^-1 G_i`` for each (i, j) in ``pairs``."""
    return [poses[j].inverse() @ poses[i] for i, j in pairs]


def _solve_tree_system(n, rows, dims):
    """Weighted least squares for ``x_i - x_j = b_ij`` with ``x_0 = 0``; (n, dims)."""
    a = np.zeros((len(rows), n))
    b = np.zeros((len(rows), dims))
    w = np.zeros(len(rows))
    for r, (i, j, value, weight) in enumerate(rows):
        a[r, i], a[r, j] = 1.0, -1.0
        b[r] = value
        w[r] = np.sqrt(weight)
    x = np.zeros((n, dims))
    x[1:] = np.linalg.lstsq(a[:, 1:] * w[:, None], b * w[:, None], rcond=None)[0]
    return x


def _average_rotations(n, rows, iterations, tol):
    rotations = _spanning_rotations(n, rows)
    for _ in range(iterations):
        # world-frame residual of each edge: Q_j R_ij Q_i^T should be I;
        # with Q_k <- exp(d_k) Q_k it becomes exp(r_ij + d_j - d_i) to first order
        corrections = _solve_tree_system(
            n, [(i, j, log_rotation(rotations[j] @ m.rotation @ rotations[i].T), w)
                for i, j, m, w in rows], 3)
        rotations = [exp_rotation(corrections[k]) @ rotations[k] for k in range(n)]
        if np.abs(corrections).max() < tol:
            break
    return rotations


def _spanning_rotations(n, rows):
    """Rotations from a breadth-first spanning tree (the starting point)."""
    rotations = [None] * n
    rotations[0] = np.eye(3)
    frontier = [0]
    while frontier:
        k = frontier.pop(0)
        for i, j, m, _ in rows:
            if i == k and rotations[j] is None:      # Q_i = Q_j R_ij
                rotations[j] = rotations[i] @ m.rotation.T
                frontier.append(j)
            elif j == k and rotations[i] is None:
                rotations[i] = rotations[j] @ m.rotation
                frontier.append(i)
    return rotations


def _check_connected(n, rows, names):
    seen, frontier = {0}, [0]
    while frontier:
        k = frontier.pop()
        for i, j, _, _ in rows:
            for a, b in ((i, j), (j, i)):
                if a == k and b not in seen:
                    seen.add(b)
                    frontier.append(b)
    if len(seen) != n:
        missing = ", ".join(repr(names[k]) for k in range(n) if k not in seen)
        raise InputError(f"the registrations do not connect {missing} to {names[0]!r}")
