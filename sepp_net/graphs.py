"""The few graph algorithms a compile needs: connected sets, strongly connected components
(Tarjan 1972), the condensation's topological order (Kahn 1962).

Small and in pure Python on purpose: importing networkx cost about a quarter of a new
process's import + load + compile. The orders are those networkx gives for the same
insertion order (nodes in order, successors in the order their edges were added), so a
compile orders equations and tears as it did with networkx (tests/test_compile_graphs.py checks
both against networkx).

A directed graph is ``succ``: a list, for each node 0..n-1, of a dict of its successors
in insertion order (a dict as an ordered set).
"""
from __future__ import annotations


def connected_sets(nodes, edges) -> list[set]:
    """Connected components of an undirected graph, ordered by their first node in
    ``nodes`` order (nodes only named by an edge come after, in edge order)."""
    parent: dict = {}
    order: dict = {}
    for n in nodes:
        order.setdefault(n, len(order))
        parent.setdefault(n, n)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b in edges:
        for n in (a, b):
            order.setdefault(n, len(order))
            parent.setdefault(n, n)
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[rb] = ra
    groups: dict = {}
    for n in sorted(order, key=order.__getitem__):
        groups.setdefault(find(n), set()).add(n)
    return list(groups.values())


def strongly_connected(succ, nodes=None) -> list[set[int]]:
    """Strongly connected components of the graph induced on ``nodes`` (default: all),
    sinks first, in the order of an iterative Tarjan search from the nodes in order."""
    nodes = list(range(len(succ))) if nodes is None else list(nodes)
    inside = set(nodes)
    adj = {v: [w for w in succ[v] if w in inside] for v in nodes}
    preorder: dict[int, int] = {}
    lowlink: dict[int, int] = {}
    found: set[int] = set()
    stack: list[int] = []
    out: list[set[int]] = []
    nxt = {v: iter(adj[v]) for v in nodes}
    count = 0
    for source in nodes:
        if source in found:
            continue
        queue = [source]
        while queue:
            v = queue[-1]
            if v not in preorder:
                count += 1
                preorder[v] = count
            child = next((w for w in nxt[v] if w not in preorder), None)
            if child is not None:
                queue.append(child)
                continue
            low = preorder[v]
            for w in adj[v]:
                if w not in found:
                    low = min(low, lowlink[w] if preorder[w] > preorder[v] else preorder[w])
            lowlink[v] = low
            queue.pop()
            if low == preorder[v]:
                scc = {v}
                while stack and preorder[stack[-1]] > preorder[v]:
                    scc.add(stack.pop())
                found.update(scc)
                out.append(scc)
            else:
                stack.append(v)
    return out


def topological_order(succ, nodes=None) -> list[int]:
    """Nodes of an acyclic graph (induced on ``nodes``) in Kahn's order: generation by
    generation, each in the order its nodes were freed. ValueError on a cycle."""
    nodes = list(range(len(succ))) if nodes is None else list(nodes)
    inside = set(nodes)
    indeg = {v: 0 for v in nodes}
    for v in nodes:
        for w in succ[v]:
            if w in inside:
                indeg[w] += 1
    ready = [v for v in nodes if indeg[v] == 0]
    order: list[int] = []
    while ready:
        order.extend(ready)
        freed = []
        for v in ready:
            for w in succ[v]:
                if w in inside:
                    indeg[w] -= 1
                    if indeg[w] == 0:
                        freed.append(w)
        ready = freed
    if len(order) != len(nodes):
        raise ValueError("the graph has a cycle")
    return order


def condensation(succ) -> tuple[list[set[int]], list[dict[int, None]]]:
    """(members of each strongly connected component, the successors of each component):
    the acyclic graph of the components, numbered in :func:`strongly_connected` order."""
    comps = strongly_connected(succ)
    of = {v: c for c, members in enumerate(comps) for v in members}
    csucc: list[dict[int, None]] = [{} for _ in comps]
    for v in range(len(succ)):
        for w in succ[v]:
            if of[v] != of[w]:
                csucc[of[v]].setdefault(of[w], None)
    return comps, csucc
