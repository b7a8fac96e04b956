"""The random-delay limit (netsus.bound.ages): age laws, the averaged separation formula, a brute force."""
import math

import numpy as np
import pytest

from netsus.bound import bound, load_problem
from netsus.bound.ages import age_estimator, age_pmf, uniform_delay_cdf
from netsus.bound.dual import maximise_dual
from netsus.bound.lqg import lqr_gain, measurement_matrices, sample_kalman, separation_mean_squares
from netsus.bound.model import OUTPUTS, augmented_model, discretise

T = 1 / 400


@pytest.fixture(scope="module")
def setup():
    m = augmented_model()
    pm = m.passive_ms
    tick = discretise(m, T)
    w = np.array([0.0, 1 / pm["wk"], 0.8 / pm["travel"], 0.3 / pm["tyre"], 1e-10, 0.0])   # over OUTPUTS
    return m, pm, tick, w


def _arrivals(rng, runs, samples, N, cdf):
    """Usable-from ticks lN + d_l (d_l drawn from ``cdf``) and the in-order delivery ticks."""
    d = np.searchsorted(cdf, rng.random((runs, samples)), side="right")
    arr = np.arange(samples) * N + d
    return arr, np.maximum.accumulate(arr, axis=1)


def _newest(times, ticks):
    """Per run and tick, the largest sample index whose time is <= the tick (-1: none)."""
    runs, samples = times.shape
    best = np.full((runs, ticks), -1)
    ok = times < ticks
    r, l = np.nonzero(ok)
    np.maximum.at(best, (r, times[ok]), l)
    return np.maximum.accumulate(best, axis=1)


def test_uniform_delay_cdf_against_sampled_delays():
    rng = np.random.default_rng(0)
    tau = rng.uniform(0.01, 0.05, 200_000)
    d = np.ceil(tau / T - 1e-9).astype(int)
    F = uniform_delay_cdf(T, 0.01, 0.05)
    assert F.size == 21 and F[-1] == 1.0
    emp = np.array([(d <= j).mean() for j in range(21)])
    np.testing.assert_allclose(F, emp, atol=4e-3)
    np.testing.assert_array_equal(uniform_delay_cdf(T, 0.01, 0.01), (np.arange(5) >= 4).astype(float))
    with pytest.raises(ValueError, match="delay_min <= delay_max"):
        uniform_delay_cdf(T, 0.02, 0.01)


@pytest.mark.parametrize("pattern", ["newest", "fifo"])
def test_age_law_against_simulated_arrivals(pattern):
    # ages of the newest usable sample in a simulated i.i.d.-delay channel, counted per phase
    N, cdf = 8, uniform_delay_cdf(T, 0.01, 0.05)
    rng = np.random.default_rng(1)
    samples = 4000
    arr, fifo = _arrivals(rng, 16, samples, N, cdf)
    ticks = samples * N
    lstar = _newest(arr if pattern == "newest" else fifo, ticks)
    k = np.arange(ticks)
    keep = k >= 40 * N
    age = (k[None, :] - lstar * N)[:, keep]
    phase = np.broadcast_to(k[keep] % N, age.shape)
    pi = age_pmf(N, cdf, pattern)
    assert pi.shape == (N, 28) and np.allclose(pi.sum(axis=1), 1.0)
    for p in range(N):
        a = age[phase == p]
        emp = np.bincount(a, minlength=pi.shape[1])[:pi.shape[1]] / a.size
        assert a.max() < pi.shape[1]
        np.testing.assert_allclose(pi[p], emp, atol=6e-3)


def test_in_order_delivery_is_never_fresher():
    cdf = uniform_delay_cdf(T, 0.01, 0.05)
    cn, cf = (np.cumsum(age_pmf(8, cdf, p), axis=1) for p in ("newest", "fifo"))
    assert np.all(cn >= cf - 1e-12)      # P(age <= a) is larger with every older sample given


@pytest.mark.parametrize("N,d", [(8, 4), (8, 20), (2, 3), (1, 0)])
def test_constant_delay_as_an_age_law_equals_the_delayed_filter(setup, N, d):
    # a step CDF makes the age deterministic per phase: the averaged formula must give the
    # constant-delay separation formula of sample_kalman (a different construction)
    m, pm, tick, w = setup
    cdf = (np.arange(d + 1) >= d).astype(float)
    L = lqr_gain(tick, w)
    for pattern in ("newest", "fifo"):
        est = age_estimator(tick, N, age_pmf(N, cdf, pattern), 1e-6, pattern=pattern)
        ref = sample_kalman(tick, N, d, 1e-6)
        np.testing.assert_allclose(separation_mean_squares(tick, est, L),
                                   separation_mean_squares(tick, ref, L), rtol=1e-7)


def _monte_carlo(tick, N, cdf, L, pattern, runs, samples, seed):
    """Brute force: the tick model with noise, i.i.d. delays, the sample-rate Kalman filter and
    u = -L E[x | newest usable sample and all older ones]; mean squares of OUTPUTS per run."""
    rng = np.random.default_rng(seed)
    Phi, Gam, Qd = tick.Phi, tick.Gamma, tick.Qd
    n = Phi.shape[0]
    Cy, Dy = measurement_matrices(tick)
    ref = sample_kalman(tick, N, 0, 1e-6)
    K, R = ref.K, float(ref.R[0, 0])
    arr, _ = _arrivals(rng, runs, samples, N, cdf)
    arr[:, 0] = 0                                # sample 0 at once, so that some sample is always held
    fifo = np.maximum.accumulate(arr, axis=1)
    ticks = samples * N
    lstar = _newest(arr if pattern == "newest" else fifo, ticks)
    B = (cdf.size + N) // N + 2
    ev, V = np.linalg.eigh(Qd)                   # Qd is only semidefinite (one road input)
    chol = V * np.sqrt(np.clip(ev, 0.0, None))
    x = np.zeros((n, runs))
    prior = np.zeros((n, runs))
    preds = np.zeros((B, n, runs))
    u_prev = np.zeros((1, runs))
    burn = 400 * N
    acc = np.zeros((len(OUTPUTS), runs))
    cols = np.arange(runs)
    for k in range(ticks):
        if k % N == 0:
            y = Cy @ x + Dy @ u_prev + math.sqrt(R) * rng.standard_normal((1, runs))
            xs = prior + K @ (y - Cy @ prior - Dy @ u_prev)
            prior = xs
            preds[(k // N) % B] = xs
        xhat = preds[lstar[:, k] % B, :, cols].T
        u = -L @ xhat
        if k >= burn:
            xi = np.vstack([x, u])
            acc += np.einsum("kij,ir,jr->kr", tick.M, xi, xi)
        x = Phi @ x + Gam @ u + chol @ rng.standard_normal((n, runs))
        preds = Phi @ preds + Gam @ u
        prior = Phi @ prior + Gam @ u
        u_prev = u
    return acc / ((ticks - burn) * tick.T) + tick.noise_int[:, None] / tick.T


@pytest.mark.parametrize("pattern", ["newest", "fifo"])
def test_monte_carlo_of_the_time_stamped_filter_agrees(setup, pattern):
    # the averaged covariance formula against a brute-force run of the controller it describes,
    # on the paper network's random delay (h 20 ms, tau uniform on [10, 50] ms); the RMS force the
    # constant 10 ms and 50 ms formulas give is far outside the Monte-Carlo interval
    m, pm, tick, w = setup
    N, cdf = 8, uniform_delay_cdf(T, 0.01, 0.05)
    est = age_estimator(tick, N, age_pmf(N, cdf, pattern), 1e-6, pattern=pattern)
    L = lqr_gain(tick, w)
    ms = separation_mean_squares(tick, est, L)
    mc = _monte_carlo(tick, N, cdf, L, pattern, runs=96, samples=1400, seed=7)
    cost_mc = w @ mc
    se = cost_mc.std(ddof=1) / math.sqrt(mc.shape[1])
    assert abs(cost_mc.mean() - w @ ms) < 4 * se + 0.01 * (w @ ms)
    for key in ("wk", "travel"):
        i = OUTPUTS.index(key)
        se_i = mc[i].std(ddof=1) / math.sqrt(mc.shape[1])
        assert abs(mc[i].mean() - ms[i]) < 4 * se_i + 0.01 * ms[i], key
    i = OUTPUTS.index("force")         # what a constant 10 or 50 ms delay would give instead
    se_f = mc[i].std(ddof=1) / math.sqrt(mc.shape[1])
    for d in (4, 20):
        const = separation_mean_squares(tick, sample_kalman(tick, N, d, 1e-6), L)[i]
        assert abs(mc[i].mean() - const) > 20 * se_f


@pytest.fixture(scope="module")
def paper_bound():
    return bound(load_problem("examples/bound/paper_network.toml"), objectives=("wk",))


def test_random_delay_limit_lies_between_the_constant_ends(paper_bound):
    r = paper_bound
    rd = r.random_delay
    b, a = rd["improvement_pct"]["wk"], rd["achievable"]["improvement_pct"]["wk"]
    assert r.improvement_pct["wk"] > b >= a > r.achievable["improvement_pct"]["wk"]
    assert rd["delay_law"]["kind"] == "uniform"
    assert 0.0 < rd["mean_age_s"]["bound"] <= rd["mean_age_s"]["achievable"]
    rec = rd["dual"]["wk"]["achievable"]
    assert all(v < 1e-4 for v in rec["budget_violation_pct"].values())
    assert rec["primal_attained"] >= rd["dual"]["wk"]["bound"]["dual_bound"]
    assert "random delay" in r.summary()


def test_guarantee_lies_below_the_random_delay_figure_and_the_constant_delay_ceiling(paper_bound):
    """The time-stamped receiver's worst case over every FIFO pattern (netsus.control.separation) is a
    figure one causal controller reaches at every constant delay, so it cannot beat the LQG optimum at the
    maximum delay (the ``achievable`` ceiling, a separate dual optimisation), nor its own figure for
    uniform delays."""
    r = paper_bound
    g = r.random_delay["guaranteed"]
    assert g["proven"] and "every FIFO delivery pattern" in g["claim"]
    ceiling = r.achievable["improvement_pct"]["wk"]
    assert 0.0 < g["improvement_pct"]["wk"] <= ceiling < r.random_delay["achievable"]["improvement_pct"]["wk"]
    assert g["travel_ratio"] >= 1.0 - 1e-6 and g["tyre_ratio"] >= 1.0 - 1e-6     # the budgets hold on average
    assert problem_delays(r)[0] <= g["worst_delay_s"]["wk"] <= problem_delays(r)[1]
    assert "guarantees Wk" in r.summary()


def problem_delays(r):
    return r.settings["delay_min_used"], r.settings["delay_max_used"]


def test_random_delay_dual_is_a_bound_for_the_fifo_controller(setup):
    # weak duality across the two patterns: the achievable controller's cost is never below the bound
    m, pm, tick, w = setup
    N, cdf = 8, uniform_delay_cdf(T, 0.01, 0.05)
    budgets = {"travel": pm["travel"], "tyre": pm["tyre"], "force": 1e4 ** 2}
    sols = {p: maximise_dual(tick, age_estimator(tick, N, age_pmf(N, cdf, p), pattern=p), "wk", pm["wk"], budgets)
            for p in ("newest", "fifo")}
    assert sols["fifo"].primal >= sols["newest"].dual - 1e-9
    assert sols["fifo"].dual >= sols["newest"].dual - 1e-9


def test_constant_delay_has_no_random_delay_result():
    p = load_problem("examples/bound/paper_network.toml").with_network(0.02, 0.01)
    assert bound(p, objectives=("wk",)).random_delay is None
