"""The cheapest path through a grid of candidate states, one state per frame.

Used by the ``free`` orientation policy (:mod:`.free_path`): the states of
a frame are ``(arm branch, B)`` pairs on a grid of B angles. From one
frame to the next a path may stay, move one grid step on the same arm
branch (cost ``step_cost``), or *jump* to any state (cost ``jump_cost``);
on frames marked ``relabel`` a branch continues under its partner's label
(the tool point crossing the S axis turns "front" into "back").
Dynamic programming (Viterbi, min-plus) finds the path of least total cost
exactly: ``sum(node[k, state_k]) + transitions``.

A jump is a discontinuity of the joint path; with ``jump_cost`` larger than
any sum of feasible node costs it is taken only where it avoids a frame
that no continuous path can serve (a node cost of at least ``jump_cost``).
"""

from __future__ import annotations

import numpy as np


def cheapest_path(node: np.ndarray, step_cost: float, jump_cost, relabel=None, partner=None,
                  cuts=None):
    """Viterbi over frames.

    Parameters
    ----------
    node : array, shape (n, branches, grid)
        Cost of each state at each frame (dimensionless).
    step_cost : float
        Cost of moving one grid step on the same branch.
    jump_cost : float or array, shape (n,)
        Cost of moving to any state (into frame k).
    relabel : array of bool, shape (n,), optional
        Frames whose branches continue those of the previous frame under another
        label: into such a frame, branch ``partner[b]`` continues as branch ``b``
        (staying on ``b`` needs a jump).
    partner : sequence of int, shape (branches,), optional
        The relabelling (a permutation; required with ``relabel``).
    cuts : (stay, from_below, from_above), arrays of bool, shape (n, branches, grid), optional
        Moves into state (k, b, i) from (k - 1, b', i), (k - 1, b', i - 1) and
        (k - 1, b', i + 1) (b' the branch b continues, see ``relabel``) that are
        not continuous: such a state is then entered only by a jump.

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
    relabel = np.zeros(n, dtype=bool) if relabel is None else np.asarray(relabel, dtype=bool)
    partner = np.arange(b) if partner is None else np.asarray(partner, dtype=int)
    if cuts is None:
        cuts = tuple(np.zeros((n, b, g), dtype=bool) for _ in range(3))
    cut_stay, cut_below, cut_above = (np.asarray(x, dtype=bool) for x in cuts)
    any_cut = (cut_stay | cut_below | cut_above).any(axis=(1, 2))
    cost = np.empty((n, b, g))          # best total up to and including frame k
    arrival = np.empty((n, b, g))       # ... up to frame k, without frame k's node cost
    buf = np.full((b, g + 2), np.inf)   # the grid's ends have one neighbour
    inner = buf[:, 1:-1]
    below, above = buf[:, :-2], buf[:, 2:]
    moved = np.empty((b, g))
    cost[0] = node[0]
    inner[...] = node[0]
    special = relabel | any_cut
    for k in range(1, n):
        floor = inner.min() + jump_cost[k]
        best = arrival[k]
        if special[k]:
            if relabel[k]:
                inner[...] = inner[partner]
            np.minimum(np.where(cut_below[k], np.inf, below),
                       np.where(cut_above[k], np.inf, above), out=moved)
            moved += step_cost
            np.minimum(moved, np.where(cut_stay[k], np.inf, inner), out=best)
        else:
            np.minimum(below, above, out=moved)
            moved += step_cost
            np.minimum(moved, inner, out=best)
        np.minimum(best, floor, out=best)
        np.add(best, node[k], out=inner)
        cost[k] = inner
    return _backtrack(cost, arrival, step_cost, relabel, partner, (cut_stay, cut_below, cut_above))


def _backtrack(cost, arrival, step_cost, relabel, partner, cuts):
    """Follow the choices back from the cheapest last state (the same arithmetic as
    the forward pass, so the comparisons are exact)."""
    n, b, g = cost.shape
    states = np.empty((n, 2), dtype=int)
    br, p = np.unravel_index(int(np.argmin(cost[-1])), (b, g))
    jumps = []
    for k in range(n - 1, 0, -1):
        states[k] = br, p
        came = int(partner[br]) if relabel[k] else br
        prev = cost[k - 1, came]
        here = arrival[k, br, p]
        left = prev[p - 1] if p > 0 and not cuts[1][k, br, p] else np.inf
        right = prev[p + 1] if p + 1 < g and not cuts[2][k, br, p] else np.inf
        if here == prev[p] and not cuts[0][k, br, p]:
            br = came
            continue
        if min(left, right) < np.inf and here == min(left, right) + step_cost:
            br, p = came, (p - 1 if left <= right else p + 1)
            continue
        br, p = np.unravel_index(int(np.argmin(cost[k - 1])), (b, g))
        jumps.append(k)
    states[0] = br, p
    return states, np.asarray(jumps[::-1], dtype=int)
