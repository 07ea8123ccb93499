"""Neighbour pairs by grid hashing, connected components and graph distances, in numpy."""

import numpy as np

# Half of the 3 x 3 cell stencil: each unordered cell pair is visited once.
_HALF_STENCIL = ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1))


def neighbour_pairs(points, radius):
    """All pairs (i, j), i != j, once each, with |x_i - x_j| < radius: arrays i, j."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    if n < 2:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    cell = np.floor((points - points.min(axis=0)) / radius).astype(np.int64)
    width = int(cell[:, 1].max()) + 3  # room for the y offsets -1..+1 without wrapping
    key = cell[:, 0] * width + (cell[:, 1] + 1)
    order = np.argsort(key, kind="stable")
    cells, start, count = np.unique(key[order], return_index=True, return_counts=True)
    pieces_i, pieces_j = [], []
    for dx, dy in _HALF_STENCIL:
        want = key + dx * width + dy
        slot = np.clip(np.searchsorted(cells, want), 0, len(cells) - 1)
        has = cells[slot] == want
        owners = np.flatnonzero(has)
        counts = count[slot[has]]
        i = np.repeat(owners, counts)
        first = np.repeat(start[slot[has]], counts)
        within = np.arange(len(i)) - np.repeat(np.cumsum(counts) - counts, counts)
        j = order[first + within]
        keep = np.sum((points[i] - points[j]) ** 2, axis=1) < radius * radius
        if (dx, dy) == (0, 0):
            keep &= i < j
        pieces_i.append(i[keep])
        pieces_j.append(j[keep])
    return np.concatenate(pieces_i), np.concatenate(pieces_j)


def components(n, i, j):
    """Component label of each of n nodes given the edges (i, j): the smallest node index
    of its component (hook roots to the smaller root, then pointer jumping)."""
    labels = np.arange(n)
    while True:
        li, lj = labels[i], labels[j]
        low = np.minimum(li, lj)
        hooked = labels.copy()
        np.minimum.at(hooked, li, low)
        np.minimum.at(hooked, lj, low)
        while True:
            jumped = hooked[hooked]
            if np.array_equal(jumped, hooked):
                break
            hooked = jumped
        if np.array_equal(hooked, labels):
            return labels
        labels = hooked


def distances(start, i, j, weight):
    """Shortest-path distance of every node from the sources (start[k] finite) along the
    edges (i, j) with lengths `weight` (Bellman-Ford, vectorised)."""
    dist = np.array(start, dtype=float)
    while True:
        before = dist.copy()
        np.minimum.at(dist, j, dist[i] + weight)
        np.minimum.at(dist, i, dist[j] + weight)
        if np.array_equal(dist, before):
            return dist


def nearest_source(dist, source, i, j, weight):
    """Label of the nearest source of every node along the shortest paths of `distances`:
    source[k] >= 0 labels the sources, -1 elsewhere; -1 where no source is reachable. Each
    node follows a tight edge (dist[a] + w = dist[b], w > 0) back to a node closer to a
    source, so the predecessor chains end at sources."""
    n = len(dist)
    a = np.concatenate([i, j])
    b = np.concatenate([j, i])
    w = np.concatenate([weight, weight])
    tight = (w > 0) & np.isfinite(dist[a]) & (np.abs(dist[a] + w - dist[b]) <= 1e-9 * (1.0 + dist[b]))
    tight &= source[b] < 0
    pred = np.arange(n)
    pred[b[tight]] = a[tight]
    while True:
        nxt = pred[pred]
        if np.array_equal(nxt, pred):
            break
        pred = nxt
    label = source[pred]
    label[~np.isfinite(dist)] = -1
    return label
