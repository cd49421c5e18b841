"""sepp_net.graphs against networkx (the reference implementation the compiler used):
the same components in the same order, so a compile orders equations and tears exactly as
before. Closed forms: a 3-cycle is one component; a chain a->b->c sorts as a, b, c."""
import networkx as nx
import numpy as np
import pytest

from sepp_net.graphs import (condensation, connected_sets, strongly_connected,
                             topological_order)


def random_digraph(rng, n):
    succ = [{} for _ in range(n)]
    g = nx.DiGraph()
    g.add_nodes_from(range(n))
    for _ in range(int(rng.integers(0, 3 * n + 1))):
        a, b = int(rng.integers(n)), int(rng.integers(n))
        if a != b:
            succ[a].setdefault(b, None)
            g.add_edge(a, b)
    return succ, g


def test_closed_forms():
    assert strongly_connected([{1: None}, {2: None}, {0: None}]) == [{0, 1, 2}]
    assert topological_order([{1: None}, {2: None}, {}]) == [0, 1, 2]
    with pytest.raises(ValueError):
        topological_order([{1: None}, {0: None}])
    assert connected_sets(["a", "b", "c", "d"], [("c", "a")]) == [{"a", "c"}, {"b"}, {"d"}]


@pytest.mark.parametrize("seed", range(5))
def test_same_order_as_networkx(seed):
    """SCCs in networkx's order; the condensation's topological order as
    nx.topological_sort(nx.condensation(G)) gives it; connected sets as
    nx.connected_components on the same insertion order."""
    rng = np.random.default_rng(seed)
    for _ in range(40):
        n = int(rng.integers(1, 40))
        succ, g = random_digraph(rng, n)
        assert strongly_connected(succ) == list(nx.strongly_connected_components(g))
        comps, csucc = condensation(succ)
        cond = nx.condensation(g)
        assert comps == [cond.nodes[c]["members"] for c in cond.nodes]
        assert topological_order(csucc) == list(nx.topological_sort(cond))
        edges = [(int(rng.integers(n)), int(rng.integers(n))) for _ in range(n)]
        ug = nx.Graph()
        ug.add_nodes_from(range(n))
        ug.add_edges_from(edges)
        assert connected_sets(range(n), edges) == list(nx.connected_components(ug))
