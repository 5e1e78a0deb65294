"""The cheapest path through a grid of candidate states, one state per frame.

Used by the ``free`` orientation policy (:mod:`.free_path`): the states of
a frame are ``(arm branch, B)`` pairs on a grid of B angles. From one
frame to the next a path may stay, move one grid step on the same arm
branch (cost ``step_cost``), or *jump* to any state (cost ``jump_cost``).
Dynamic programming (Viterbi, min-plus) finds the path of least total cost
exactly: ``sum(node[k, state_k]) + transitions``.

A jump is a discontinuity of the joint path; with ``jump_cost`` larger than
any sum of feasible node costs it is taken only where it avoids a frame
that no continuous path can serve (a node cost of at least ``jump_cost``).
"""

from __future__ import annotations

import numpy as np


def cheapest_path(node: np.ndarray, step_cost: float, jump_cost):
    """Viterbi over frames.

    Parameters
    ----------
    node : array, shape (n, branches, grid)
        Cost of each state at each frame (dimensionless).
    step_cost : float
        Cost of moving one grid step on the same branch.
    jump_cost : float or array, shape (n,)
        Cost of moving to any state (into frame k).

    Returns
    -------
    states : ndarray, shape (n, 2), int
        ``(branch, grid index)`` per frame.
    jumps : ndarray, int
        Frames entered by a jump (ascending).
    """
    node = np.asarray(node, dtype=float)
    n, b, g = node.shape
    jump_cost = np.broadcast_to(np.asarray(jump_cost, dtype=float), (n,))
    cost = np.empty((n, b, g))          # best total up to and including frame k
    arrival = np.empty((n, b, g))       # ... up to frame k, without frame k's node cost
    buf = np.full((b, g + 2), np.inf)     # the grid's ends have one neighbour
    c = node[0].copy()
    cost[0] = c
    for k in range(1, n):
        buf[:, 1:-1] = c
        best = np.minimum(np.minimum(buf[:, :-2], buf[:, 2:]) + step_cost, c)
        floor = c.min() + jump_cost[k]
        if best.max() > floor:
            np.minimum(best, floor, out=best)
        arrival[k] = best
        c = best + node[k]
        cost[k] = c
    return _backtrack(cost, arrival, step_cost)


def _backtrack(cost, arrival, step_cost):
    """Follow the choices back from the cheapest last state (the same arithmetic as
    the forward pass, so the comparisons are exact)."""
    n, b, g = cost.shape
    states = np.empty((n, 2), dtype=int)
    br, p = np.unravel_index(int(np.argmin(cost[-1])), (b, g))
    jumps = []
    for k in range(n - 1, 0, -1):
        states[k] = br, p
        prev = cost[k - 1, br]
        here = arrival[k, br, p]
        left = prev[p - 1] if p > 0 else np.inf
        right = prev[p + 1] if p + 1 < g else np.inf
        if here == prev[p]:
            continue
        if here == min(left, right) + step_cost:
            p = p - 1 if left <= right else p + 1
            continue
        br, p = np.unravel_index(int(np.argmin(cost[k - 1])), (b, g))
        jumps.append(k)
    states[0] = br, p
    return states, np.asarray(jumps[::-1], dtype=int)
