"""Minimum-weight perfect matching of a sparse bipartite graph (equations x unknowns).

Successive shortest augmenting paths with dual potentials (the Hungarian method in its
sparse Dijkstra form; Kuhn 1955, Edmonds & Karp 1972; Jonker & Volgenant 1987 for the
potentials): each equation in turn is matched along a shortest path of reduced costs
``w(i, j) - u[i] - v[j] >= 0``, and the potentials are raised so that matched edges stay
tight. Exact for integer or float weights, O(n E log n), deterministic (ties broken by
the lower unknown index).

In pure Python on purpose: the causalisation of a compile needs only this, and loading
``scipy.sparse.csgraph`` for it costs more than the whole compile of a thesis netlist
(0.15-0.3 s per process). When the optimum is unique (every shipped netlist, checked by
tests/test_compile_matching.py) the result is the one any exact solver returns.
"""
from __future__ import annotations

import heapq
import math


def min_weight_full_matching(rows, cols, weights, n_rows: int, n_cols: int):
    """{row: col} of a minimum total weight matching that covers every row and column,
    or None when none exists (n_rows != n_cols, or the graph is structurally singular)."""
    if n_rows != n_cols:
        return None
    adj: list[list[tuple[int, float]]] = [[] for _ in range(n_rows)]
    for i, j, w in zip(rows, cols, weights):
        adj[i].append((j, float(w)))
    u, v = [0.0] * n_rows, [0.0] * n_cols
    row_of, col_of = [-1] * n_cols, [-1] * n_rows
    for s in range(n_rows):
        if not _augment(s, adj, u, v, row_of, col_of):
            return None
    return {i: col_of[i] for i in range(n_rows)}


def _augment(s, adj, u, v, row_of, col_of) -> bool:
    """Match row ``s`` along a shortest augmenting path; update the potentials."""
    dist: dict[int, float] = {}
    best = {j: w - u[s] - v[j] for j, w in adj[s]}
    pred = {j: s for j in best}
    heap = [(d, j) for j, d in best.items()]
    heapq.heapify(heap)
    sink, d_sink = -1, math.inf
    while heap:
        d, j = heapq.heappop(heap)
        if j in dist or d > best[j]:
            continue
        dist[j] = d
        i = row_of[j]
        if i < 0:
            sink, d_sink = j, d
            break
        for k, w in adj[i]:
            nd = d + w - u[i] - v[k]
            if k not in dist and nd < best.get(k, math.inf):
                best[k], pred[k] = nd, i
                heapq.heappush(heap, (nd, k))
    if sink < 0:
        return False
    u[s] += d_sink
    for j, d in dist.items():
        if j != sink:
            v[j] -= d_sink - d
            u[row_of[j]] += d_sink - d
    j = sink
    while True:
        i = pred[j]
        row_of[j], j_next = i, col_of[i]
        col_of[i] = j
        if i == s:
            return True
        j = j_next
