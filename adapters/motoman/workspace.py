"""The HP3JC's workspace as a signed distance field (metres), for reach reports and fitting.

The arm moves in the vertical plane through the S axis, so its workspace is
a planar region swept around that axis: coordinates ``(r, h)`` with ``r``
the signed distance from the S axis along the arm's reach direction
(negative when the arm reaches over its back) and ``h`` the height above the
L axis. Two regions are rasterized, exactly at each cell centre with the
planar closed form:

* ``wrist``: wrist centres that L and U reach within their limits (the
  workspace of a tool with a given orientation: the tool point is the wrist
  centre minus ``l6 * z6``);
* ``tool``: tool points the planar wrist (R = T = 0) reaches with B within
  its limits (the ``free`` orientation policy's workspace).

A Euclidean distance transform of each gives the signed distance (positive
outside, negative inside), accurate to about one cell (2 and 3 mm).
Points whose azimuth the S axis cannot turn to are further out by the arc
they miss.
"""

from __future__ import annotations

import numpy as np

from .closed_form import TWO_PI, HP3JCGeometry, wrap

WRIST_CELL = 0.002
TOOL_CELL = 0.003
# 5 degrees moves the tool point 12 mm along its arc; the union of the shifted
# wrist regions is smooth enough that this costs well under a cell of accuracy.
TOOL_PITCH_STEP = np.radians(5.0)


class DistanceField:
    """Signed distance (metres) to a planar region on a raster.

    ``values[i, k]`` belongs to ``r = r0 + i * cell``, ``h = h0 + k * cell``.
    """

    def __init__(self, inside: np.ndarray, r0: float, h0: float, cell: float):
        from scipy.ndimage import distance_transform_edt

        self.inside = inside
        self.r0, self.h0, self.cell = r0, h0, cell
        outside = distance_transform_edt(~inside) * cell
        depth = distance_transform_edt(inside) * cell
        self.values = np.where(inside, -depth, outside)
        self.grad_r, self.grad_h = np.gradient(self.values, cell)

    def __call__(self, r, h, gradient: bool = False):
        """Signed distance at planar points ``r``, ``h`` (same shapes), metres;
        with ``gradient`` also d/dr and d/dh. Points off the raster add their
        distance to it."""
        from scipy.ndimage import map_coordinates

        r, h = np.asarray(r, dtype=float), np.asarray(h, dtype=float)
        fi = (r - self.r0) / self.cell
        fk = (h - self.h0) / self.cell
        ni, nk = self.values.shape
        ci, ck = np.clip(fi, 0, ni - 1), np.clip(fk, 0, nk - 1)
        coords = np.stack([ci.ravel(), ck.ravel()])
        d = map_coordinates(self.values, coords, order=1).reshape(r.shape)
        extra = np.hypot(fi - ci, fk - ck) * self.cell
        d = d + extra
        if not gradient:
            return d
        gr = map_coordinates(self.grad_r, coords, order=1).reshape(r.shape)
        gh = map_coordinates(self.grad_h, coords, order=1).reshape(r.shape)
        off = extra > 0
        if off.any():   # off the raster the distance grows along the way back to it
            gr = np.where(off, (fi - ci) * self.cell / np.maximum(extra, 1e-12), gr)
            gh = np.where(off, (fk - ck) * self.cell / np.maximum(extra, 1e-12), gh)
        return d, gr, gh


def _grid(extent: float, cell: float):
    axis = np.arange(-extent, extent + cell / 2, cell)
    return axis, np.meshgrid(axis, axis, indexing="ij")


def _elbow_solutions(geom: HP3JCGeometry, r, h):
    """L, U and the forearm angle beta = L - U for both elbows at planar wrist
    centres; ``ok`` where reached within the L and U limits."""
    k = (r ** 2 + h ** 2 - geom.a2 ** 2 - geom.c ** 2) / (2 * geom.a2 * geom.c)
    reach = np.abs(k) <= 1.0
    delta = np.arccos(np.clip(k, -1, 1))
    out = []
    for d in (delta, -delta):
        q2 = wrap(np.arctan2(r, h) - np.arctan2(geom.c * np.sin(d), geom.a2 + geom.c * np.cos(d)))
        q3 = geom.gamma - d
        q3 = np.where(q3 > geom.upper[2], q3 - TWO_PI, q3)
        ok = reach & (q2 >= geom.lower[1]) & (q2 <= geom.upper[1]) & \
            (q3 >= geom.lower[2]) & (q3 <= geom.upper[2])
        out.append((ok, q2 - q3))
    return out


_CACHE: dict = {}      # (geometry key, kind) -> DistanceField; a few MB each


def wrist_field(geom: HP3JCGeometry) -> DistanceField:
    """Signed distance of wrist centres to the region L and U reach."""
    key = (_key(geom), "wrist")
    if key not in _CACHE:
        extent = geom.a2 + geom.c + 0.05
        axis, (r, h) = _grid(extent, WRIST_CELL)
        inside = np.zeros(r.shape, dtype=bool)
        for ok, _ in _elbow_solutions(geom, r, h):
            inside |= ok
        _CACHE[key] = DistanceField(inside, axis[0], axis[0], WRIST_CELL)
    return _CACHE[key]


def tool_field(geom: HP3JCGeometry) -> DistanceField:
    """Signed distance of tool points to the region the planar wrist reaches."""
    key = (_key(geom), "tool")
    if key not in _CACHE:
        extent = geom.a2 + geom.c + geom.l6 + 0.05
        axis, (r, h) = _grid(extent, TOOL_CELL)
        n = axis.size
        inside = np.zeros((n, n), dtype=bool)
        # Wrist centres on the same raster; each pitch shifts the ones whose B
        # allows that pitch by l6 along it. The pitch arc a wrist centre allows
        # starts at beta + pi/2 - B_max and is B_max - B_min wide.
        width = geom.upper[4] - geom.lower[4]
        arcs = [(ok, ((beta + np.pi / 2 - geom.upper[4]) % TWO_PI).astype(np.float32))
                for ok, beta in _elbow_solutions(geom, r, h)]
        for pitch in np.arange(-np.pi, np.pi, TOOL_PITCH_STEP):
            di = int(round(geom.l6 * np.sin(pitch) / TOOL_CELL))
            dk = int(round(geom.l6 * np.cos(pitch) / TOOL_CELL))
            reached = np.zeros((n, n), dtype=bool)
            for ok, start in arcs:
                reached |= ok & ((np.float32(pitch % TWO_PI) - start) % np.float32(TWO_PI) <= width)
            src = reached[max(0, -di):n - max(0, di), max(0, -dk):n - max(0, dk)]
            inside[max(0, di):n - max(0, -di), max(0, dk):n - max(0, -dk)] |= src
        _CACHE[key] = DistanceField(inside, axis[0], axis[0], TOOL_CELL)
    return _CACHE[key]


def _key(geom: HP3JCGeometry) -> tuple:
    return (geom.d1, geom.l6, geom.a2, geom.c, tuple(geom.lower), tuple(geom.upper))


def signed_distance(geom: HP3JCGeometry, points, free: bool, gradient: bool = False):
    """Signed distance (n,) metres of 3-D ``points`` (n, 3) to the workspace.

    ``free``: the points are tool points and the orientation is free (tool
    field); otherwise they are wrist centres (wrist field). With
    ``gradient`` also returns d(distance)/d(point), shape (n, 3).
    The S axis turns the plane: of the front and back branches the nearer
    counts, and an azimuth outside S's limits adds the arc it misses.
    """
    field = tool_field(geom) if free else wrist_field(geom)
    p = np.asarray(points, dtype=float)
    rho = np.hypot(p[:, 0], p[:, 1])
    h = p[:, 2] - geom.d1
    azimuth = np.arctan2(p[:, 1], p[:, 0])
    best = np.full(len(p), np.inf)
    g = np.zeros((len(p), 3))
    for sign, q1 in ((1.0, azimuth), (-1.0, wrap(azimuth + np.pi))):
        d, gr, gh = field(sign * rho, h, gradient=True)
        miss = np.maximum(0, np.maximum(geom.lower[0] - q1, q1 - geom.upper[0]))
        arc = rho * np.minimum(miss, np.pi / 2)
        total = np.where(miss > 0, np.hypot(np.maximum(d, 0), arc), d)
        better = total < best
        best = np.where(better, total, best)
        if gradient:
            unit = np.stack([p[:, 0], p[:, 1]], axis=1) / np.maximum(rho, 1e-12)[:, None]
            gk = np.column_stack([sign * gr[:, None] * unit, gh])
            g = np.where(better[:, None], gk, g)
    return (best, g) if gradient else best
