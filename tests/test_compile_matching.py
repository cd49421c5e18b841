"""sepp_net.matching: the minimum-weight perfect matching of the causalisation.

Checked against scipy.sparse.csgraph.min_weight_full_bipartite_matching (LAPJVsp) as the
reference: the same optimal total weight on random sparse graphs (weights 1/10 as the
compiler gives them, and random floats), None exactly where no perfect matching exists,
and the very same matching on every shipped netlist (whose optimum is unique)."""
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import min_weight_full_bipartite_matching

import sepp_net
from sepp_net import compiler
from sepp_net.matching import min_weight_full_matching

NETLISTS = sorted((Path(__file__).resolve().parents[1] / "netlists").glob("*.yaml"))


def scipy_matching(rows, cols, weights, n):
    try:
        _, col = min_weight_full_bipartite_matching(
            csr_matrix((weights, (rows, cols)), shape=(n, n)))
    except ValueError:
        return None
    return {i: int(col[i]) for i in range(n)}


def total(match, rows, cols, weights):
    w = {(i, j): x for i, j, x in zip(rows, cols, weights)}
    return sum(w[i, j] for i, j in match.items())


@pytest.mark.parametrize("seed", range(6))
def test_optimal_weight_like_scipy_on_random_graphs(seed):
    """Sum of matched weights equal to scipy's optimum (to 1e-12), or both find none."""
    rng = np.random.default_rng(seed)
    for trial in range(40):
        n = int(rng.integers(1, 30))
        edges = {(i, int(rng.integers(n))) for i in range(n)}
        edges |= {(int(rng.integers(n)), int(rng.integers(n))) for _ in range(2 * n)}
        if trial % 2:
            edges |= {(i, int(j)) for i, j in enumerate(rng.permutation(n))}
        rows, cols = zip(*sorted(edges))
        weights = (rng.choice([1.0, 10.0], len(rows)) if trial % 3
                   else rng.random(len(rows))).tolist()
        ours = min_weight_full_matching(rows, cols, weights, n, n)
        ref = scipy_matching(rows, cols, weights, n)
        assert (ours is None) == (ref is None)
        if ref is not None:
            assert sorted(ours.values()) == list(range(n))
            assert set(ours.items()) <= set(zip(rows, cols))
            assert total(ours, rows, cols, weights) == pytest.approx(
                total(ref, rows, cols, weights), rel=1e-12)


def test_no_perfect_matching():
    """Two equations that both use only unknown 0: no perfect matching; nor when not square."""
    assert min_weight_full_matching([0, 1], [0, 0], [1, 1], 2, 2) is None
    assert min_weight_full_matching([0], [0], [1], 1, 2) is None


def test_same_matching_as_scipy_on_every_shipped_netlist(monkeypatch):
    """The compiler's matching is a minimum-weight full matching like scipy's, for each
    netlist: the same total weight everywhere, and the same assignment, equation by
    equation, wherever the optimum is unique (the thesis netlists; the event circuits
    have ties between equal-weight assignments, and either is a valid causalisation)."""
    seen = {}

    def both(edges, n_eq, n_var):
        ours = min_weight_full_matching(*edges, n_eq, n_var)
        theirs = scipy_matching(*edges, n_eq)
        seen[current] = (ours == theirs, total(ours, *edges), total(theirs, *edges))
        return ours
    monkeypatch.setattr(compiler, "_full_matching", both)
    for path in NETLISTS:
        current = path.name
        sepp_net.compile(sepp_net.load(path))
    assert len(seen) == len(NETLISTS)
    assert all(ours == theirs for _, ours, theirs in seen.values()), seen
    ties = {"reciprocating_cylinder.yaml", "sequence_two_cylinders.yaml"}
    assert all(same for name, (same, _, _) in seen.items() if name not in ties), seen
