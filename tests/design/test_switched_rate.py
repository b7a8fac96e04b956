"""Rate-bounded effectiveness in the switched certificate (``certify_switched(rho_rate=...)``).

Checked against things the LMI does not compute: the polygon of (rho_n, rho_n+1) against its area by
elementary geometry (scipy's convex hull), the certified gamma against exact gains of constant delays at
constant rho (lifted H-infinity), and the certificate's own claim -- the dissipation inequality
``gamma_ref^2 T_s (V_{n+1} - V_n) + int_tick z'z <= gamma^2 T_s |w_n|^2`` -- along random admissible age walks
with rho sequences inside the rate bound, computed in numpy from the returned ``P_a + rho P1_a``.
"""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from netsus.control.examples import demo_skyhook
from netsus.design import NetworkSpec, paper_problem
from netsus.design import switched as sw
from netsus.design.problem import FaultSpec, problem_from_dict
from netsus.design.sound import SOUND_ASSUMPTIONS, rho_rate_per_tick, sound_assumptions

FAST = NetworkSpec(0.005, 0.0025, 0.002, 0.010)
SUBSTEPS = 2          # sub-tick quadrature of the output energy: 2 keeps every claim below and halves the LMIs
_CERTS: dict = {}


@pytest.fixture(scope="module")
def fast():
    return paper_problem().replace(network=FAST)


def _cert(problem, c, rate, pieces=1):
    key = (c, rate, pieces)
    if key not in _CERTS:
        _CERTS[key] = sw.certify_switched(problem, demo_skyhook(c), lyapunov="phase", rho_rate=rate, substeps=SUBSTEPS,
                                          **({} if rate is None else {"rho_pieces": pieces}))
    return _CERTS[key]


@pytest.mark.parametrize("d", [0.0, 1e-3, 0.3, 0.8, 2.0])
def test_rho_vertices_span_the_rate_polygon(d):
    lo, hi = 0.2, 1.0
    v = np.array(sw.rho_vertices(lo, hi, d))
    assert np.all((v >= lo - 1e-15) & (v <= hi + 1e-15)) and np.all(np.abs(v[:, 1] - v[:, 0]) <= d + 1e-15)
    L, e = hi - lo, min(d, hi - lo)
    if d == 0:
        assert sorted(map(tuple, v)) == [(lo, lo), (hi, hi)]
    else:
        assert ConvexHull(v).volume == pytest.approx(L ** 2 - (L - e) ** 2, rel=1e-12)   # square minus two corners
    assert sw.rho_vertices(lo, hi, None) == ((lo, lo), (hi, hi))
    assert sw.rho_vertices(0.5, 0.5, d) == ((0.5, 0.5),)


@pytest.mark.parametrize("d,pieces", [(0.0, 3), (0.01, 4), (0.3, 3), (0.25, 2)])
def test_rho_regions_tile_the_rate_polygon(d, pieces):
    """The parts (piece of rho_n x piece of rho_n+1) of the polygon: inside their boxes and the band, and their
    areas add up to the polygon's (so they cover it: each part is the polygon intersected with a box)."""
    lo, hi = 0.2, 1.0
    kn = sw.rho_knots(lo, hi, pieces)
    assert len(kn) == pieces + 1 and kn[0] == lo and kn[-1] == hi
    parts = sw.rho_regions(lo, hi, d, pieces)
    total = 0.0
    for i, j, v in parts:
        v = np.array(v)
        assert np.all((v[:, 0] >= kn[i] - 1e-15) & (v[:, 0] <= kn[i + 1] + 1e-15))
        assert np.all((v[:, 1] >= kn[j] - 1e-15) & (v[:, 1] <= kn[j + 1] + 1e-15))
        assert np.all(np.abs(v[:, 1] - v[:, 0]) <= d + 1e-12)
        if d > 0:
            total += ConvexHull(v).volume if len(v) >= 3 else 0.0
        else:
            assert i == j and len(v) == 2
    L, e = hi - lo, min(d, hi - lo)
    if d > 0:
        assert total == pytest.approx(L ** 2 - (L - e) ** 2, rel=1e-9)
    else:
        assert len(parts) == pieces
    with pytest.raises(ValueError, match="rho_pieces"):
        sw.rho_knots(lo, hi, 0)


def test_bad_rate_is_rejected():
    with pytest.raises(ValueError, match="rho_rate"):
        sw.rho_vertices(0.2, 1.0, -0.1)
    with pytest.raises(ValueError, match="rate_max"):
        FaultSpec(rate_max=-1.0)
    p = problem_from_dict({"faults": {"rate_max": 0.1}})
    assert p.faults.rate_max == 0.1 and rho_rate_per_tick(p) == pytest.approx(0.1 * p.network.controller_period)
    assert rho_rate_per_tick(paper_problem()) is None
    assert "NOT covered" in sound_assumptions(p)[0] and "0.1 1/s" in sound_assumptions(p)[0]
    assert sound_assumptions(paper_problem()) == list(SOUND_ASSUMPTIONS)


def _dissipation_gap(cert, ages, rhos, w, gamma_ref):
    """max over ticks of gamma_ref^2 Ts dV + e - gamma^2 Ts |w|^2 (<= 0 if the certificate's claim holds),
    relative to the largest term; plus the smallest eigenvalue of P_a(rho) met on the way."""
    mdl = cert.model
    Ts = mdl.T / mdl.S
    keys = list(cert.P_keys)
    xi = np.zeros(mdl.n)
    worst, scale, lam = -np.inf, 0.0, np.inf
    for n in range(len(ages) - 1):
        a, r = int(ages[n]), float(rhos[n])
        k = keys.index(a % mdl.N) if cert.lyapunov == "phase" else keys.index(a)
        kn = keys.index((a + 1) % mdl.N) if cert.lyapunov == "phase" else keys.index(int(ages[n + 1]))
        rn = float(rhos[n + 1])
        Pk = cert.lyapunov_matrix(k, r)
        Pn = cert.lyapunov_matrix(kn, rn)
        lam = min(lam, float(np.linalg.eigvalsh(Pk)[0]))
        A, Lx = mdl.mode_matrices(a % mdl.N, a // mdl.N, r)
        e = Lx @ xi + mdl.Lw @ w[n]
        xn = A @ xi + mdl.Bw @ w[n]
        terms = (gamma_ref ** 2 * Ts * (xn @ Pn @ xn - xi @ Pk @ xi), float(e @ e), cert.gamma ** 2 * Ts * float(w[n] @ w[n]))
        worst = max(worst, terms[0] + terms[1] - terms[2])
        scale = max(scale, *map(abs, terms))
        xi = xn
    return worst / scale, lam


def test_constant_fault_certifies_what_arbitrary_switching_cannot(fast):
    """Skyhook 1500 N s/m on the fast network: no phase Lyapunov function exists when rho may switch every
    tick, one exists for a constant (unknown) rho; its gamma is above the exact constant-delay, constant-rho
    gains, and the dissipation inequality holds along random age walks at constant rho."""
    none = _cert(fast, 1500.0, None)
    const = _cert(fast, 1500.0, 0.0)
    assert not none.certified
    assert const.certified, const.message
    assert const.rho_rate == 0.0 and "constant (unknown) rho" in const.to_dict()["proven_statement"]
    mdl = const.model
    lb = max(sw.periodic_sequence_gain(mdl, sw.constant_delay_modes(mdl, d, mdl.N), np.full(mdl.N, r))[0]
             for d in range(mdl.d_min, mdl.d_max + 1) for r in (mdl.rho_min, 0.6, mdl.rho_max))
    assert lb <= const.gamma
    gref = sw.passive_continuous_gain(fast)
    rng = np.random.default_rng(1)
    for r in (0.2, 0.47, 1.0):
        ages = sw.random_age_walk(mdl, 401, rng, start=mdl.d_min + (mdl.N - mdl.d_min % mdl.N) % mdl.N)
        w = rng.standard_normal((400, mdl.S)) * np.repeat(rng.uniform(0, 1, (400, 1)) > 0.3, mdl.S, axis=1)
        gap, lam = _dissipation_gap(const, ages, np.full(401, r), w, gref)
        assert gap <= 1e-7 and lam > 0


def test_rate_bounded_claim_along_slowly_varying_rho(fast):
    """rho_rate = 0.02 per tick: certified for skyhook 1500 (between the constant and the switching claim), and
    the dissipation inequality holds for rho ramping at the bound between rho_min and rho_max."""
    rate = 0.02
    c = _cert(fast, 1500.0, rate)
    assert c.certified, c.message
    assert c.gamma >= _cert(fast, 1500.0, 0.0).gamma * (1 - 0.03)            # a larger claim, never a lower gamma
    mdl = c.model
    tri = np.abs(((np.arange(801) * rate) % 1.6) - 0.8) + 0.2                  # triangle 0.2..1, slope = rate
    assert np.max(np.abs(np.diff(tri))) <= rate + 1e-12
    rng = np.random.default_rng(2)
    ages = sw.random_age_walk(mdl, 801, rng, start=mdl.d_min + (mdl.N - mdl.d_min % mdl.N) % mdl.N)
    gap, lam = _dissipation_gap(c, ages, tri, rng.standard_normal((800, mdl.S)), sw.passive_continuous_gain(fast))
    assert gap <= 1e-7 and lam > 0


def test_rate_claim_is_never_worse_than_the_switching_claim(fast):
    """A controller certified for arbitrary switching is certified for every rate bound at a gamma no larger
    (``P1 = 0``, ``G = P+`` is feasible), up to the search tolerance."""
    sw_ = _cert(fast, 200.0, None)
    assert sw_.certified, sw_.message
    for rate in (0.0, 10.0):
        c = _cert(fast, 200.0, rate)
        assert c.certified and c.gamma <= sw_.gamma * 1.03, (rate, c.gamma, sw_.gamma)


def test_constant_fault_pieces_are_certified_independently(fast):
    """rho_pieces = 2, constant fault: two independent sub-interval certificates, gamma the larger of the two and no
    larger than one piece's (each sub-interval is a subset), and the dissipation inequality holds at constant rho
    in each piece with that piece's Lyapunov matrices."""
    one = _cert(fast, 1500.0, 0.0)
    two = _cert(fast, 1500.0, 0.0, pieces=2)
    assert two.certified, two.message
    assert len(two.pieces) == 2 and two.gamma == max(c.gamma for c in two.pieces)
    assert np.allclose([(c.model.rho_min, c.model.rho_max) for c in two.pieces], [(0.2, 0.6), (0.6, 1.0)])
    assert two.gamma <= one.gamma * 1.03 and two.to_dict()["rho_pieces"] == 2
    with pytest.raises(ValueError, match="outside the certified interval"):
        two.lyapunov_matrix(0, 1.5)
    mdl = two.model
    gref = sw.passive_continuous_gain(fast)
    rng = np.random.default_rng(4)
    for r in (0.3, 0.6, 0.95):
        ages = sw.random_age_walk(mdl, 301, rng, start=mdl.d_min + (mdl.N - mdl.d_min % mdl.N) % mdl.N)
        gap, lam = _dissipation_gap(two, ages, np.full(301, r), rng.standard_normal((300, mdl.S)), gref)
        assert gap <= 1e-7 and lam > 0
    with pytest.raises(ValueError, match="needs a rate bound"):
        sw.certify_switched(fast, demo_skyhook(200.0), rho_pieces=2)
