"""Choosing one IK branch per frame so that the joints move continuously.

At every frame the closed form gives 8 candidate joint vectors
(:func:`.closed_form.all_branches`); some are outside the joint limits or out
of reach. From a given branch at frame t-1, the *continuous* choice at frame
t is the valid candidate nearest to where the joints' motion from frame t-2
to t-1 (along the path being followed) would carry them, in time at full
speed (each joint's angle divided by its speed limit; R and T compared
modulo 2*pi). With the state (branch now, branch before; the same or one
singularity apart) that defines a map ``next_t: state -> state`` per frame. Following the maps from each of the 8
starting branches is a prefix composition of maps, done for all frames at
once by recursive doubling (log2(n) vectorized gathers instead of a Python
loop over frames). Of the 8 resulting paths the one with the fewest invalid
frames, then the fewest jumps, then the largest joint-limit margin wins.

R and T are then unwrapped along time and shifted into their limits by
multiples of 2*pi, unwinding by a full turn where the path leaves the range
and as few times as possible. If the chosen path still jumps, the wrist's
flip and the windings of R and T are chosen again along its arm branches
by dynamic programming, for the least total time at full speed: a flip
instead of a full turn at R's limit (:func:`_fewest_wrist_jumps`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .closed_form import TWO_PI, WRIST_SINGULAR, HP3JCGeometry, wrap

PERIODIC = (3, 5)   # R and T: any 2*pi equivalent inside the limits may be used
#: Seconds per frame a state off the continuous choice's costs when re-choosing the
#: wrist (:func:`_fewest_wrist_jumps`): it settles ties only.
TIE = 1e-7
#: Frames whose step times the dynamic programming holds at once (2.6 MB each block).
DP_BLOCK = 1024


@dataclass(frozen=True, eq=False)
class BranchChoice:
    """The chosen joint path.

    Attributes
    ----------
    q : ndarray, shape (n, 6)
        Joint angles, radians, R and T unwrapped and shifted into the limits.
    branch : ndarray, shape (n,), int
        Branch index per frame (``4*back + 2*down + flip``).
    valid : ndarray, shape (n,), bool
        Frame reached with every joint inside its limits.
    """

    q: np.ndarray
    branch: np.ndarray
    valid: np.ndarray


def _embed(q, velocity):
    """Joint vectors (..., 6) as points (..., 8) in which squared Euclidean distance is
    the squared time at full speed between them: R and T go onto circles (cos, sin),
    so that 2*pi equivalents coincide."""
    x = q / velocity
    out = np.empty(q.shape[:-1] + (8,))
    out[..., :3] = x[..., :3]
    out[..., 3] = x[..., 4]
    for k, j in ((4, 3), (6, 5)):
        out[..., k] = np.cos(q[..., j]) / velocity[j]
        out[..., k + 1] = np.sin(q[..., j]) / velocity[j]
    return out


# A step moves to the same branch or across one singularity (one label bit).
BITS = np.array([0, 1, 2, 4])
NEIGHBOURS = np.array([[a ^ m for m in BITS] for a in range(8)])      # (8, 4)


def _transition_maps(e, ok):
    """``maps[t, s]``: the state at frame t that continues state s of frame t-1, shape (n, 32).

    A state ``4 * a + k`` is branch a now, having come from branch
    ``a ^ BITS[k]`` the frame before, so that the joints' velocity along the
    path being followed is known. From it the next branch b (a or a
    one-bit neighbour) is the valid candidate nearest to the constant-velocity
    prediction ``2 q[t-1, a] - q[t-2, a ^ BITS[k]]`` (in the embedding of
    :func:`_embed`): at a singularity, where two branches touch, the one the
    joints continue into wins over the one that bounces back. When no
    neighbour is valid the valid branch nearest to branch a is taken (a jump;
    the velocity is forgotten). The state at frame 0 is ``4 * a``: no velocity.
    ``e`` (n, 8, 8) are the embedded candidates.
    """
    n = e.shape[0]
    maps = np.empty((n, 32), dtype=np.intp)
    maps[0] = np.arange(32)
    if n < 2:
        return maps
    # d[t, a, k, j] = |2 e[t-1, a] - e[t-2, a'] - e[t, c]|^2 with a' = a ^ BITS[k] and
    # c = a ^ BITS[j], expanded into Gram matrices of consecutive frames (cheap 8x8
    # products); the terms that do not depend on c do not change the nearest and are left out.
    prev, cur = e[:-1], e[1:]
    before = np.concatenate([e[:1], e[:-2]])
    g_pc = prev @ np.swapaxes(cur, 1, 2)                  # (n-1, 8, 8): prev a . cur c
    g_bc = before @ np.swapaxes(cur, 1, 2)                # before a' . cur c
    n_c = np.einsum("nad,nad->na", cur, cur)
    m = n - 1

    def take(x, index):      # x (m, 8[, 8]) gathered at flat index arrays: np.take is fast
        return np.take(x.reshape(m, -1), index.ravel(), axis=1).reshape((m,) + index.shape)

    a_ = np.arange(8)[:, None, None]
    k_ = NEIGHBOURS[:, :, None]                           # a' per (a, k)
    j_ = NEIGHBOURS[:, None, :]                           # c per (a, j)
    d = take(n_c, j_) - 4.0 * take(g_pc, 8 * a_ + j_) + 2.0 * take(g_bc, 8 * k_ + j_)  # (m, a, k, j)
    ok_c = take(ok[1:], j_)                                                  # (m, a, 1, j)
    c = np.argmin(np.where(ok_c, d, np.inf), axis=3)                         # (m, a, k)
    stuck = ~ok[1:].any(axis=1)[:, None, None]
    c = np.where(stuck, np.argmin(d, axis=3), c)
    b = np.take(NEIGHBOURS.ravel(), 4 * np.arange(8)[None, :, None] + c)   # NEIGHBOURS[a, c]
    nxt = b * 4 + c
    blocked = ~ok_c[:, :, 0, :].any(axis=2) & ~stuck[:, :, 0]                # (m, a)
    if blocked.any():
        ts, aa = np.nonzero(blocked)
        dj = ((e[ts, aa][:, None, :] - e[ts + 1]) ** 2).sum(axis=-1)             # (q, 8)
        nxt[ts, aa, :] = 4 * np.argmin(np.where(ok[ts + 1], dj, np.inf), axis=1)[:, None]
    maps[1:] = nxt.reshape(n - 1, 32)
    return maps


def _compose_prefix(maps: np.ndarray) -> np.ndarray:
    """``out[t] = maps[t] o maps[t-1] o ... o maps[0]`` for maps (n, k) of int indices."""
    out = maps.copy()
    n, k = out.shape
    shift = 1
    while shift < n:
        # out[t] <- out[t][out[t - shift]], as one flat gather
        rows = np.arange(n - shift)[:, None] * k
        out[shift:] = np.take(out[shift:].ravel(), out[:-shift] + rows)
        shift *= 2
    return out


def _unwrap_into_limits(q: np.ndarray, geom: HP3JCGeometry, joints) -> np.ndarray:
    """Unwrap the periodic ``joints`` along time and choose, frame by frame, the
    multiple of 2*pi (the winding) that keeps them inside their limits.

    The path starts in the winding that stays inside longest (among ties the
    one with most frames inside, then the one centring the path); where a
    frame leaves the range, the joint unwinds by 2*pi once, into the winding
    that then stays inside longest, and keeps it (a jump the report shows).
    Each frame's windings inside the range are consecutive integers, so this
    greedy choice unwinds the fewest times. A frame no winding fits (a range
    under 2*pi) is folded to just above the lower limit and counts as outside.
    """
    q = q.copy()
    for j in joints:
        col = np.unwrap(q[:, j])
        lo, hi = geom.lower[j], geom.upper[j]
        k_lo = np.floor((lo - col.max()) / TWO_PI) - 1
        k_hi = np.ceil((hi - col.min()) / TWO_PI) + 1
        ks = np.arange(k_lo, k_hi + 1)
        if ks.size > 64:      # a wild excursion: only the shifts near centring matter
            centre = np.round(((lo + hi) - (col.min() + col.max())) / 2 / TWO_PI)
            ks = np.arange(centre - 3, centre + 4)
        shifted = col[None, :] + TWO_PI * ks[:, None]
        inside = ((shifted >= lo) & (shifted <= hi)).sum(axis=1)
        off_centre = np.abs(shifted.min(axis=1) + shifted.max(axis=1) - (lo + hi))
        preference = ks[np.lexsort((off_centre, -inside))]
        q[:, j] = _fewest_unwinds(col, lo, hi, preference)
    return q


def _fewest_unwinds(col: np.ndarray, lo: float, hi: float, preference: np.ndarray) -> np.ndarray:
    """``col`` (n,) radians, continuous, shifted per frame by windings ``k * 2*pi`` inside
    [lo, hi] with as few changes of k as possible; ``preference`` orders the first k's ties."""
    k_min = np.ceil((lo - col) / TWO_PI)      # the windings inside at each frame: k_min..k_max
    k_max = np.floor((hi - col) / TWO_PI)
    n = len(col)

    def stays_inside(k, t):
        """Frames from t on that winding k keeps inside."""
        out = (k < k_min[t:]) | (k > k_max[t:])
        return int(np.argmax(out)) if out.any() else n - t

    out = np.empty(n)
    t, k = 0, None
    while t < n:
        if k_min[t] > k_max[t]:               # no winding fits: outside whatever is chosen
            out[t] = lo + (col[t] - lo) % TWO_PI
            t += 1
            continue
        fitting = np.arange(k_min[t], k_max[t] + 1)
        if k is None:      # the first frame: ties go by the preference for the whole path
            rank = {c: -i for i, c in enumerate(preference)}
            tie = lambda c: rank.get(c, -len(rank))  # noqa: E731
        else:              # an unwinding: ties go to the angle nearest mid-range
            tie = lambda c: -abs(col[t] + TWO_PI * c - (lo + hi) / 2)  # noqa: E731
        k = max(fitting, key=lambda c: (stays_inside(c, t), tie(c)))
        stop = t + stays_inside(k, t)
        out[t:stop] = col[t:stop] + TWO_PI * k
        t = stop
    return out


def _fill_singular_wrist(q: np.ndarray) -> np.ndarray:
    """At exact wrist singularities keep R from the last regular frame (T takes the rest)."""
    singular = np.abs(np.sin(q[:, 4])) < WRIST_SINGULAR
    if not singular.any() or singular.all():
        return q
    q = q.copy()
    idx = np.where(~singular, np.arange(len(q)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.argmax(~singular))
    idx[idx < 0] = first
    sign = np.where(np.cos(q[:, 4]) >= 0, 1.0, -1.0)    # B = 0: R + T fixed; B = pi: R - T fixed
    total = q[:, 3] + sign * q[:, 5]
    new_r = q[idx, 3]
    q[singular, 3] = new_r[singular]
    q[singular, 5] = wrap(sign[singular] * (total[singular] - new_r[singular]))
    return q


def _windings(lo: float, hi: float) -> np.ndarray:
    """The multiples k of 2*pi for which some angle in (-pi, pi] plus 2*pi*k is in [lo, hi]."""
    return np.arange(np.ceil((lo - np.pi) / TWO_PI), np.floor((hi + np.pi) / TWO_PI) + 1)


def _fewest_wrist_jumps(geom: HP3JCGeometry, solutions: np.ndarray, ok: np.ndarray,
                        given: BranchChoice, first=None, closeness: float = 0.2,
                        weight: float = 1e-4) -> BranchChoice:
    """Re-choose the wrist flip and the windings of R and T along the ``given`` path's
    arm labels (back, elbow), for the least total time at full speed.

    The flipped wrist (R + pi, -B, T + pi) and the 2*pi equivalents of R and T
    put the tool at the same pose with the same S, L, U. Over the states (flip,
    R winding, T winding) of every frame, dynamic programming finds the sequence
    whose summed step times (each step's largest joint move over its speed
    limit) are least: where the continuous choice would unwind R by a full turn
    at a limit, flipping the wrist may move it half as far and away from the
    limit for good. Frames stay valid wherever a valid state exists; among
    equal times, R, B and T keep off their limits (``weight`` seconds per frame
    and joint within ``closeness`` rad of a limit, scaled by how close), and then
    the given path is kept (a jump as late as it was). ``first`` (6,) radians:
    the first frame's state is the one nearest to it.
    """
    n = len(given.branch)
    frames = np.arange(n)
    arm = given.branch & ~1
    lo, hi, speed = geom.lower, geom.upper, geom.velocity
    wrist = np.stack([_fill_singular_wrist(solutions[frames, arm | f]) for f in (0, 1)],
                     axis=1)                                            # (n, flip, 6)
    kr, kt = _windings(lo[3], hi[3]), _windings(lo[5], hi[5])
    r = wrap(wrist[:, :, 3])[:, :, None] + TWO_PI * kr                  # (n, flip, R winding)
    t = wrap(wrist[:, :, 5])[:, :, None] + TWO_PI * kt                  # (n, flip, T winding)
    b = wrist[:, :, 4]                                                   # (n, flip)
    shape = (2, len(kr), len(kt))
    states = int(np.prod(shape))
    flip_ok = ok[frames[:, None], arm[:, None] | np.array([0, 1])] & (b >= lo[4]) & (b <= hi[4])
    valid = (flip_ok[:, :, None, None] & ((r >= lo[3]) & (r <= hi[3]))[:, :, :, None]
             & ((t >= lo[5]) & (t <= hi[5]))[:, :, None, :]).reshape(n, states)
    allowed = valid | ~valid.any(axis=1, keepdims=True)

    def near(x, j):
        return np.maximum(0.0, 1.0 - np.minimum(x - lo[j], hi[j] - x) / closeness)

    penalty = (near(b, 4)[:, :, None, None] + near(r, 3)[:, :, :, None]
               + near(t, 5)[:, :, None, :]).reshape(n, states)
    # (R, B, T) of every state (n, states, 3): ties go to the given path's own states
    angles = np.stack(np.broadcast_arrays(r[:, :, :, None], b[:, :, None, None],
                                          t[:, :, None, :]), axis=-1).reshape(n, states, 3)
    own = np.abs(angles - given.q[:, None, 3:]).sum(axis=2).argmin(axis=1)
    stay = np.where(allowed, weight * penalty + TIE * (np.arange(states) != own[:, None]), np.inf)
    if first is not None:
        nearest = np.abs(angles[0] - first[3:]).sum(axis=1).argmin()
        stay[0] = np.where(np.arange(states) == nearest, stay[0], np.inf)
    xr, xb, xt = r / speed[3], b / speed[4], t / speed[5]
    arm_step = np.abs(np.diff(wrist[:, 0, :3] / speed[:3], axis=0)).max(axis=1)

    def steps(a, z):
        """Step times at full speed from frame k to k + 1 for k in [a, z): shape
        (z - a, states now, states before); the arm's part is common to all states."""
        d_r = np.abs(xr[a + 1:z + 1, :, :, None, None] - xr[a:z, None, None, :, :])
        d_t = np.abs(xt[a + 1:z + 1, :, :, None, None] - xt[a:z, None, None, :, :])
        d_b = np.maximum(np.abs(xb[a + 1:z + 1, :, None] - xb[a:z, None, :]),
                         arm_step[a:z, None, None])
        return np.maximum(np.maximum(d_r[:, :, :, None, :, :, None],
                                     d_t[:, :, None, :, :, None, :]),
                          d_b[:, :, None, None, :, None, None]).reshape(z - a, states, states)

    cost = stay[0]
    back = np.empty((n - 1, states), dtype=np.intp)
    rows = np.arange(states) * states
    for a in range(0, n - 1, DP_BLOCK):         # in blocks: memory stays bounded
        block = steps(a, min(a + DP_BLOCK, n - 1))
        for k, step in enumerate(block, start=a):
            total = step + cost
            back[k] = total.argmin(axis=1)
            cost = total.ravel()[rows + back[k]] + stay[k + 1]
    path = np.empty(n, dtype=np.intp)
    path[-1] = int(np.argmin(cost))
    for k in range(n - 2, -1, -1):
        path[k] = back[k, path[k + 1]]
    flip, wr, wt = np.unravel_index(path, shape)
    q = wrist[frames, flip].copy()
    q[:, 3], q[:, 5] = r[frames, flip, wr], t[frames, flip, wt]
    return BranchChoice(q, arm | flip, valid[frames, path])


def _full_speed_time(q: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """Each step's time at full speed (n - 1,): its largest joint move over the speed limit."""
    return (np.abs(np.diff(q, axis=0)) / velocity).max(axis=1)


def choose_branches(geom: HP3JCGeometry, solutions: np.ndarray, ok: np.ndarray,
                    start=None, jump: float = 0.1) -> BranchChoice:
    """Pick one branch per frame, continuous along the path.

    Parameters
    ----------
    solutions : array, shape (n, 8, 6)
        Candidates from :func:`.closed_form.all_branches`, radians.
    ok : array, shape (n, 8), bool
        Candidate reachable and inside the limits.
    start : array, shape (6,), optional
        Configuration the robot starts from: the first frame takes the
        branch nearest to it. By default every starting branch is tried.
    jump : float
        A step needing more than ``jump`` seconds at full speed counts as a
        jump when comparing the candidate paths.
    """
    n = solutions.shape[0]
    velocity = geom.velocity
    e = _embed(solutions, velocity)
    maps = _transition_maps(e, ok)
    paths = _compose_prefix(maps) // 4                  # (n, 32): branch at t per start state
    starts = np.arange(8)
    if start is not None:
        e0 = _embed(np.asarray(start, dtype=float), velocity)
        d0 = ((e[0] - e0) ** 2).sum(axis=1)
        d0 = np.where(ok[0], d0, np.inf) if ok[0].any() else d0
        starts = np.array([int(np.argmin(d0))])
    candidates = []
    frames = np.arange(n)
    span = geom.upper - geom.lower
    seen = set()
    # A path's invalid frames are at least those whose candidate is not ok (its R and T
    # windings can only add more): try the starts fewest-first and stop at the first
    # whose floor already exceeds the best path's count, which is the sort's first key.
    floor = (~ok[frames[:, None], paths[:, 4 * starts]]).sum(axis=0)
    for i in np.lexsort((starts, floor)):
        b0 = starts[i]
        if candidates and floor[i] > min(c[0][0] for c in candidates):
            break
        br = paths[:, 4 * b0]                           # start state: b0, no velocity
        if br.tobytes() in seen:      # starts that merge into the same path
            continue
        seen.add(br.tobytes())
        q = _fill_singular_wrist(solutions[frames, br])
        q = _unwrap_into_limits(q, geom, PERIODIC)
        valid = ok[frames, br] & ((q >= geom.lower) & (q <= geom.upper)).all(axis=1)
        jumps = int((_full_speed_time(q, velocity) > jump).sum()) if n > 1 else 0
        margin = float((np.minimum(q - geom.lower, geom.upper - q) / span).min())
        candidates.append(((int((~valid).sum()), jumps, -margin, int(b0)), q, br, valid))
    candidates.sort(key=lambda c: c[0])
    _, q, br, valid = candidates[0]
    choice = BranchChoice(q, br, valid)
    if n > 1 and candidates[0][0][1] > 0:    # jumps: the wrist may do them faster
        wrist = _fewest_wrist_jumps(geom, solutions, ok, choice,
                                    first=q[0] if start is not None else None)
        if wrist.valid.sum() >= valid.sum() and \
                _full_speed_time(wrist.q, velocity).sum() < _full_speed_time(q, velocity).sum():
            return wrist
    return choice
