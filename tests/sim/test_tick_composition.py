"""The kernel steps the quarter car once per tick with composed matrices and fills the sub-steps
afterwards: both against the plain sub-step recursion x <- Phi x + Gu u_f + Gw w_i (numpy)."""
import numpy as np
import pytest

from netsus.sim.kernel import compose_tick, fill_substeps


def _recursion(Phi, Gu, Gw, x0, UF, w, S):
    X = [x0]
    x = x0.copy()
    for i, wi in enumerate(w):
        x = Phi @ x + Gu * UF[i // S] + Gw * wi
        X.append(x)
    return np.array(X)


@pytest.mark.parametrize("S", [1, 3, 4])
@pytest.mark.parametrize("compiled", [True, False])
def test_tick_states_and_fill_match_the_substep_recursion(S, compiled):
    rng = np.random.default_rng(7)
    Phi = 0.9 * np.eye(4) + 0.02 * rng.standard_normal((4, 4))
    Gu, Gw = rng.standard_normal(4), rng.standard_normal(4)
    n_ticks = 50
    UF, w = rng.standard_normal(n_ticks), rng.standard_normal(n_ticks * S)
    X_ref = _recursion(Phi, Gu, Gw, rng.standard_normal(4), UF, w, S)
    PhiT, GuT, GwT = compose_tick(Phi, Gu, Gw, S)
    Xt = [X_ref[0]]
    for n in range(n_ticks):
        Xt.append(PhiT @ Xt[-1] + GuT * UF[n] + GwT @ w[n * S:(n + 1) * S])
    Xt = np.array(Xt)
    np.testing.assert_allclose(Xt, X_ref[::S], rtol=0, atol=1e-12 * np.abs(X_ref).max())
    c, du, dw = rng.standard_normal(4), 0.3, -1.7
    X, Y = fill_substeps(Xt, UF, w, Phi, Gu, Gw, rows=((c, du, dw), (c, du, dw, 1234.5)), compiled=compiled)
    np.testing.assert_allclose(X, X_ref, rtol=0, atol=1e-12 * np.abs(X_ref).max())
    uf_grid = np.append(np.repeat(UF, S), UF[-1])
    w_grid = np.append(w, w[-1])
    np.testing.assert_allclose(Y[:, 0], X_ref @ c + du * uf_grid + dw * w_grid, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(Y[:, 1], Y[:, 0] + 1234.5)     # the constant is added last


def test_fill_rejects_other_state_sizes():
    with pytest.raises(ValueError, match="4-state"):
        fill_substeps(np.zeros((3, 5)), np.zeros(2), np.zeros(2), np.eye(5), np.zeros(5), np.zeros(5))


def test_held_signals_on_the_grid_are_the_tick_values_repeated():
    from netsus.road import SineRoad
    from netsus.sim import simulate
    from netsus.control.examples import demo_skyhook
    from netsus.vehicle import quarter_car

    r = simulate(quarter_car(), SineRoad(0.01, 1.3), 1.0, controller=demo_skyhook(), substeps=3)
    for grid, tick in ((r.control, r.tick_control), (r.force, r.tick_force), (r.held_measurement, r.tick_held),
                       (r.effectiveness, r.tick_effectiveness)):
        assert grid.shape == r.t.shape
        np.testing.assert_array_equal(grid, np.append(np.repeat(tick, 3), tick[-1]))
