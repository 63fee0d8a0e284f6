"""Support polygons and the signed distance of the ZMP to their edges.

The support polygon of a frame is the sole rectangle of the support foot in
single support, or the convex hull of both sole rectangles in double support
(the ZMP criterion of Kurazume Sec. II: the ZMP must stay inside it).  A sole
rectangle is ``sole_length`` [m] along the foot's own x axis (rotated by the
foot's yaw) and ``sole_width`` [m] across, centred on the sole centre.

:func:`support_margin` gives, for every frame, the distance [m] from a point
to the polygon's boundary: positive inside, negative outside (then it is
minus the Euclidean distance to the polygon) — the ``zmp_margin_m`` series
and the ``zmp_margin_min_m`` metric.  All frames are done at once.  For
drawing one frame, :func:`support_polygon` gives the polygon itself
(counter-clockwise) and :func:`signed_distance` the same margin to it.
"""
from __future__ import annotations

import itertools

import numpy as np

_CORNERS = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=float) * 0.5   # counter-clockwise


def sole_corners(foot: np.ndarray, length: float, width: float) -> np.ndarray:
    """Corners (..., 4, 2) [m] of the sole rectangles of ``foot (..., 4)`` = x y z yaw, counter-clockwise."""
    f = np.asarray(foot, dtype=float)
    c, s = np.cos(f[..., 3]), np.sin(f[..., 3])
    local = _CORNERS * np.array([length, width])
    x = f[..., None, 0] + c[..., None] * local[:, 0] - s[..., None] * local[:, 1]
    y = f[..., None, 1] + s[..., None] * local[:, 0] + c[..., None] * local[:, 1]
    return np.stack([x, y], axis=-1)


def _dot2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot products of planar vectors ``(..., 2)``."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (...) from points p to the segments a–b, all (..., 2)."""
    d = b - a
    L2 = _dot2(d, d)
    t = np.clip(_dot2(p - a, d) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
    e = p - (a + t[..., None] * d)
    return np.sqrt(_dot2(e, e))


def polygon_margin(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Signed distance (N,) of ``points (N,2)`` to the convex hull of ``vertices (N,V,2)``.

    Positive inside (distance to the nearest edge), negative outside (minus
    the distance to the hull).  Hull edges are found among all vertex pairs:
    a pair is an edge when every vertex lies on one side of its line.  All
    pairs of all frames are tested at once.
    """
    p = np.asarray(points, dtype=float)
    v = np.asarray(vertices, dtype=float)
    n, nv = v.shape[0], v.shape[1]
    pairs = np.array(list(itertools.combinations(range(nv), 2)), dtype=int).reshape(-1, 2)
    if pairs.size == 0:
        return np.full(n, np.inf)
    a, b = v[:, pairs[:, 0]], v[:, pairs[:, 1]]                            # (N,P,2)
    d = b - a
    L = np.sqrt(_dot2(d, d))
    ok = L > 1e-12
    nrm = np.stack([-d[..., 1], d[..., 0]], axis=-1) / np.where(ok, L, 1.0)[..., None]
    side = _dot2(v[:, None, :, :] - a[:, :, None, :], nrm[:, :, None, :])   # (N,P,V)
    tol = 1e-12
    left = np.all(side >= -tol, axis=2)
    right = np.all(side <= tol, axis=2)
    edge = ok & (left | right)
    sgn = np.where(left, 1.0, -1.0)
    dist = _dot2(p[:, None, :] - a, nrm) * sgn                           # inward positive
    inside = np.where(edge, dist, np.inf).min(axis=1, initial=np.inf)
    is_out = (edge & (dist < 0)).any(axis=1)
    seg = _segment_distance(p[:, None, :], a, b)
    outside = np.where(edge, seg, np.inf).min(axis=1, initial=np.inf)
    return np.where(is_out, -outside, inside)


def support_vertices(feet: dict[str, np.ndarray], support: np.ndarray, length: float, width: float) -> np.ndarray:
    """Vertices (N,8,2) of each frame's support polygon (single support: the sole's 4 corners, twice)."""
    left = sole_corners(feet["left"], length, width)
    right = sole_corners(feet["right"], length, width)
    sup = np.asarray(support)
    both = np.concatenate([left, right], axis=1)
    out = both.copy()
    lm = sup == "left"
    rm = sup == "right"
    out[lm] = np.concatenate([left[lm], left[lm]], axis=1)
    out[rm] = np.concatenate([right[rm], right[rm]], axis=1)
    return out


def rectangle_margin(points: np.ndarray, foot: np.ndarray, length: float, width: float) -> np.ndarray:
    """Signed distance (N,) of ``points (N,2)`` to the sole rectangles of ``foot (N,4)`` = x y z yaw: in the
    sole's own axes (d_x, d_y), ``min(length/2 − |d_x|, width/2 − |d_y|)`` inside and minus the distance
    ``|(|d_x| − length/2, |d_y| − width/2)⁺|`` outside (:func:`polygon_margin` of the four corners)."""
    f = np.asarray(foot, dtype=float)
    p = np.asarray(points, dtype=float)
    c, s = np.cos(f[:, 3]), np.sin(f[:, 3])
    ex, ey = p[:, 0] - f[:, 0], p[:, 1] - f[:, 1]
    ox = np.abs(c * ex + s * ey) - 0.5 * length
    oy = np.abs(-s * ex + c * ey) - 0.5 * width
    outside = np.hypot(np.maximum(ox, 0.0), np.maximum(oy, 0.0))
    return np.where((ox > 0) | (oy > 0), -outside, -np.maximum(ox, oy))


def support_margin(points: np.ndarray, feet: dict[str, np.ndarray], support: np.ndarray,
                   length: float, width: float) -> np.ndarray:
    """Signed margin (N,) [m] of ``points (N,2)`` in each frame's support polygon (see the module docstring):
    a single support's rectangle directly (:func:`rectangle_margin`), a double support's hull by its edges."""
    sup = np.asarray(support)
    pts = np.asarray(points, dtype=float)
    out = np.empty(len(sup))
    for side in ("left", "right"):
        on = sup == side
        if on.any():
            out[on] = rectangle_margin(pts[on], np.asarray(feet[side])[on], length, width)
    dbl = sup == "double"
    if dbl.any():
        out[dbl] = polygon_margin(pts[dbl], support_vertices(feet, support, length, width)[dbl])
    return out


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K,2) of floor points (M,2), counter-clockwise (Andrew's monotone chain)."""
    pts = np.unique(np.round(np.asarray(points, dtype=float), 12), axis=0)
    if len(pts) <= 2:
        return pts

    def cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
        return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))

    def chain(ordered: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for p in ordered:
            while len(out) >= 2 and cross(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    return np.array(chain(pts)[:-1] + chain(pts[::-1])[:-1])


def support_polygon(feet: dict[str, np.ndarray], support: str, length: float, width: float) -> np.ndarray:
    """The support polygon (K,2) of one frame, counter-clockwise: the support sole, or the hull of both soles.

    ``feet`` side → (4,) sole x y z yaw of that frame; ``support`` is
    ``"left"``, ``"right"`` or ``"double"``.
    """
    if support in feet:
        return sole_corners(feet[support], length, width)
    corners = np.concatenate([sole_corners(feet[s], length, width) for s in ("left", "right") if s in feet])
    return convex_hull(corners)


def signed_distance(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Signed distance (P,) [m] from floor points (P,2) to one convex polygon (K,2): positive inside
    (:func:`polygon_margin` with the same polygon for every point)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    poly = np.asarray(polygon, dtype=float)
    return polygon_margin(pts, np.broadcast_to(poly, (pts.shape[0],) + poly.shape))


def intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    """Runs of True in ``mask`` as (first, last) index pairs."""
    m = np.asarray(mask, dtype=bool)
    if not m.any():
        return []
    d = np.diff(np.concatenate([[0], m.astype(int), [0]]))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))
