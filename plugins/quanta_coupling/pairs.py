"""Pairs (fluid particle, disc) within reach, for the coupling laws."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def pairs_within(xa: np.ndarray, xb: np.ndarray, reach_b: np.ndarray):
    """Pairs (i of a, j of b) with |xa_i - xb_j| < reach_b[j]: ``(i, j, d (k, 2) = xa_i - xb_j, r (k,))``.

    A k-d tree on the discs (usually the fewer), queried once with the largest reach."""
    empty = np.zeros(0, np.int64)
    if xa.shape[0] == 0 or xb.shape[0] == 0:
        return empty, empty, np.zeros((0, 2)), np.zeros(0)
    tb = cKDTree(xb)
    lists = tb.query_ball_point(xa, float(reach_b.max()))
    counts = np.fromiter((len(x) for x in lists), np.int64, len(lists))
    i = np.repeat(np.arange(xa.shape[0]), counts)
    j = np.fromiter((k for x in lists for k in x), np.int64, int(counts.sum()))
    d = xa[i] - xb[j]
    r = np.hypot(d[:, 0], d[:, 1])
    keep = r < reach_b[j]
    return i[keep], j[keep], d[keep], r[keep]
