"""Continuous-time model behind the bound and its exact discretisation.

The augmented plant (see ``docs/bound.md`` for the derivation)::

    x'   = A x + B u + B1 w                     quarter car, eq. (2) of the paper
    r'   = A_r r + B_r xi,   w = C_r r          ISO 8608 road velocity, xi white
    x_w' = A_w x_w + B_w (C1 x + D1 u)          ISO 2631-1 Wk filter on zs''
    a_wk = C_w x_w                              (Wk is strictly proper: no feed-through)
    x_e' = A_e x_e + B_e C_b x_w[:4]            optional (``we=True``): the We branch
    a_we = C_e x_e

with ``xbar = [x; r; x_w]`` (``[x; r; x_w; x_e]`` with the We branch), ``xbar' = Abar xbar + Bbar u + Gbar xi`` and
``E[xi(t) xi(s)] = q delta(t - s)``.

The outputs whose continuous-time mean squares the bound uses, all linear in
``[xbar; u]`` without any feed-through of the white noise::

    acc    = zs'' = C1 x + D1 u                 (the accelerometer signal)
    wk     = a_wk                               (ISO 2631-1 Wk-weighted zs'')
    travel = x1 = zs - zu
    tyre   = -kt x2 - ct (x4 - w)               dynamic tyre load [N]
    force  = u                                  actuator force [N]
    we     = a_we                               ISO 2631-1 We-weighted zs'' (zero row without
                                                the We branch)

The We branch: ISO 2631-1 (Annex A, Table A.2) gives Wk and We the same band limits
(f1 = 0.4 Hz high-pass, f2 = 100 Hz low-pass, Q = 1/sqrt 2), so We = H_band Ht_We with
H_band the first two sections of the Wk cascade, whose four states come first in ``x_w``:
the branch adds only the two states of Ht_We (f3 = f4 = 1 Hz, Q4 = 0.63), driven by
``C_b x_w[:4]`` (the band-limited acceleration; the band sections are strictly proper together).
A budget on it (``netsus.bound`` ``[budget] we``) limits the energy the Wk objective moves to
1-4 Hz, which Wk forgives and We (the pitch and roll weighting) does not.

Discretisation over the controller period ``T`` with the input held
(Van Loan, IEEE TAC 23(3), 1978): ``Phi``, ``Gamma``, the noise covariance
``Qd`` and, for every output ``z``, the exact integral of ``z(t)^2`` over one
period, ``E int_0^T z^2 dt = E[xi_k' M_z xi_k] + n_z`` with
``xi_k = [xbar_k; u_k]`` (``n_z`` is the part due to the noise entering
inside the period, independent of the controller).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla
import scipy.signal as ssig

from .._validate import positive, nonnegative
from ..vehicle import quarter_car as _quarter_car
from .roadpsd import road_velocity_intensity

__all__ = ["OUTPUTS", "AugmentedModel", "TickModel", "augmented_model", "discretise",
           "wk_sections", "we_branch", "van_loan_gramian", "with_effectiveness"]

#: output names, in the row order of ``AugmentedModel.Cz``
OUTPUTS = ("acc", "wk", "travel", "tyre", "force", "we")


def wk_sections() -> list[tuple[np.ndarray, np.ndarray]]:
    """Analog second-order sections of the ISO 2631-1 Wk weighting, s in rad/s.

    Taken from :mod:`netsus.metrics.weighting` (``weighting_sections`` if
    present, else ``weighting_tf`` split into second-order sections).
    ISO 2631-1:1997 Annex A, Table A.2.
    """
    from ..metrics import weighting as _w  # shared, tested in tests/metrics

    if hasattr(_w, "weighting_sections"):
        return [(np.asarray(n, float), np.asarray(d, float)) for n, d in _w.weighting_sections("Wk")]
    num, den = _w.weighting_tf("Wk")  # pragma: no cover - older metrics module
    sos = ssig.tf2sos(num, den, analog=True)  # type: ignore[call-arg]
    return [(s[:3], s[3:]) for s in sos]


def we_branch() -> tuple[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """``(k, (A_e, B_e, C_e, D_e))``: the We weighting (ISO 2631-1 Table A.2) as the first ``k`` sections of
    the Wk cascade (:func:`wk_sections`; the band limits the two share) followed by the state space of the
    remaining We sections. Raises if the two weightings' leading sections differ (they may not share)."""
    from ..metrics import weighting as _w

    wk = wk_sections()
    we = [(np.asarray(n, float), np.asarray(d, float)) for n, d in _w.weighting_sections("We")]
    k = 0
    while (k < min(len(wk), len(we)) and wk[k][0].shape == we[k][0].shape and np.allclose(wk[k][0], we[k][0])
           and np.allclose(wk[k][1], we[k][1])):
        k += 1
    if k != 2:                                                   # pragma: no cover - fixed by the standard
        raise ValueError(f"the We weighting shares {k} leading sections with Wk, not the two band limits")
    return k, _cascade(we[k:])


def _section_ss(num: np.ndarray, den: np.ndarray):
    """Minimal state space of one proper section of order <= 2."""
    a, b, c, d = ssig.tf2ss(num, den)
    return np.atleast_2d(a), np.atleast_2d(b), np.atleast_2d(c), np.atleast_2d(d)


def _cascade(sections) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Series connection of SISO sections (first section first)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for num, den in sections:
        a, b, c, d = _section_ss(num, den)
        n0, n1 = A.shape[0], a.shape[0]
        A = np.block([[A, np.zeros((n0, n1))], [b @ C, a]])
        B = np.vstack([B, b @ D])
        C = np.hstack([d @ C, c])
        D = d @ D
    return A, B, C, D


@dataclass(frozen=True)
class AugmentedModel:
    """Continuous augmented plant ``xbar' = A xbar + B u + G xi`` (xi white, intensity q).

    ``Cz`` (6 x n), ``Dz`` (6 x 1): rows :data:`OUTPUTS` (the ``we`` row zero without the We branch). ``Cy``, ``Dy``: the
    accelerometer ``y = zs'' = Cy xbar + Dy u``. ``passive_ms``: mean squares of
    the outputs with ``u = 0`` (continuous Lyapunov equation). States are
    balanced by a diagonal similarity; ``scale`` holds it (``xbar_phys =
    scale * xbar``).
    """

    A: np.ndarray
    B: np.ndarray
    G: np.ndarray
    q: float
    Cz: np.ndarray
    Dz: np.ndarray
    Cy: np.ndarray
    Dy: np.ndarray
    scale: np.ndarray
    state_names: tuple
    road: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.A.shape[0]

    @property
    def has_we(self) -> bool:
        """Whether the model carries the We branch (otherwise its ``we`` output row is zero)."""
        return bool(np.any(self.Cz[OUTPUTS.index("we")] != 0))

    def output_index(self, name: str) -> int:
        return OUTPUTS.index(name)

    def stationary_covariance(self) -> np.ndarray:
        """Passive (u = 0) stationary state covariance: A P + P A' + G q G' = 0."""
        W = self.q * (self.G @ self.G.T)
        return sla.solve_continuous_lyapunov(self.A, -W)

    @property
    def passive_ms(self) -> dict:
        P = self.stationary_covariance()
        return {name: float(self.Cz[i] @ P @ self.Cz[i]) for i, name in enumerate(OUTPUTS)}


def augmented_model(vehicle=None, road_class: str = "B", speed: float = 20.0,
                    cutoff_high: float = 10.0, cutoff_low: float = 0.0, we: bool = False) -> AugmentedModel:
    """Build the augmented model of quarter car, ISO 8608 road velocity and Wk filter (and, with
    ``we=True``, the two-state We branch of the module docstring).

    Parameters
    ----------
    vehicle : :class:`netsus.vehicle.QuarterCar` (default: ``quarter_car()``, Table I)
    road_class : ISO 8608 class "A".."H" (geometric-mean Gd(n0))
    speed : vehicle speed V [m/s], > 0
    cutoff_high : spatial frequency n_hi [cycles/m] of a first-order low-pass on
        the road velocity (tyre envelopment: wavelengths shorter than the
        contact patch are averaged out). Default 10 cycles/m (0.1 m). It keeps
        the tyre-damper term ``ct w`` of the tyre load finite.
    cutoff_low : spatial frequency n_lo [cycles/m] of a first-order high-pass on
        the road velocity (0 = none), giving Gd(n) ~ 1/(n^2 + n_lo^2).
    we : add the We branch and the ``we`` output (default False: the 13-state model of the shipped
        designs; every output but ``we`` is the same either way)

    Notes
    -----
    With waviness 2 the road velocity has the flat one-sided temporal PSD
    ``G_w = 4 pi^2 Gd(n0) n0^2 V`` (m^2/s^2/Hz); as white noise its intensity
    is ``q = G_w / 2`` (see :func:`netsus.bound.roadpsd.road_velocity_intensity`).
    """
    qc = vehicle if vehicle is not None else _quarter_car()
    speed = positive("road.speed", speed, "m/s")
    cutoff_high = positive("road.cutoff_high", cutoff_high, "cycles/m")
    cutoff_low = nonnegative("road.cutoff_low", cutoff_low, "cycles/m")
    if cutoff_low >= cutoff_high:
        raise ValueError(f"road.cutoff_low = {cutoff_low:g} cycles/m must be below "
                         f"road.cutoff_high = {cutoff_high:g} cycles/m")
    q = road_velocity_intensity(road_class, speed)

    # road velocity shaping filter (states r), input xi, output w, no feed-through
    w_hi = 2 * math.pi * cutoff_high * speed
    if cutoff_low > 0:
        w_lo = 2 * math.pi * cutoff_low * speed
        # s/(s + w_lo) then w_hi/(s + w_hi): p' = -w_lo p + xi, r' = -w_hi r + w_hi (xi - w_lo p)
        Ar = np.array([[-w_lo, 0.0], [-w_hi * w_lo, -w_hi]])
        Br = np.array([[1.0], [w_hi]])
        Cr = np.array([[0.0, 1.0]])
        rnames = ("road_hp", "road_velocity")
    else:
        Ar = np.array([[-w_hi]])
        Br = np.array([[w_hi]])
        Cr = np.array([[1.0]])
        rnames = ("road_velocity",)

    Aw, Bw, Cw, Dw = _cascade(wk_sections())
    if np.any(np.abs(Dw) > 0):
        raise ValueError("the Wk weighting must be strictly proper")  # pragma: no cover
    A, B, B1, C1, D1 = qc.A, qc.B, qc.B1, qc.C1, qc.D1
    n4, nr, nw = 4, Ar.shape[0], Aw.shape[0]
    if we:
        k, (Ae, Be, Ce, De) = we_branch()
        _Ab, _Bb, Cb, Db = _cascade(wk_sections()[:k])
        nb, ne = _Ab.shape[0], Ae.shape[0]
        if np.any(np.abs(Db) > 0) or np.any(np.abs(De) > 0):
            raise ValueError("the We weighting must be strictly proper")  # pragma: no cover
    else:
        ne = 0
    n = n4 + nr + nw + ne
    Abar = np.zeros((n, n))
    Abar[:4, :4] = A
    Abar[:4, 4:4 + nr] = B1 @ Cr
    Abar[4:4 + nr, 4:4 + nr] = Ar
    Abar[4 + nr:4 + nr + nw, :4] = Bw @ C1
    Abar[4 + nr:4 + nr + nw, 4 + nr:4 + nr + nw] = Aw
    i0 = 4 + nr + nw                                   # first We-branch state
    if ne:
        Abar[i0:, 4 + nr:4 + nr + nb] = Be @ Cb            # driven by the band-limited zs''
        Abar[i0:, i0:] = Ae
    Bbar = np.vstack([B, np.zeros((nr, 1)), Bw @ D1, np.zeros((ne, 1))])
    Gbar = np.vstack([np.zeros((4, 1)), Br, np.zeros((nw + ne, 1))])
    Cy = np.hstack([C1, np.zeros((1, nr + nw + ne))])
    Dy = D1.copy()
    Cz = np.zeros((len(OUTPUTS), n))
    Dz = np.zeros((len(OUTPUTS), 1))
    Cz[0] = Cy[0]
    Dz[0] = Dy[0]
    Cz[1, 4 + nr:4 + nr + nw] = Cw[0]
    if ne:
        Cz[OUTPUTS.index("we"), i0:] = Ce[0]
    Cz[2, 0] = 1.0
    Cz[3, :4] = qc.C_tyre[0]
    Cz[3, 4:4 + nr] = (qc.D_tyre_w @ Cr)[0]
    Dz[4, 0] = 1.0

    # balance the states (diagonal similarity, powers of two): x_phys = s * x_bal
    _, (sc, _perm) = sla.matrix_balance(Abar, permute=False, separate=True)
    s = np.asarray(sc, float)
    Sinv = 1.0 / s
    Abal = (Sinv[:, None] * Abar) * s[None, :]
    names = ("suspension_deflection", "tyre_deflection", "sprung_velocity", "unsprung_velocity",
             *rnames, *(f"wk{i}" for i in range(nw)), *(f"we{i}" for i in range(ne)))
    return AugmentedModel(
        A=Abal, B=Sinv[:, None] * Bbar, G=Sinv[:, None] * Gbar, q=q,
        Cz=Cz * s[None, :], Dz=Dz, Cy=Cy * s[None, :], Dy=Dy, scale=s,
        state_names=names,
        road={"class": road_class, "speed": speed, "cutoff_high": cutoff_high,
              "cutoff_low": cutoff_low, "intensity_q": q})


def with_effectiveness(model: AugmentedModel, rho: float) -> AugmentedModel:
    """``model`` with the actuator force scaled by the effectiveness ``rho`` (eq. 3: ``u_f = rho u``).

    Every place the force enters is scaled: the state equation (``B``), the outputs (``Dz``: the
    acceleration's ``D1`` and the applied force itself) and the accelerometer (``Dy``).
    """
    rho = positive("effectiveness", rho, "(dimensionless)")
    if rho == 1.0:
        return model
    return replace(model, B=rho * model.B, Dz=rho * model.Dz, Dy=rho * model.Dy)


def van_loan_gramian(F: np.ndarray, Q: np.ndarray, t: float) -> np.ndarray:
    """``int_0^t expm(F' s) Q expm(F s) ds`` by one matrix exponential (Van Loan 1978, Thm 1)."""
    n = F.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = -F.T
    M[:n, n:] = Q
    M[n:, n:] = F
    E = sla.expm(M * t)
    W = E[n:, n:].T @ E[:n, n:]
    return 0.5 * (W + W.T)


@dataclass(frozen=True)
class TickModel:
    """The augmented model over one controller period T (input held).

    ``xbar_{k+1} = Phi xbar_k + Gamma u_k + v_k``, ``v_k ~ N(0, Qd)``;
    ``E int_{kT}^{(k+1)T} z_i(t)^2 dt = E[xi_k' M[i] xi_k] + n[i]``.
    """

    T: float
    Phi: np.ndarray
    Gamma: np.ndarray
    Qd: np.ndarray
    M: np.ndarray          # (len(OUTPUTS), n+1, n+1)
    noise_int: np.ndarray  # (len(OUTPUTS),)
    model: AugmentedModel


def discretise(model: AugmentedModel, T: float) -> TickModel:
    """Exact discretisation of ``model`` over the controller period ``T`` [s].

    * ``Phi, Gamma`` from ``expm([[A, B], [0, 0]] T)``;
    * ``Qd = int_0^T e^{As} G q G' e^{A's} ds`` (Van Loan gramian);
    * ``M_i = int_0^T [e^{At}, Gamma(t)]' [C_i, D_i]' [C_i, D_i] [e^{At}, Gamma(t)] dt``
      (Van Loan gramian of ``F = [[A, B], [0, 0]]``);
    * ``n_i = tr(N_i G q G')``, ``N_i = int_0^T (T - t) e^{A't} C_i' C_i e^{At} dt``
      = ``T W11 - W12`` where ``W`` is the gramian over ``[0, T]`` of
      ``[[A, I], [0, A]]`` (whose exponential is ``[[E, tE], [0, E]]``) with
      weight ``diag(C_i' C_i, 0)``.
    """
    T = positive("controller period", T, "s")
    A, B, G = model.A, model.B, model.G
    n = A.shape[0]
    F = np.zeros((n + 1, n + 1))
    F[:n, :n] = A
    F[:n, n:] = B
    EF = sla.expm(F * T)
    Phi, Gamma = EF[:n, :n], EF[:n, n:]
    Qd = van_loan_gramian(A.T, model.q * (G @ G.T), T)  # int e^{As} W e^{A's}
    M = np.zeros((len(OUTPUTS), n + 1, n + 1))
    noise = np.zeros(len(OUTPUTS))
    J = np.zeros((2 * n, 2 * n))
    J[:n, :n] = A
    J[:n, n:] = np.eye(n)
    J[n:, n:] = A
    W = model.q * (G @ G.T)
    for i in range(len(OUTPUTS)):
        cd = np.hstack([model.Cz[i], model.Dz[i]])[None, :]
        M[i] = van_loan_gramian(F, cd.T @ cd, T)
        Qi = np.zeros((2 * n, 2 * n))
        ci = model.Cz[i][None, :]
        Qi[:n, :n] = ci.T @ ci
        Wg = van_loan_gramian(J, Qi, T)
        Ni = T * Wg[:n, :n] - Wg[:n, n:]
        noise[i] = float(np.trace(Ni @ W))
    return TickModel(T=T, Phi=Phi, Gamma=Gamma, Qd=Qd, M=M, noise_int=noise, model=model)
