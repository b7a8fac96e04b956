"""Objectives of the sound design: what the performance output z and the hard limits are.

Two objectives (``DesignProblem.objective``):

* ``"paper"`` -- the paper's ``z = [zs''; x1]`` (C2, D2 of eq. 2), ``w = zr'``, kept for
  reproduction.
* ``"comfort"`` -- the ISO 2631-1 Wk-weighted sprung acceleration (``netsus.metrics``
  Wk filter, Hh Hl Ht Hs, eight states driven by ``zs'' = C1 x + D1 u``) as the
  H-infinity channel, and three **hard energy-to-peak limits** (generalised H2, Wilson
  1989; as used for constrained active suspensions by Gao, Lam, Wang, J. Sound Vib. 2006
  and Sun, Gao, Kaynak, IEEE TCST 2011): for every road velocity ``w`` with
  ``||w||_2 <= road_energy``, ``|x1(t)| <= travel_limit``, ``|F_tyre(t)| <=
  tyre_load_limit`` (no lift-off when it equals the static load) and ``|u(t)| <=
  force_limit`` at all times.

The synthesis (``sound_tune``) also uses RMS budgets on an ISO 8608 road (travel and tyre
load at most ``*_rms_budget`` times passive, the same budgets as ``netsus.bound``) and a
budget on the unweighted RMS acceleration (``acceleration_rms_budget`` times passive: a
Wk-only optimum chatters, see ``docs/bound.md``).

Defaults (documented in ``docs/design-sound.md``): travel 60 mm (Table I vehicle's
travel limit), tyre load = static load 1797 N (no lift-off), force 2 kN,
``road_energy`` = 0.03 m s^-1/2 (the road-velocity energy of a 10 mm high, 1 m long
cosine bump driven at 1.8 m/s: ``||zr'||_2^2 = H^2 pi^2 V / (2 L)``); passive meets
all three limits at this energy with margin (exact gramian: travel 5.2 mm, tyre load
0.67 kN); the certified (LKF) peak bounds are more conservative than the exact ones.

The tyre-load channel of the peak limit is the state part ``-kt x2 - ct x4``: the
feed-through ``ct zr'`` has no finite energy-to-peak gain (a finite-energy ``w`` can be
arbitrarily large at an instant); it is bounded by the road's own peak velocity and is
reported separately, not certified.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .. import _validate as v

__all__ = ["ObjectiveSpec", "ObjectivePlant", "objective_plant", "wk_filter"]


@dataclass(frozen=True)
class ObjectiveSpec:
    """Weights and limits of the comfort objective (SI units; see the module docstring).

    travel_limit : [m] peak |x1| (default 0.060)
    tyre_load_limit : [N] peak dynamic tyre load (None: the static load, i.e. no lift-off)
    force_limit : [N] peak actuator force (default 2000)
    road_energy : [m s^-1/2] the L2 norm of the road velocity the peak limits must hold for
    travel_rms_budget, tyre_rms_budget : RMS on the ISO road <= budget * passive (synthesis)
    acceleration_rms_budget : unweighted RMS zs'' <= budget * passive (synthesis)
    we_rms_budget : ISO 2631-1 We-weighted RMS zs'' <= budget * passive (receiver route only; None: no limit).
        The Wk objective moves body acceleration into 1-4 Hz, which Wk forgives and the pitch / roll weighting
        We does not; this budget limits that (``netsus.bound`` ``[budget] we``, docs/bound.md)
    road_class, speed : ISO 8608 road of the synthesis and of the reported RMS figures
    """

    travel_limit: float = 0.060
    tyre_load_limit: float | None = None
    force_limit: float = 2000.0
    road_energy: float = 0.03
    travel_rms_budget: float = 1.0
    tyre_rms_budget: float = 1.0
    acceleration_rms_budget: float = 1.0
    we_rms_budget: float | None = None
    road_class: str = "B"
    speed: float = 20.0

    def __post_init__(self) -> None:
        v.positive("objective.travel_limit", self.travel_limit, "m")
        if self.tyre_load_limit is not None:
            v.positive("objective.tyre_load_limit", self.tyre_load_limit, "N")
        v.positive("objective.force_limit", self.force_limit, "N")
        v.positive("objective.road_energy", self.road_energy, "m s^-1/2")
        for k in ("travel_rms_budget", "tyre_rms_budget", "acceleration_rms_budget"):
            v.positive(f"objective.{k}", getattr(self, k))
        if self.we_rms_budget is not None:
            v.positive("objective.we_rms_budget", self.we_rms_budget, "x passive")
        v.positive("objective.speed", self.speed, "m/s")

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def wk_filter():
    """State-space (Aw, Bw, Cw) of the ISO 2631-1 Wk weighting (strictly proper), as in ``netsus.bound``."""
    from ..bound.model import _cascade, wk_sections

    Aw, Bw, Cw, Dw = _cascade(wk_sections())
    assert not np.any(np.abs(Dw) > 0)
    return Aw, Bw, Cw


@dataclass(frozen=True)
class ObjectivePlant:
    """Continuous plant of an objective: ``x' = A x + B f + B1 w``, ``y = C1 x + D1 f``.

    ``Cz, Dz``: the H-infinity output (``z = Cz x + Dz f``); ``peaks``: name -> (c, d, limit)
    of the energy-to-peak channels (``c x + d f``), empty for the paper objective;
    ``n_vehicle`` = 4 (the quarter-car states come first).
    """

    A: np.ndarray
    B: np.ndarray
    B1: np.ndarray
    C1: np.ndarray
    D1: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    peaks: dict
    n_vehicle: int
    name: str


def wk_augmented_plant(q):
    """The quarter car (eq. 2) with the ISO 2631-1 Wk filter driven by zs'' (:func:`wk_filter`):
    ``(A, B, B1, C1, Cz)`` on the state ``[x; x_w]``, measurement ``y = C1 [x; x_w] + D1 u`` and
    ``a_wk = Cz [x; x_w]`` (Wk is strictly proper, so no feed-through)."""
    Aw, Bw, Cw = wk_filter()
    nw = Aw.shape[0]
    A = np.block([[q.A, np.zeros((4, nw))], [Bw @ q.C1, Aw]])
    B = np.vstack([q.B, Bw @ q.D1])
    B1 = np.vstack([q.B1, np.zeros((nw, 1))])
    C1 = np.hstack([q.C1, np.zeros((1, nw))])
    Cz = np.hstack([np.zeros((1, 4)), Cw])
    return A, B, B1, C1, Cz


def objective_plant(problem, certificate: bool = False) -> ObjectivePlant:
    """The plant of ``problem.objective`` ("paper" or "comfort").

    ``certificate=True`` (what ``sound_lmi`` uses): for "comfort" the Wk filter states are
    left out and the L2-gain channel is the paper's vehicle-level ``z = [zs''; x1]``, with
    the three hard peak limits (functions of the vehicle states and the force only). The
    16-state LMI with the Wk filter inside fails numerically in Clarabel (NumericalError at
    the first iteration; not resolved yet), so the Wk performance is established by exact
    covariance computation and simulation, not by the proof.
    """
    q = problem.plant
    if certificate and problem.objective == "comfort":
        full = objective_plant(problem)
        peaks = {k: (c[:, :4], d, lim) for k, (c, d, lim) in full.peaks.items()}
        return ObjectivePlant(q.A, q.B, q.B1, q.C1, q.D1, q.C2, q.D2, peaks, 4, "comfort (certificate: z = [zs''; x1])")
    if problem.objective == "paper":
        return ObjectivePlant(q.A, q.B, q.B1, q.C1, q.D1, q.C2, q.D2, {}, 4, "paper")
    if problem.objective != "comfort":
        raise ValueError(f"objective {problem.objective!r} has no plant here; allowed: 'paper', 'comfort'")
    spec = getattr(problem, "objective_spec", None) or ObjectiveSpec()
    A, B, B1, C1, Cz = wk_augmented_plant(q)
    nw = A.shape[0] - 4
    Dz = np.zeros((1, 1))
    tyre_lim = q.static_tyre_load if spec.tyre_load_limit is None else spec.tyre_load_limit
    e1 = np.zeros((1, 4 + nw)); e1[0, 0] = 1.0
    ct = np.hstack([q.C_tyre, np.zeros((1, nw))])
    peaks = {"travel": (e1, np.zeros((1, 1)), float(spec.travel_limit)),
             "tyre_load": (ct, np.zeros((1, 1)), float(tyre_lim)),
             "force": (np.zeros((1, 4 + nw)), np.ones((1, 1)), float(spec.force_limit))}
    return ObjectivePlant(A, B, B1, C1, q.D1.copy(), Cz, Dz, peaks, 4, "comfort")
