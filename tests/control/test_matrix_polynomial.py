"""``netsus.control.matrix_polynomial``: the fit against numpy's polynomial evaluation, and the positivity check on
an interval against closed forms and a dense brute-force grid."""
from __future__ import annotations

import numpy as np
import pytest

from netsus.control import matrix_polynomial as mp


def random_poly(rng, m, d):
    cs = [rng.standard_normal((m, m)) for _ in range(d + 1)]
    return [0.5 * (c + c.T) for c in cs]


def test_fit_recovers_the_coefficients_and_evaluate_is_polyval():
    rng = np.random.default_rng(0)
    C = random_poly(rng, 4, 6)
    nodes = mp.chebyshev_nodes(7)
    assert nodes[0] == -1.0 and nodes[-1] == 1.0 and np.all(np.diff(nodes) > 0)
    values = [sum(c * x ** j for j, c in enumerate(C)) for x in nodes]
    fitted = mp.fit(values, nodes)
    for a, b in zip(fitted, C):
        assert np.allclose(a, b, atol=1e-10)
    for x in (-0.7, 0.1, 0.93):
        direct = np.array([[np.polyval([c[i, j] for c in reversed(C)], x) for j in range(4)] for i in range(4)])
        assert np.allclose(mp.evaluate(C, x), direct, atol=1e-12)


def test_a_narrow_dip_between_grid_points_is_found_by_the_pencil():
    # m(s) = (s - c)^2 - w^2 < 0 on (c - w, c + w), which lies between two points of the 201-point grid
    c, w = 0.5037, 1e-3
    C = [np.diag([c * c - w * w, 2.0]), np.diag([-2.0 * c, 0.0]), np.diag([1.0, 0.0])]
    s_grid = np.linspace(-1, 1, 201)
    assert min(np.linalg.eigvalsh(mp.evaluate(C, s))[0] for s in s_grid) > 0      # the grid alone misses it
    ok, s_worst, lam = mp.positive_on_interval(C)
    assert not ok and abs(s_worst - c) <= w + 1e-6 and lam < 1e-9            # a root: where it crosses 0


def test_two_by_two_closed_form():
    # [[1, s], [s, a]] is positive definite iff a > s^2
    for a, expected in ((1.2, True), (0.81, False), (0.99, False)):
        C = [np.diag([1.0, a]), np.array([[0.0, 1.0], [1.0, 0.0]])]
        assert mp.positive_on_interval(C)[0] is expected
    shifted = [np.diag([1.0, 0.3]), np.array([[0.0, 0.5], [0.5, 0.0]]), np.diag([0.0, 0.2])]   # a(s) = 0.3 + 0.2 s^2
    assert mp.positive_on_interval(shifted)[0] is True                # 0.3 + 0.2 s^2 > s^2 / 4 on [-1, 1]


def test_verdicts_agree_with_a_dense_grid_on_random_polynomials():
    rng = np.random.default_rng(1)
    s_dense = np.linspace(-1, 1, 4001)
    agree = 0
    for trial in range(40):
        C = random_poly(rng, 3, 4)
        C[0] = C[0] + (1.5 + 0.1 * trial) * np.eye(3)               # some positive, some not
        ok, _s, _lam = mp.positive_on_interval(C)
        lam_dense = min(np.linalg.eigvalsh(mp.evaluate(C, s))[0] for s in s_dense)
        if abs(lam_dense) > 1e-6:                                     # skip touching cases the grid cannot call
            assert ok == bool(lam_dense > 0), (trial, lam_dense)
            agree += 1
    assert agree >= 30


def test_bad_degree_zero_and_constant():
    assert mp.positive_on_interval([np.eye(2)])[0] is True
    assert mp.positive_on_interval([-np.eye(2)])[0] is False
    assert mp.chebyshev_nodes(1).tolist() == [0.0]


@pytest.mark.parametrize("count", [3, 5, 7])
def test_chebyshev_nodes_are_symmetric(count):
    x = mp.chebyshev_nodes(count)
    assert np.allclose(x, -x[::-1], atol=1e-15)
