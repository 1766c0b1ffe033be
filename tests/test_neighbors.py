import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quanta.neighbors import CellGrid


def brute_pairs(x, r, box, periodic):
    L = np.array([box[0][1] - box[0][0], box[1][1] - box[1][0]])
    out = set()
    for i in range(len(x)):
        d = x[i + 1:] - x[i]
        for ax in range(2):
            if periodic[ax]:
                d[:, ax] -= L[ax] * np.round(d[:, ax] / L[ax])
        close = np.nonzero(np.hypot(d[:, 0], d[:, 1]) < r)[0]
        out |= {(i, i + 1 + j) for j in close}
    return out


@settings(max_examples=40, deadline=None)
@given(n=st.integers(0, 120), r=st.floats(0.05, 0.45), px=st.booleans(), py=st.booleans(),
       seed=st.integers(0, 2**31), lx=st.floats(1.0, 3.0))
def test_cell_list_matches_brute_force(n, r, px, py, seed, lx):
    box = [[-0.5, -0.5 + lx], [0.0, 1.0]]
    if (px and lx < 2 * r) or (py and 1.0 < 2 * r):
        return
    rng = np.random.default_rng(seed)
    x = np.column_stack([rng.uniform(box[0][0], box[0][1], n), rng.uniform(0.0, 1.0, n)])
    grid = CellGrid(box, r, (px, py))
    got = {tuple(p) for p in grid.pairs(x)}
    assert got == brute_pairs(x, r, box, (px, py))


def test_order_is_a_permutation_sorted_by_cell():
    rng = np.random.default_rng(1)
    x = rng.uniform(0, 1, (500, 2))
    grid = CellGrid([[0, 1], [0, 1]], 0.1)
    order = grid.bin(x)
    assert sorted(order) == list(range(500))
    cs = grid.cell_start
    assert cs[0] == 0 and cs[-1] == 500 and np.all(np.diff(cs) >= 0)
    cells = (np.floor(x[order, 1] / grid.cell[1]) * grid.n[0] + np.floor(x[order, 0] / grid.cell[0])).astype(int)
    assert np.all(np.diff(cells) >= 0)


def test_periodic_too_short_is_refused():
    import pytest

    with pytest.raises(ValueError, match="shorter than twice"):
        CellGrid([[0, 0.1], [0, 1]], 0.06, (True, False))


@pytest.mark.parametrize("parallel", [False, True])
def test_take_rows_is_a_gather_either_way(parallel, monkeypatch):
    import quanta.neighbors as nb

    monkeypatch.setattr(nb, "PARALLEL_TAKE_ROWS", 0 if parallel else 10**9)
    rng = np.random.default_rng(3)
    order = rng.permutation(50)[:40]
    for src in (rng.random(50), rng.random((50, 2)), rng.integers(0, 9, 50).astype(np.int8)):
        dst = np.empty((40,) + src.shape[1:], src.dtype)
        nb.take_rows(src, order, dst)
        assert np.array_equal(dst, src[order])
