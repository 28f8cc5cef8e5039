"""PointNet++ sampling and grouping, mirrored exactly by planner/src/grasp/learned/grouping.rs.

Both sides compute the same indices from the same f32 points: farthest-point sampling that
starts at point 0 (ties go to the lowest index), and ball queries that take the first `k`
points in index order closer than `radius` (strictly), padded with the first one found.
"""

import numpy as np


def farthest_points(points: np.ndarray, n: int) -> np.ndarray:
    """Indices of `n` points of `points` (M, 3) float32 by farthest-point sampling from 0."""
    m = points.shape[0]
    if m == 0:
        raise ValueError("farthest_points: empty cloud")
    x, y, z = (points[:, i].astype(np.float32) for i in range(3))
    dist = np.full(m, np.inf, dtype=np.float32)
    chosen = np.empty(n, dtype=np.int64)
    current = 0
    for i in range(n):
        chosen[i] = current
        dx = x - x[current]
        dy = y - y[current]
        dz = z - z[current]
        d = dx * dx + dy * dy
        d = d + dz * dz
        np.minimum(dist, d, out=dist)
        current = int(np.argmax(dist))
    return chosen


def ball_query(points: np.ndarray, centres: np.ndarray, radius: float, k: int) -> np.ndarray:
    """(S, k) indices: for each centre (index into `points`), the first `k` points closer
    than `radius`, padded with the first of them."""
    r2 = np.float32(radius) * np.float32(radius)
    x, y, z = (points[:, i].astype(np.float32) for i in range(3))
    out = np.empty((len(centres), k), dtype=np.int64)
    for s, c in enumerate(centres):
        dx = x - x[c]
        dy = y - y[c]
        dz = z - z[c]
        d = dx * dx + dy * dy
        d = d + dz * dz
        near = np.flatnonzero(d < r2)[:k]
        out[s, : len(near)] = near
        out[s, len(near) :] = near[0]
    return out


def group(points: np.ndarray, spec: dict) -> dict:
    """The encoder's index inputs for one cloud (already centred, float32)."""
    c1 = farthest_points(points, spec["centroids1"])
    i1 = ball_query(points, c1, spec["radius1"], spec["neighbours1"])
    p1 = points[c1]
    c2 = farthest_points(p1, spec["centroids2"])
    i2 = ball_query(p1, c2, spec["radius2"], spec["neighbours2"])
    return {"ctr1": c1, "idx1": i1, "ctr2": c2, "idx2": i2}
