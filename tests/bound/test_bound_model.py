"""The bound's continuous model and its discretisation, against independent computations."""
import math

import numpy as np
import pytest
import scipy.integrate as si
import scipy.linalg as sla

from netsus.bound.model import OUTPUTS, augmented_model, discretise
from netsus.bound.roadpsd import road_velocity_intensity, road_velocity_psd
from netsus.road import psd_temporal
from netsus.vehicle import quarter_car


@pytest.fixture(scope="module")
def model():
    return augmented_model()


def test_road_velocity_psd_is_flat_and_matches_iso8608():
    # (2 pi f)^2 G_zr(f) from the roads module must equal the flat 4 pi^2 Gd(n0) n0^2 V
    f = np.array([0.3, 1.0, 7.0, 40.0])
    for cls, V in (("B", 20.0), ("D", 7.5)):
        gw = (2 * np.pi * f) ** 2 * psd_temporal(f, cls, V)
        np.testing.assert_allclose(gw, road_velocity_psd(cls, V), rtol=1e-12)
        assert road_velocity_intensity(cls, V) == pytest.approx(0.5 * gw[0], rel=1e-12)
    # hand value, class B at 20 m/s: 4 pi^2 * 64e-6 * 0.01 * 20
    assert road_velocity_psd("B", 20.0) == pytest.approx(4 * math.pi ** 2 * 64e-6 * 0.01 * 20)


def _freq_response(model, i, f):
    """Response of output i to the road white noise xi (u = 0) at f [Hz]."""
    s = 2j * np.pi * f
    n = model.n
    return np.array([model.Cz[i] @ np.linalg.solve(sk * np.eye(n) - model.A, model.G[:, 0]) for sk in s])


def test_wk_realisation_matches_iso2631_table(model):
    # ratio of the Wk output to zs'' is the realised Wk filter; ISO 2631-1 Table 3 factors
    f = np.array([1.0, 2.0, 6.3, 16.0])
    wk = np.abs(_freq_response(model, OUTPUTS.index("wk"), f) / _freq_response(model, OUTPUTS.index("acc"), f))
    np.testing.assert_allclose(wk, [0.482, 0.531, 1.054, 0.768], rtol=5e-3)


def test_passive_mean_squares_equal_frequency_domain_integrals(model):
    # continuous Lyapunov (model.passive_ms) vs int |H(j w)|^2 * road PSD df, built from the
    # quarter car's own state space (python-control) and the road module's PSD
    qc = quarter_car()
    sys = qc.state_space("all")  # outputs zs'', x1, x2, F_tyre; inputs [u, w]
    V, nhi = 20.0, 10.0
    whi = 2 * np.pi * nhi * V
    f = np.logspace(-3, 4.5, 40001)
    H = sys(2j * np.pi * f)[:, 1, :]  # response to the road velocity
    Hroad = whi / (2j * np.pi * f + whi)
    Gw = (2 * np.pi * f) ** 2 * psd_temporal(f, "B", V)
    pm = model.passive_ms
    for row, name in ((0, "acc"), (1, "travel"), (3, "tyre")):
        val = np.trapezoid(np.abs(H[row] * Hroad) ** 2 * Gw, f)
        assert val == pytest.approx(pm[name], rel=2e-3), name
    assert pm["force"] == 0.0


def test_discretisation_against_quadrature(model):
    T = 0.0025
    tick = discretise(model, T)
    A, B, G = model.A, model.B, model.G
    n = model.n
    Phi = sla.expm(A * T)
    np.testing.assert_allclose(tick.Phi, Phi, rtol=1e-10, atol=1e-12)
    gam = si.quad_vec(lambda s: sla.expm(A * s) @ B, 0, T, epsabs=0, epsrel=1e-12)[0]
    np.testing.assert_allclose(tick.Gamma, gam, rtol=1e-8, atol=1e-14 * np.abs(gam).max())
    W = model.q * G @ G.T
    Qd = si.quad_vec(lambda s: sla.expm(A * s) @ W @ sla.expm(A * s).T, 0, T, epsrel=1e-11)[0]
    np.testing.assert_allclose(tick.Qd, Qd, rtol=1e-7, atol=1e-10 * np.abs(Qd).max())

    def gamma_t(t):
        return si.quad_vec(lambda s: sla.expm(A * s) @ B, 0, t, epsrel=1e-12)[0] if t > 0 else np.zeros((n, 1))

    for i, name in enumerate(OUTPUTS):
        cd = np.hstack([model.Cz[i], model.Dz[i]])

        def integrand(t):
            Ft = np.hstack([sla.expm(A * t), gamma_t(t)])
            row = cd[:n] @ Ft + np.r_[np.zeros(n), cd[n]]
            return np.outer(row, row)

        Mq = si.quad_vec(integrand, 0, T, epsrel=1e-9)[0]
        np.testing.assert_allclose(tick.M[i], Mq, rtol=1e-6, atol=1e-9 * np.abs(Mq).max(), err_msg=name)
        # noise inside one period: int_0^T tr(C Sigma(t) C') dt with Sigma(t) = int_0^t e^{As} W e^{A's} ds
        c = model.Cz[i]
        nq = si.quad(lambda s: (T - s) * float(c @ sla.expm(A * s) @ W @ sla.expm(A * s).T @ c),
                     0, T, epsrel=1e-10)[0]
        assert tick.noise_int[i] == pytest.approx(nq, rel=1e-7, abs=1e-18), name


def test_bad_road_inputs_raise():
    with pytest.raises(ValueError, match="road.speed"):
        augmented_model(speed=-1)
    with pytest.raises(ValueError, match="cutoff_low"):
        augmented_model(cutoff_low=20.0, cutoff_high=10.0)
    with pytest.raises(ValueError, match="ISO 8608"):
        road_velocity_intensity("Z", 20.0)


def _iso_we(f):
    """ISO 2631-1:1997 Annex A, Table A.2, We written out here (not from netsus.metrics): band limits
    f1 = 0.4 Hz, f2 = 100 Hz (Q1 = Q2 = 1/sqrt 2) and the a-v transition f3 = f4 = 1 Hz, Q4 = 0.63."""
    s = 2j * np.pi * np.asarray(f, float)
    w1, w2, w3, w4, q = 2 * np.pi * 0.4, 2 * np.pi * 100.0, 2 * np.pi * 1.0, 2 * np.pi * 1.0, 1 / math.sqrt(2)
    hh = 1 / (1 + w1 / (q * s) + (w1 / s) ** 2)
    hl = 1 / (1 + s / (q * w2) + (s / w2) ** 2)
    ht = (1 + s / w3) / (1 + s / (0.63 * w4) + (s / w4) ** 2)
    return hh * hl * ht


def test_we_branch_is_the_iso2631_we_weighting_and_leaves_the_rest():
    from netsus.metrics.weighting import frequency_response

    m0, m = augmented_model(), augmented_model(we=True)
    assert (m0.n, m.n) == (13, 15) and m.has_we and not m0.has_we
    f = np.array([0.2, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 60.0])
    we = _freq_response(m, OUTPUTS.index("we"), f) / _freq_response(m, OUTPUTS.index("acc"), f)
    np.testing.assert_allclose(we, _iso_we(f), rtol=1e-9)                      # gain and phase
    np.testing.assert_allclose(np.abs(we), np.abs(frequency_response("We", f)), rtol=1e-9)
    p0, p = m0.passive_ms, m.passive_ms
    for k in OUTPUTS:
        if k != "we":
            assert p[k] == pytest.approx(p0[k], rel=1e-10, abs=1e-300), k
    assert p0["we"] == 0.0
    # the passive We mean square against the frequency-domain integral of the closed form
    fg = np.logspace(-3, 4, 40001)
    val = np.trapezoid(np.abs(_freq_response(m, OUTPUTS.index("acc"), fg) * _iso_we(fg)) ** 2 * m.q / np.pi
                       * 2 * np.pi, fg)
    assert val == pytest.approx(p["we"], rel=2e-3)
