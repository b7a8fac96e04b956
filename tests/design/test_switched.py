"""Switched tick-rate certificate: the model against the lifted map and the simulator; the certificate
against the exact passive gain, the lifted check and simulation."""
import math

import numpy as np
import pytest

from netsus.control import ControllerMatrices, DOFController
from netsus.control.examples import demo_skyhook
from netsus.design import NetworkSpec, paper_problem
from netsus.design import switched as sw
from netsus.design.closed_loop import lifted_spectral_radius
from netsus.design.norms import hinf_norm

FAST = NetworkSpec(0.005, 0.0025, 0.002, 0.010)


def sky(c, a=2 * np.pi * 0.5):
    return DOFController((ControllerMatrices(A=np.array([[-a]]), B=np.array([[1.0]]), C=np.array([[-c]])),),
                         (1.0,), name=f"sky {c:g}")


@pytest.fixture(scope="module")
def fast():
    return paper_problem().replace(network=FAST)


def test_constant_delay_period_map_equals_lifted_monodromy():
    p = paper_problem()
    m = demo_skyhook(800.0).at(1.0)
    mdl = sw.switched_model(p, m)
    for d in (4, 11, 20):
        for rho in (0.2, 1.0):
            slots = sw.constant_delay_modes(mdl, d, 3 * mdl.N)
            M = np.eye(mdl.n)
            for n in range(2 * mdl.N, 3 * mdl.N):         # a period in steady state
                A, _ = mdl.mode_matrices(n % mdl.N, int(slots[n]), rho)
                M = A @ M
            r = max(abs(np.linalg.eigvals(M)))
            assert r == pytest.approx(lifted_spectral_radius(p.plant_matrices(), m, rho, 0.0025, 8, d), rel=1e-9)


def test_model_reproduces_the_simulator(fast):
    """Periodic transmission, constant delay 7.5 ms: the switched model driven by the simulator's road
    velocity gives the simulator's states at every tick and its output energy (z = [zs''; x1])."""
    from netsus.network import ConstantDelay, Network, PeriodicTrigger
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    ctrl = sky(400.0)
    res = simulate(fast.plant, ISO8608Road(road_class="B", speed=20.0, duration=2.0, seed=2), 2.0, controller=ctrl,
                   network=Network(sample_period=0.005, delay=ConstantDelay(0.0075), seed=0),
                   trigger=PeriodicTrigger(), fault=0.7)
    mdl = sw.switched_model(fast, ctrl.at(1.0), substeps=4)
    n_t = (len(res.t) - 1) // 4
    w = res.w[:-1].reshape(n_t, 4)
    slots = sw.constant_delay_modes(mdl, 3, n_t)
    X, E = sw.run_modes(mdl, slots, np.full(n_t, 0.7), w)
    assert np.allclose(X[:, :4], res.x[::4][: n_t + 1], rtol=1e-6, atol=1e-9 * np.max(np.abs(res.x)))
    assert np.allclose(X[1:, 5], res.force[:-1:4][:n_t], rtol=1e-6, atol=1e-9)   # uf_prev = rho u
    # energy: the exact per-tick integral against a fine Riemann sum of the simulator's output
    z2 = res.sprung_acceleration ** 2 + res.x[:, 0] ** 2
    riemann = np.sum(0.5 * (z2[:-1] + z2[1:])) * (res.t[1] - res.t[0])
    assert np.sum(E) == pytest.approx(riemann, rel=0.02)


def test_passive_gamma_is_the_exact_sampled_level(fast):
    cert = sw.certify_switched(fast, None)
    assert cert.certified, cert.message
    exact = sw.passive_sampled_gain(fast)
    q = fast.plant
    cont = hinf_norm(q.A, q.B1, q.C2)[0]
    assert cert.gamma >= exact * (1 - 1e-9)
    assert cert.gamma <= 1.01 * exact
    assert exact <= cont * (1 + 1e-6) and exact >= 0.999 * cont      # sampled input is a subset of L2


def test_never_certifies_a_lifted_unstable_controller(fast):
    bad = sky(-3.0e4)
    radius = max(lifted_spectral_radius(fast.plant_matrices(), bad.at(1.0), r, 0.0025, 2, d)
                 for r in (0.2, 1.0) for d in (1, 4))
    assert radius > 1.0
    assert not sw.certify_switched(fast, bad, g_max=1e3, substeps=2, try_direct=False).certified


def test_certified_skyhook_bounds_the_simulated_gain(fast):
    """Random delays in [2, 10] ms, drop-stale receiver, periodic transmission (M = 0: every sample is
    delivered or overtaken), rho(t) = 0.6 + 0.3 sin(0.2 t): ||z|| / ||w|| <= gamma. The demo skyhook at its
    default 1500 N s/m is NOT certified (reported in docs/design-sound.md); 500 N s/m is."""
    from netsus.faults import Sinusoid
    from netsus.network import Network, PeriodicTrigger, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    ctrl = demo_skyhook(500.0)
    cert = _cert(fast, ctrl, "sky500-age", lyapunov="age")        # the default (method "sound")
    assert cert.certified, cert.message
    assert cert.gamma >= sw.passive_sampled_gain(fast) * 0.5
    for reorder in ("fifo", "drop_stale"):
        res = simulate(fast.plant, ISO8608Road(road_class="B", speed=20.0, duration=10.0, seed=5), 10.0,
                       controller=ctrl, network=Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010),
                                                        reorder=reorder, seed=3),
                       trigger=PeriodicTrigger(), fault=Sinusoid(0.6, 0.3, 0.2))
        dt = res.t[1] - res.t[0]
        z2 = np.sum(res.sprung_acceleration ** 2 + res.x[:, 0] ** 2) * dt
        w2 = np.sum(res.w ** 2) * dt
        assert math.sqrt(z2 / w2) <= cert.gamma


def test_skipped_samples_certify_the_relative_trigger(fast):
    """With M = 1 the certificate covers any trigger that never skips two samples in a row: the
    traditional (relative) trigger with a 2 h maximum interval is then proven, and its simulated
    gain stays below gamma while it actually skips samples. More allowed switching never lowers gamma."""
    from netsus.faults import Sinusoid
    from netsus.network import Network, RelativeTrigger, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    ctrl = demo_skyhook(200.0)
    # the phase certificate here (3 s and 8 s; the age one takes ~30 s and ~100 s at M = 1): that the relative
    # trigger's held ages are walks on the M = 1 age graph is test_simulator_hold_is_a_walk_on_the_age_graph
    c0 = sw.certify_switched(fast, ctrl, max_missed=0, lyapunov="phase")
    c1 = sw.certify_switched(fast, ctrl, max_missed=1, lyapunov="phase")
    assert c0.certified and c1.certified, (c0.message, c1.message)
    assert c1.gamma >= c0.gamma * (1 - 1e-3)
    res = simulate(fast.plant, ISO8608Road(road_class="B", speed=20.0, duration=10.0, seed=7), 10.0,
                   controller=ctrl, network=Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010), seed=4),
                   trigger=RelativeTrigger(epsilon=0.1 ** 0.5, max_interval=0.010), fault=Sinusoid(0.6, 0.3, 0.2))
    assert res.transmission_rate < 0.95
    dt = res.t[1] - res.t[0]
    z2 = np.sum(res.sprung_acceleration ** 2 + res.x[:, 0] ** 2) * dt
    w2 = np.sum(res.w ** 2) * dt
    assert math.sqrt(z2 / w2) <= c1.gamma


def test_certified_missed_is_problem_data():
    from netsus.design.problem import TriggerSpec

    assert TriggerSpec(certified_missed=2).certified_missed == 2
    with pytest.raises(ValueError, match="certified_missed"):
        TriggerSpec(certified_missed=-1)


# ---- held-age (graph) Lyapunov certificate -------------------------------------------------------------------

_CERTS: dict = {}


def _cert(problem, ctrl, key, **kw):
    """Certificates shared between the tests below (each solve costs seconds)."""
    if key not in _CERTS:
        _CERTS[key] = sw.certify_switched(problem, ctrl, **kw)
    return _CERTS[key]


def _finite_horizon_gain(mdl, slots, rhos):
    """Exact worst-case gain over road velocities of length len(slots) ticks along ONE mode sequence, from rest:
    sigma_max of the block lower-triangular input-output matrix (independent of the LMI)."""
    H, S, nl = len(slots), mdl.S, mdl.Lw.shape[0]
    mats = [mdl.mode_matrices(i % mdl.N, int(slots[i]), float(rhos[i])) for i in range(H)]
    G = np.zeros((H * nl, H * S))
    for m in range(H):                      # response to w at tick m
        G[m * nl:(m + 1) * nl, m * S:(m + 1) * S] = mdl.Lw
        X = mdl.Bw.copy()
        for i in range(m + 1, H):
            A, Lx = mats[i]
            G[i * nl:(i + 1) * nl, m * S:(m + 1) * S] = Lx @ X
            X = A @ X
    return float(np.linalg.svd(G, compute_uv=False)[0]) / math.sqrt(mdl.T / S)


def test_simulator_hold_is_a_walk_on_the_age_graph(fast):
    """The key fact behind lyapunov="age": with random delays, FIFO or drop-stale, and a trigger that skips
    samples (M = 1), the simulator's held age (with the virtual start-up ages) is a walk on age_graph, and the
    switched model driven by the slots a div N reproduces the simulator's states."""
    from netsus.network import Network, RelativeTrigger, UniformDelay
    from netsus.road import ISO8608Road
    from netsus.sim import simulate

    ctrl = sky(400.0)
    mdl = sw.switched_model(fast, ctrl.at(1.0), max_missed=1)
    n_new = 0
    for reorder, seed in (("fifo", 1), ("drop_stale", 2)):
        res = simulate(fast.plant, ISO8608Road(road_class="B", speed=20.0, duration=3.0, seed=seed), 3.0,
                       controller=ctrl, network=Network(sample_period=0.005, delay=UniformDelay(0.002, 0.010),
                                                        reorder=reorder, seed=seed),
                       trigger=RelativeTrigger(epsilon=0.1 ** 0.5, max_interval=0.010), fault=0.7)
        n_t = (len(res.t) - 1) // 4
        ages = sw.held_ages(mdl, res.applied_time / mdl.T, n_t)
        assert sw.admissible_ages(mdl, ages)
        steps = np.diff(ages)
        n_new += int(np.sum(steps < 0))
        assert set(np.unique(steps)) <= {1 - j * mdl.N for j in range(0, mdl.K + 1)}
        X, _ = sw.run_modes(mdl, sw.age_slots(mdl, ages), np.full(n_t, 0.7), res.w[:-1].reshape(n_t, 4))
        assert np.allclose(X[:, :4], res.x[::4][: n_t + 1], rtol=1e-6, atol=1e-9 * np.max(np.abs(res.x)))
    assert n_new > 100
    # a non-monotone step (back to an older sample) is not an edge
    assert not sw.admissible_ages(mdl, [2, 5])
    assert not sw.admissible_ages(mdl, [mdl.age_max, mdl.age_max + 1])


def test_periodic_sequence_gain_is_the_passive_sampled_gain(fast):
    mdl = sw.switched_model(fast, None)
    g, r = sw.periodic_sequence_gain(mdl, sw.constant_delay_modes(mdl, 2, mdl.N), np.ones(mdl.N), n_freq=3000)
    assert g == pytest.approx(sw.passive_sampled_gain(fast), rel=1e-4)


def test_age_certificate_is_no_worse_than_phase_and_above_the_exact_gains(fast):
    """(ii) gamma(age) <= gamma(phase) (up to the search accuracy); (i) gamma(age) >= the exact gain of every
    constant delay and of random periodic walks on the age graph with per-tick random rho (lifted H-infinity),
    and >= the exact finite-horizon gain along random non-periodic walks."""
    ctrl = demo_skyhook(500.0)
    ca = _cert(fast, ctrl, "sky500-age", lyapunov="age")
    cp_ = _cert(fast, ctrl, "sky500-phase", lyapunov="phase")
    assert ca.certified and cp_.certified, (ca.message, cp_.message)
    assert ca.lyapunov == "age" and ca.n_lmis == 2 * len(sw.age_graph(ca.model)[1])
    assert ca.gamma <= cp_.gamma * 1.01
    mdl = ca.model
    lb = 0.0
    for d in range(mdl.d_min, mdl.d_max + 1):
        for rho in (mdl.rho_min, mdl.rho_max):
            lb = max(lb, sw.periodic_sequence_gain(mdl, sw.constant_delay_modes(mdl, d, mdl.N), np.full(mdl.N, rho))[0])
    rng = np.random.default_rng(0)
    ages, trans = sw.age_graph(mdl)
    n_cyc = 0
    while n_cyc < 25:
        L = mdl.N * int(rng.integers(1, 8))
        w = sw.random_age_walk(mdl, L, rng, p_new=rng.uniform(0.1, 0.7))
        if (int(w[-1]), int(w[0])) not in trans:
            continue
        n_cyc += 1
        rhos = rng.choice([mdl.rho_min, mdl.rho_max], size=L)
        lb = max(lb, sw.periodic_sequence_gain(mdl, sw.age_slots(mdl, w), rhos, n_freq=200)[0])
    for _ in range(3):
        w = sw.random_age_walk(mdl, 240, rng)
        lb = max(lb, _finite_horizon_gain(mdl, sw.age_slots(mdl, w), rng.choice([mdl.rho_min, mdl.rho_max], 240)))
    assert lb <= ca.gamma
    assert lb >= 0.8 * ca.gamma          # and the certificate is not far above the worst case found


def test_age_certificate_rejects_a_destabilising_gain():
    """(iii) h = 5 ms, tau in [2, 15] ms: skyhook 15 kN s/m is lifted-stable at delays 1-3 ticks and unstable at
    4-6 ticks; it must not be certified (searched up to gamma = 4 x the passive level, to keep the test short)."""
    slow = paper_problem().replace(network=NetworkSpec(0.005, 0.0025, 0.002, 0.015))
    bad = demo_skyhook(15000.0)
    radii = [lifted_spectral_radius(slow.plant_matrices(), bad.at(1.0), 1.0, 0.0025, 2, d) for d in range(1, 7)]
    assert min(radii) < 1.0 < max(radii)
    # the bracket search alone (try_direct=False: the direct minimisation spends its 500 iterations on an
    # infeasible problem) and a 2-point sub-tick quadrature, to keep the test short
    cert = sw.certify_switched(slow, bad, lyapunov="age", g_max=16.0, substeps=2, try_direct=False)
    assert not cert.certified and cert.gamma is None and cert.P is None


def test_a_point_failing_the_recheck_falls_back_to_the_next_feasible_one(fast, monkeypatch):
    """The gamma search ends at its tightest feasible point; if the numpy re-check rejects it, the next
    larger feasible point (a certificate on its own, re-checked too) is returned; if every point fails,
    nothing is certified. The re-check is stubbed to fail the tightest point: the plumbing, not the maths
    (so the cheap phase certificate on a 2-point sub-tick quadrature)."""
    kw = dict(lyapunov="phase", substeps=2)
    ref = sw.certify_switched(fast, None, **kw)
    assert ref.certified
    real = sw.recheck
    calls = []

    def fail_first(checks):
        calls.append(1)
        margins, failures = real(checks)
        return (margins, [("stub", -1.0)]) if len(calls) == 1 else (margins, failures)

    monkeypatch.setattr(sw, "recheck", fail_first)
    cert = sw.certify_switched(fast, None, **kw)
    assert cert.certified and cert.gamma > ref.gamma and "not used" in cert.message
    monkeypatch.setattr(sw, "recheck", lambda checks: ({}, [("stub", -1.0)]))
    cert = sw.certify_switched(fast, None, **kw)
    assert not cert.certified and cert.status == "recheck_failed" and "every feasible point" in cert.message
