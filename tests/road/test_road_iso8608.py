"""ISO 8608 road: PSD formula, realisation vs brute-force sum, Welch PSD, scaling, seeds."""
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.signal import welch

from netsus.road import ISO8608Road, psd_displacement, psd_temporal

# ISO 8608 class upper limits of Gd(n0), 1e-6 m^3: 32, 128, ... (factor 4); the class
# value is the geometric mean of its limits, i.e. half the upper limit.
UPPER = {c: 32e-6 * 4.0 ** i for i, c in enumerate("ABCDEFGH")}


def brute_force(road, t, road_class):
    """Harmonic sum written out term by term from the ISO formula (not the module's arrays)."""
    gd0 = UPPER[road_class] / 2.0
    dn = 1.0 / (road.speed * road.duration)
    k_lo, k_hi = math.floor(road.f_min * road.duration), math.ceil(road.f_max * road.duration)
    phi = np.random.default_rng(road.seed).uniform(0.0, 2.0 * math.pi, k_hi - k_lo + 1)
    out = []
    for s in t:
        x = road.speed * float(s)
        acc = 0.0
        for i, k in enumerate(range(k_lo, k_hi + 1)):
            n = k * dn
            a = math.sqrt(2.0 * gd0 * (n / 0.1) ** -2 * dn)
            acc += a * math.cos(2.0 * math.pi * n * x + phi[i])
        out.append(acc)
    return np.array(out)


def test_psd_displacement_class_values_geometric_mean():
    for c, upper in UPPER.items():
        assert psd_displacement(0.1, c) == pytest.approx(upper / 2.0, rel=1e-14)
        assert psd_displacement(0.1, c.lower()) == pytest.approx(upper / 2.0, rel=1e-14)
    assert psd_displacement(1.0, "B") == pytest.approx(64e-6 * 0.01, rel=1e-14)   # slope -2
    np.testing.assert_allclose(psd_displacement(np.array([0.05, 0.2]), "C"), [1024e-6, 64e-6], rtol=1e-14)


def test_psd_temporal_preserves_variance_in_band():
    # Gd(n) dn = G(f) df: same variance over [n1, n2] and [n1 V, n2 V], by quadrature
    V = 17.0
    spatial, _ = quad(lambda n: psd_displacement(n, "D"), 0.03, 1.5)
    temporal, _ = quad(lambda f: psd_temporal(f, "D", V), 0.03 * V, 1.5 * V)
    assert temporal == pytest.approx(spatial, rel=1e-10)
    # closed form of the integral of Gd(n0) n0^2 / n^2
    assert spatial == pytest.approx(1024e-6 * 0.01 * (1 / 0.03 - 1 / 1.5), rel=1e-10)


@pytest.mark.parametrize("speed,duration", [(20.0, 200.0), (3.0, 7.3), (40.0, 2.0), (11.1, 13.7)])
def test_covers_band_with_uniform_spacing(speed, duration):
    r = ISO8608Road("C", speed=speed, duration=duration, f_min=0.5, f_max=25.0)
    f = r.frequencies_hz
    assert f[0] <= 0.5 and f[-1] >= 25.0
    np.testing.assert_allclose(np.diff(f), 1.0 / duration, rtol=1e-9)
    np.testing.assert_allclose(r.spatial_frequencies * speed, f, rtol=1e-12)


def test_direct_sum_equals_brute_force_at_random_points():
    r = ISO8608Road("B", speed=20.0, duration=200.0, seed=3)
    t = np.random.default_rng(123).uniform(-10.0, 450.0, 25)     # also outside one period
    z = r.elevation(t)
    np.testing.assert_allclose(z, brute_force(r, t, "B"), rtol=0, atol=1e-12)


# the last three fold harmonics above N/2 and onto slots 0 and N/2 (grid rate below 2 f_max), and
# step p > 1 through the period (0.007 s = 7 duration / 60000)
@pytest.mark.parametrize("t0,step,m", [(0.0, 1e-3, 200_001), (3.7, 2e-3, 50_000), (0.0, 1 / 3000, 30_000),
                                       (0.0, 0.05, 3_000), (0.0, 1.0, 200), (1.0, 0.007, 20_000)])
def test_fft_grid_equals_brute_force(t0, step, m):
    r = ISO8608Road("E", speed=15.0, duration=60.0, seed=11)
    t = t0 + np.arange(m) * step
    assert r._fft_plan(t) is not None            # the FFT path is the one under test
    z = r.elevation(t)
    idx = np.random.default_rng(5).integers(0, m, 12)
    np.testing.assert_allclose(z[idx], brute_force(r, t[idx], "E"), rtol=0, atol=1e-12)


def test_fft_and_direct_paths_agree_and_period():
    r = ISO8608Road("A", speed=25.0, duration=20.0, seed=2)
    t = np.arange(40_000) / 1000.0                                # two periods
    z = r.elevation(t)
    np.testing.assert_allclose(z[::997], r._sum_direct(t[::997]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(z[:20_000], z[20_000:], rtol=0, atol=1e-12)


def test_exact_variance_over_one_period_matches_integral():
    r = ISO8608Road("B", speed=20.0, duration=200.0, seed=0)
    z = r.elevation(np.arange(200_000) / 1000.0)               # exactly one period
    assert np.mean(z ** 2) == pytest.approx(r.rms ** 2, rel=1e-10)    # Parseval, exact
    # against the PSD integral over the band covered (Riemann sum of width 1/duration)
    df = 1.0 / r.duration
    var, _ = quad(lambda f: psd_temporal(f, "B", 20.0), r.f_min - df / 2, r.f_max + df / 2)
    assert np.var(z) == pytest.approx(var, rel=5e-3)


@pytest.mark.parametrize("road_class,speed", [("B", 20.0), ("D", 10.0)])
def test_welch_psd_matches_iso_psd(road_class, speed):
    # Welch (Hann, 8192 samples, ~47 averages) averaged over octave-like bands 1-20 Hz.
    # Over 40 seeds the worst band error measured was 5.8 % (B, 20 m/s), so 15 % is a
    # statistical tolerance of more than 2.5 times the worst case seen.
    r = ISO8608Road(road_class, speed=speed, duration=200.0, seed=7)
    fs = 1000.0
    z = r.elevation(np.arange(200_000) / fs)
    f, pxx = welch(z, fs=fs, nperseg=8192)
    for lo, hi in [(1, 2), (2, 4), (4, 8), (8, 16), (16, 20)]:
        band = (f >= lo) & (f < hi)
        ratio = pxx[band].mean() / psd_temporal(f[band], road_class, speed).mean()
        assert abs(ratio - 1.0) < 0.15, (lo, hi, ratio)


def test_class_scaling_factor_four():
    t = np.random.default_rng(0).uniform(0, 100, 50)
    zb = ISO8608Road("B", seed=4).elevation(t)
    zc = ISO8608Road("C", seed=4).elevation(t)
    np.testing.assert_allclose(zc, 2.0 * zb, rtol=1e-13, atol=1e-16)   # sqrt(4) in amplitude
    for lo, hi in zip("ABCDEFG", "BCDEFGH"):
        assert psd_displacement(0.3, hi) / psd_displacement(0.3, lo) == pytest.approx(4.0, rel=1e-14)
        assert ISO8608Road(hi).rms ** 2 / ISO8608Road(lo).rms ** 2 == pytest.approx(4.0, rel=1e-12)


def test_seed_reproducible_and_different():
    t = np.arange(10_000) / 500.0
    a = ISO8608Road("C", seed=5).elevation(t)
    b = ISO8608Road("C", seed=5).elevation(t)
    c = ISO8608Road("C", seed=6).elevation(t)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a - c)) > 0.5 * np.std(a)
    np.testing.assert_array_equal(ISO8608Road("C", seed=5).phases,
                                  np.random.default_rng(5).uniform(0, 2 * np.pi, ISO8608Road("C").phases.size))


def test_equality_and_describe():
    import json
    r = ISO8608Road("b", seed=1)
    assert r == ISO8608Road("B", seed=1) and r != ISO8608Road("B", seed=2)
    d = json.loads(json.dumps(r.describe()))
    assert d["kind"] == "iso8608" and d["road_class"] == "B" and d["gd_n0"] == 64e-6
    assert d["f_low"] <= 0.5 and d["f_high"] >= 25.0
