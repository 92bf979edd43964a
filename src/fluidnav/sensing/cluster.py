"""Returns into objects: connected components of the sonar image.

A forward-looking sonar's returns come beam by beam. Two returns belong to the same object
when their beams are neighbours and they lie close in space: nearer than
``link_gap_m`` plus the spacing of the beams at their range (``1.5 r dtheta``), within three
beams across or two rows up or down (two missed detections between them do not split an
object). The components
of that graph are the clusters (union-find, linear in the number of returns). Clutter mostly
stays alone; nearby objects at different ranges split.

:func:`cluster_returns` also gives, per beam, the range of the nearest return: what hides what
is behind it.

Examples
--------
>>> pts = np.array([[10.0, 0.0], [10.0, 0.2], [30.0, 0.0]])
>>> beam = np.array([0, 1, 2])
>>> labels, n, _ = cluster_returns(pts, np.zeros(2), beam, np.zeros(3, np.int64), 5, 1,
...                                np.radians(1.0), np.radians(1.0), 1.0)
>>> labels.tolist(), n
([0, 0, 1], 2)
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..geometry import FloatArray

__all__ = ["cluster_returns"]


@njit(cache=True, nogil=True)
def _find(parent: np.ndarray, i: int) -> int:  # pragma: no cover - compiled
    root = i
    while parent[root] != root:
        root = parent[root]
    while parent[i] != root:  # path compression
        nxt = parent[i]
        parent[i] = root
        i = nxt
    return root


@njit(cache=True, nogil=True)
def _cluster(points: FloatArray, origin: FloatArray, ia: np.ndarray, ie: np.ndarray,
             n_az: int, n_el: int, az_step: float, el_step: float, link_gap: float,
             labels: np.ndarray, beam_min: FloatArray) -> int:  # pragma: no cover - compiled
    n, d = points.shape
    n_beams = n_az * n_el
    head = np.full(n_beams, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    rng = np.empty(n)
    for b in range(n_beams):
        beam_min[b] = math.inf
    for i in range(n):
        s = 0.0
        for c in range(d):
            s += (points[i, c] - origin[c]) ** 2
        rng[i] = math.sqrt(s)
        b = ie[i] * n_az + ia[i]
        nxt[i] = head[b]
        head[b] = i
        if rng[i] < beam_min[b]:
            beam_min[b] = rng[i]
    parent = np.arange(n)
    for i in range(n):
        for dj in range(-2, 3):
            el = ie[i] + dj
            if el < 0 or el >= n_el:
                continue
            for di in range(-3, 4):
                az = ia[i] + di
                if az < 0 or az >= n_az:
                    continue
                ang = math.sqrt((di * az_step) ** 2 + (dj * el_step) ** 2)
                j = head[el * n_az + az]
                while j >= 0:
                    if j > i:
                        link = link_gap + 1.5 * max(rng[i], rng[j]) * ang
                        s = 0.0
                        for c in range(d):
                            s += (points[i, c] - points[j, c]) ** 2
                        if s <= link * link:
                            ri, rj = _find(parent, i), _find(parent, j)
                            if ri != rj:
                                parent[max(ri, rj)] = min(ri, rj)
                    j = nxt[j]
    count = 0
    root_label = np.full(n, -1, dtype=np.int64)
    for i in range(n):
        r = _find(parent, i)
        if root_label[r] < 0:
            root_label[r] = count
            count += 1
        labels[i] = root_label[r]
    return count


def cluster_returns(points: FloatArray, origin: FloatArray, ia: np.ndarray, ie: np.ndarray,
                    n_az: int, n_el: int, az_step: float, el_step: float,
                    link_gap_m: float) -> tuple[np.ndarray, int, FloatArray]:
    """Cluster returns by beam adjacency and distance.

    Parameters
    ----------
    points : (n, D) m, the returns (any frame; ``origin`` in the same frame)
    origin : (D,) m, the sonar
    ia, ie : (n,) int, each return's beam across (0 .. n_az - 1) and row (0 .. n_el - 1)
    n_az, n_el : int, beams across and rows
    az_step, el_step : float, rad, their spacing
    link_gap_m : float, m, what two returns may be apart beyond the beams' spacing

    Returns
    -------
    labels : (n,) int, each return's cluster (0 .. count - 1, in order of first return)
    count : int
    beam_min : (n_az * n_el,) m, the nearest return's range in each beam (inf: none)
    """
    n = points.shape[0]
    labels = np.empty(n, dtype=np.int64)
    beam_min = np.empty(n_az * n_el)
    count = _cluster(np.ascontiguousarray(points, dtype=np.float64),
                     np.ascontiguousarray(origin, dtype=np.float64),
                     np.ascontiguousarray(ia, dtype=np.int64),
                     np.ascontiguousarray(ie, dtype=np.int64), int(n_az), int(n_el),
                     float(az_step), float(el_step), float(link_gap_m), labels, beam_min)
    return labels, int(count), beam_min
