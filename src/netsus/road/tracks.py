"""Two road tracks (left, right) -> the four wheel inputs of the full car.

A :class:`TrackPair` holds one single-track road per side and gives the
road heights under the four wheels in the full car's corner order
``FL, FR, RL, RR`` (``netsus.vehicle.full_car``)::

    zr_FL(t) = left(t)          zr_FR(t) = right(t)
    zr_RL(t) = left(t - tau)    zr_RR(t) = right(t - tau),   tau = wheelbase / speed

(the rear wheels follow the front wheels on the same track; references.md,
"Road profiles": rear wheels see the front profile delayed by wheelbase / V).
Before the rear wheels reach the start of the profile (t < tau) they see
``elevation(0)``: the profile is held at its first value behind the start.

A single-track road is any object with ``elevation(t) -> ndarray`` [m]
(``t`` in s, vectorised); optional ``elevation_rate(t)`` [m/s] (else a
central difference with step 1e-4 s is used), ``describe() -> dict`` and
``speed`` [m/s] (if present it must equal the pair's speed). The road
package (``netsus.road.Bump``, ``SineRoad``, ``ISO8608Road``) provides such
objects; this module depends on none of them.

Constructors: :meth:`TrackPair.identical` (same profile both sides: no
roll excitation), :meth:`TrackPair.independent` (two uncorrelated
profiles), :meth:`TrackPair.one_side_bump` (a bump on one side, flat on
the other: excites roll and pitch).

Partial coherence: :meth:`TrackPair.coherent` mixes the left profile with an
independent one (:class:`MixedRoad`) for a given wavenumber-independent
squared coherence; ``independent`` and ``identical`` are its limits 0 and 1.
A wavenumber-dependent coherence function is not implemented.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import _validate as v

__all__ = ["TrackPair", "FlatRoad", "HalfCosineBump", "MixedRoad", "DERIVATIVE_STEP"]

DERIVATIVE_STEP = 1e-4  # [s] central-difference step when a road has no elevation_rate


class FlatRoad:
    """Zero elevation everywhere (the other side of :meth:`TrackPair.one_side_bump`)."""

    def elevation(self, t):
        return np.zeros_like(np.asarray(t, dtype=float))

    def elevation_rate(self, t):
        return np.zeros_like(np.asarray(t, dtype=float))

    def describe(self) -> dict:
        return {"kind": "flat"}


@dataclass(frozen=True)
class HalfCosineBump:
    """Single bump ``zr = (A/2)(1 - cos(2 pi V (t - t0) / L))`` for ``t0 <= t <= t0 + L/V``, else 0.

    (references.md, "Road profiles".) Used as the default of
    :meth:`TrackPair.one_side_bump` when no bump object is given; the road
    package's own ``Bump`` can be passed instead.

    height : A [m], > 0; length : L [m], > 0; speed : V [m/s], > 0;
    start_time : t0 [s], >= 0.
    """

    height: float
    length: float
    speed: float
    start_time: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", v.positive("height", self.height, "m"))
        object.__setattr__(self, "length", v.positive("length", self.length, "m"))
        object.__setattr__(self, "speed", v.positive("speed", self.speed, "m/s"))
        object.__setattr__(self, "start_time", v.nonnegative("start_time", self.start_time, "s"))

    def _phase(self, t):
        t = np.asarray(t, dtype=float)
        s = (t - self.start_time) * self.speed / self.length  # 0..1 on the bump
        return t, s, (s >= 0.0) & (s <= 1.0)

    def elevation(self, t):
        _, s, on = self._phase(t)
        return np.where(on, 0.5 * self.height * (1.0 - np.cos(2 * np.pi * s)), 0.0)

    def elevation_rate(self, t):
        _, s, on = self._phase(t)
        w = 2 * np.pi * self.speed / self.length
        return np.where(on, 0.5 * self.height * w * np.sin(2 * np.pi * s), 0.0)

    def describe(self) -> dict:
        return {"kind": "half-cosine bump", "height_m": self.height, "length_m": self.length,
                "speed_m_s": self.speed, "start_time_s": self.start_time}


@dataclass(frozen=True)
class MixedRoad:
    """``sqrt(c) a(t) + sqrt(1 - c) b(t)``: a track with squared coherence ``c`` to road ``a``.

    With ``a`` and ``b`` independent realisations of the same spectrum S, the
    mix has spectrum ``c S + (1 - c) S = S`` and cross-spectrum ``sqrt(c) S``
    with ``a``, i.e. magnitude-squared coherence ``c`` at every wavenumber
    (a wavenumber-independent coherence; ISO 8608 gives none, and measured
    coherences fall with wavenumber, see Bogsjo, Vehicle Syst. Dyn. 2008).
    """

    a: Any
    b: Any
    coherence: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "coherence", v.in_range("coherence", self.coherence, 0.0, 1.0, "(dimensionless)"))

    @property
    def speed(self):
        return getattr(self.a, "speed", None)

    def elevation(self, t):
        c = self.coherence
        return (math.sqrt(c) * np.asarray(self.a.elevation(t), dtype=float)
                + math.sqrt(1.0 - c) * np.asarray(self.b.elevation(t), dtype=float))

    def describe(self) -> dict:
        return {"kind": "mixed", "coherence": self.coherence, "a": _describe(self.a), "b": _describe(self.b)}


def _check_road(name: str, road: Any, speed: float) -> None:
    if not callable(getattr(road, "elevation", None)):
        raise ValueError(f"{name} must have a method elevation(t) -> ndarray [m]; got {type(road).__name__}")
    rs = getattr(road, "speed", None)
    if rs is not None:
        try:
            rs = float(rs)
        except (TypeError, ValueError):
            return
        if not math.isclose(rs, speed, rel_tol=1e-9, abs_tol=1e-12):
            raise ValueError(f"{name}.speed = {rs:g} m/s differs from the track pair's speed = {speed:g} m/s; "
                             "use the same vehicle speed for the road and the rear-wheel delay")


def _describe(road: Any) -> dict:
    d = getattr(road, "describe", None)
    return dict(d()) if callable(d) else {"kind": type(road).__name__}


@dataclass(frozen=True)
class TrackPair:
    """Left and right single-track roads plus the wheelbase delay.

    left, right : roads with ``elevation(t)`` (see module docstring)
    wheelbase : L [m], > 0, front-to-rear axle distance (rear delay L / speed)
    speed : V [m/s], > 0, constant forward speed
    """

    left: Any
    right: Any
    wheelbase: float
    speed: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "wheelbase", v.positive("wheelbase", self.wheelbase, "m"))
        object.__setattr__(self, "speed", v.positive("speed", self.speed, "m/s"))
        _check_road("left", self.left, self.speed)
        _check_road("right", self.right, self.speed)

    # -- constructors ------------------------------------------------------
    @classmethod
    def identical(cls, road, wheelbase: float, speed: float) -> "TrackPair":
        """Same profile under left and right wheels (pure heave/pitch, no roll)."""
        return cls(road, road, wheelbase, speed)

    @classmethod
    def independent(cls, left, right, wheelbase: float, speed: float) -> "TrackPair":
        """Two separate profiles (e.g. two ISO 8608 roads with different seeds: zero coherence)."""
        if left is right:
            raise ValueError("independent() needs two different road objects; use identical() for one")
        return cls(left, right, wheelbase, speed)

    @classmethod
    def coherent(cls, left, other, coherence: float, wheelbase: float, speed: float) -> "TrackPair":
        """Right track with squared coherence ``coherence`` in [0, 1] to the left one.

        ``other`` is an independent realisation with the same spectrum (for an
        ISO road, the same class and speed with another seed). 0 gives
        independent tracks, 1 identical ones (see :class:`MixedRoad`).
        """
        if left is other:
            raise ValueError("coherent() needs an independent second realisation (e.g. another seed)")
        return cls(left, MixedRoad(left, other, coherence), wheelbase, speed)

    @classmethod
    def one_side_bump(cls, wheelbase: float, speed: float, bump=None, side: str = "left",
                      height: float = 0.05, length: float = 2.0, start_time: float = 0.5) -> "TrackPair":
        """A bump under one side only, flat road on the other (excites roll).

        ``bump`` is any road object; if None a :class:`HalfCosineBump` with
        ``height`` [m], ``length`` [m] and ``start_time`` [s] at ``speed`` is
        built (defaults 50 mm, 2 m, 0.5 s: ASSUMPTIONS, the paper gives no
        bump data). ``side`` is ``"left"`` or ``"right"``.
        """
        if bump is None:
            bump = HalfCosineBump(height=height, length=length, speed=speed, start_time=start_time)
        if side == "left":
            return cls(bump, FlatRoad(), wheelbase, speed)
        if side == "right":
            return cls(FlatRoad(), bump, wheelbase, speed)
        raise ValueError(f"side must be 'left' or 'right'; got {side!r}")

    # -- evaluation ----------------------------------------------------------
    @property
    def delay(self) -> float:
        """Rear-wheel delay tau = wheelbase / speed [s]."""
        return self.wheelbase / self.speed

    def _times(self, t):
        t = np.asarray(t, dtype=float)
        return t, np.maximum(t - self.delay, 0.0)

    @staticmethod
    def _rate(road, t):
        f = getattr(road, "elevation_rate", None)
        if callable(f):
            return np.asarray(f(t), dtype=float)
        h = DERIVATIVE_STEP
        return (np.asarray(road.elevation(t + h), dtype=float)
                - np.asarray(road.elevation(t - h), dtype=float)) / (2 * h)

    def elevations(self, t) -> np.ndarray:
        """Road heights under FL, FR, RL, RR [m]: shape (4,) for scalar t, (T, 4) for an array.

        The rear wheels are evaluated on the shifted times t - tau (still a
        uniform grid when t is one, which ISO roads evaluate by FFT) and held
        at elevation(0) where t < tau; identical tracks are evaluated once.
        """
        t = np.asarray(t, dtype=float)
        behind = t < self.delay
        out = np.empty(t.shape + (4,))  # written column by column: no stacked copy
        sides = ((self.left, 0, 2),) if self.right is self.left else ((self.left, 0, 2), (self.right, 1, 3))
        for road, front, rear in sides:
            out[..., front] = road.elevation(t)
            out[..., rear] = road.elevation(t - self.delay)
            out[..., rear][behind] = np.asarray(road.elevation(0.0), dtype=float)
        if self.right is self.left:
            out[..., 1] = out[..., 0]
            out[..., 3] = out[..., 2]
        return out

    def rates(self, t) -> np.ndarray:
        """Road vertical velocities under FL, FR, RL, RR [m/s] (zero for a rear wheel while t < tau)."""
        t, tr = self._times(t)
        behind = np.asarray(t, dtype=float) < self.delay
        rl = np.where(behind, 0.0, self._rate(self.left, tr))
        rr = np.where(behind, 0.0, self._rate(self.right, tr))
        return np.stack([self._rate(self.left, t), self._rate(self.right, t), rl, rr], axis=-1)

    def wheel_inputs(self, t):
        """``(zr, zr_dot)`` for the full car at time(s) ``t`` (shapes (4,) or (T, 4))."""
        return self.elevations(t), self.rates(t)

    __call__ = wheel_inputs

    def describe(self) -> dict:
        """Plain-data description for reports."""
        same = self.left is self.right
        return {"kind": "track pair", "identical_tracks": same, "wheelbase_m": self.wheelbase,
                "speed_m_s": self.speed, "rear_delay_s": self.delay,
                "left": _describe(self.left), "right": _describe(self.right),
                "coherence": "full" if same else "as given (none modelled)"}
