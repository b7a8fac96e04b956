"""ISO 8608 random road: displacement PSD and a harmonic-superposition realisation.

Sources
-------
* ISO 8608:2016, *Mechanical vibration - Road surface profiles - Reporting of
  measured data*: Gd(n) = Gd(n0) (n/n0)^-w, n0 = 0.1 cycles/m, w = 2, one-sided
  spatial displacement PSD in m^3 (m^2 per cycle/m). Class values Gd(n0) are
  the geometric means of each class (A 16e-6 ... H 262144e-6 m^3), not the
  class upper limits (which are twice as large).
* P. Andren, "Power spectral density approximations of longitudinal road
  profiles", Int. J. Vehicle Design 40(1/2/3), 2006: the same single-slope
  form and the change of variable to time, G(f) = Gd(f/V)/V.
* F. Tyan, Y.-F. Hong, S.-H. Tu, W. S. Jeng, "Generation of random road
  profiles", J. Advanced Engineering 4(2), 2009: harmonic superposition
  z(x) = sum_i sqrt(2 Gd(n_i) dn) cos(2 pi n_i x + phi_i), phi_i ~ U[0, 2 pi).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, ClassVar

import numpy as np

from netsus import _validate as v
from netsus.road.base import Road, as_time_array

__all__ = ["ISO8608_GD_N0", "N0", "WAVINESS", "psd_displacement", "psd_temporal", "ISO8608Road"]

#: Geometric-mean Gd(n0) per ISO 8608 class [m^3] (each class spans a factor 2 either side).
ISO8608_GD_N0 = {c: g * 1e-6 for c, g in zip("ABCDEFGH", (16, 64, 256, 1024, 4096, 16384, 65536, 262144))}
#: Reference spatial frequency n0 [cycles/m].
N0 = 0.1
#: Waviness exponent w [-].
WAVINESS = 2.0

_MAX_HARMONICS = 20_000_000
_DIRECT_BLOCK = 1 << 20      # complex exponentials per block in the direct sum
_FFT_MIN_WORK = 1 << 18      # points * harmonics above which a uniform grid goes to the FFT
_GRID_TOL_M = 1e-12          # accepted elevation error from snapping t onto the FFT grid [m]


def _road_class(value: Any) -> str:
    if isinstance(value, str) and value.strip().upper() in ISO8608_GD_N0:
        return value.strip().upper()
    raise ValueError(f"road_class = {value!r} is not allowed: it must be one of the ISO 8608 "
                     "classes A, B, C, D, E, F, G, H (case-insensitive)")


def _positive_array(name: str, value: Any, unit: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or array of numbers (in {unit}); got {value!r}") from None
    bad = ~(np.isfinite(arr) & (arr > 0.0))
    if np.any(bad):
        x = arr.ravel()[int(np.flatnonzero(bad.ravel())[0])]
        raise ValueError(f"{name} = {x!r} {unit} is not allowed: it must be finite and > 0 {unit}")
    return arr


def psd_displacement(n, road_class: str = "B"):
    """ISO 8608 one-sided spatial displacement PSD Gd(n) [m^3].

    Gd(n) = Gd(n0) (n / n0)^-2 with n0 = 0.1 cycles/m and the class's
    geometric-mean Gd(n0) (ISO 8608:2016; Andren 2006, eq. 1 with w = 2).
    ``n`` is the spatial frequency in cycles/m (> 0, number or array);
    ``road_class`` is 'A'..'H' (case-insensitive).
    """
    gd0 = ISO8608_GD_N0[_road_class(road_class)]
    n_arr = _positive_array("n", n, "cycles/m")
    return gd0 * (n_arr / N0) ** (-WAVINESS)


def psd_temporal(f, road_class: str = "B", speed: float = 20.0):
    """One-sided temporal displacement PSD G(f) = Gd(f/V)/V [m^2/Hz] at speed V [m/s].

    Change of variable x = V t, n = f/V, Gd(n) dn = G(f) df (Andren 2006).
    ``f`` in Hz (> 0), ``speed`` in m/s (> 0).
    """
    speed = v.positive("speed", speed, "m/s")
    f_arr = _positive_array("f", f, "Hz")
    return psd_displacement(f_arr / speed, road_class) / speed


@dataclass(frozen=True)
class ISO8608Road(Road):
    """One realisation of an ISO 8608 road, driven at constant ``speed``.

    zr(t) = sum_k a_k cos(2 pi n_k V t + phi_k), a_k = sqrt(2 Gd(n_k) dn)
    (Tyan et al. 2009; Gd from :func:`psd_displacement`).

    Harmonics: n_k = k dn, dn = 1/(V * duration) cycles/m, i.e. temporal
    frequencies f_k = k / duration Hz, for k = floor(f_min duration) ...
    ceil(f_max duration), so [f_min, f_max] Hz is covered. Phases:
    ``np.random.default_rng(seed).uniform(0, 2 pi, K)`` in increasing k.
    The realisation is periodic with period ``duration`` s (it repeats after
    it; defined for every t, also t < 0).

    ``elevation(t)`` is the exact harmonic sum. A uniform time grid
    t0 + j h whose step h is a rational fraction of ``duration`` (any
    fs * duration that is a whole number, e.g. 1000 Hz over 200 s) is
    evaluated by one inverse FFT (folding k mod N is exact, no aliasing
    error); other times by the direct sum in blocks.

    Parameters: ``road_class`` 'A'..'H'; ``speed`` V [m/s] > 0; ``duration``
    [s] >= 1/f_min; ``seed`` int >= 0; ``f_min`` > 0 and ``f_max`` > f_min [Hz].
    """

    road_class: str = "B"
    speed: float = 20.0
    duration: float = 200.0
    seed: int = 0
    f_min: float = 0.5
    f_max: float = 25.0

    harmonic_index: np.ndarray = field(init=False, repr=False, compare=False)
    spatial_frequencies: np.ndarray = field(init=False, repr=False, compare=False)
    amplitudes: np.ndarray = field(init=False, repr=False, compare=False)
    phases: np.ndarray = field(init=False, repr=False, compare=False)

    kind: ClassVar[str] = "iso8608"

    def __post_init__(self) -> None:
        cls = _road_class(self.road_class)
        speed = v.positive("speed", self.speed, "m/s")
        duration = v.positive("duration", self.duration, "s")
        seed = self.seed
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f"seed = {seed!r} is not allowed: it must be an integer >= 0")
        f_min = v.positive("f_min", self.f_min, "Hz")
        f_max = v.positive("f_max", self.f_max, "Hz")
        if f_max <= f_min:
            raise ValueError(f"f_max = {f_max:.6g} Hz is not allowed: it must be > f_min = {f_min:.6g} Hz")
        k_min = math.floor(f_min * duration)
        k_max = math.ceil(f_max * duration)
        if k_min < 1:
            raise ValueError(
                f"duration = {duration:.6g} s is too short for f_min = {f_min:.6g} Hz: harmonics are "
                f"spaced 1/duration Hz, so duration must be >= 1/f_min = {1.0 / f_min:.6g} s")
        if k_max - k_min + 1 > _MAX_HARMONICS:
            raise ValueError(
                f"duration = {duration:.6g} s gives {k_max - k_min + 1} harmonics over "
                f"[{f_min:.6g}, {f_max:.6g}] Hz; at most {_MAX_HARMONICS} are allowed")
        k = np.arange(k_min, k_max + 1, dtype=np.int64)
        dn = 1.0 / (speed * duration)
        n = k * dn
        amp = np.sqrt(2.0 * psd_displacement(n, cls) * dn)
        phi = np.random.default_rng(int(seed)).uniform(0.0, 2.0 * np.pi, size=k.size)
        for name, val in (("road_class", cls), ("speed", speed), ("duration", duration),
                          ("seed", int(seed)), ("f_min", f_min), ("f_max", f_max),
                          ("harmonic_index", k), ("spatial_frequencies", n),
                          ("amplitudes", amp), ("phases", phi)):
            if isinstance(val, np.ndarray):
                val.setflags(write=False)
            object.__setattr__(self, name, val)

    # -- derived quantities -------------------------------------------------
    @property
    def frequencies_hz(self) -> np.ndarray:
        """Temporal harmonic frequencies f_k = n_k V = k / duration [Hz]."""
        return self.harmonic_index / self.duration

    @property
    def spacing(self) -> float:
        """Spatial frequency step dn = 1/(V duration) [cycles/m]."""
        return 1.0 / (self.speed * self.duration)

    @property
    def rms(self) -> float:
        """Exact RMS of the realisation over one period, sqrt(sum a_k^2 / 2) [m]."""
        return float(np.sqrt(0.5 * np.sum(self.amplitudes ** 2)))

    @property
    def _slope_bound(self) -> float:
        """Upper bound of |dz/dt|, sum a_k 2 pi f_k [m/s]."""
        return float(np.sum(self.amplitudes * 2.0 * np.pi * self.frequencies_hz))

    # -- evaluation -----------------------------------------------------------
    def elevation(self, t: Any) -> np.ndarray:
        t = as_time_array(t)
        flat = t.ravel()
        if flat.size == 0:
            return np.zeros(t.shape)
        plan = None
        if flat.size * self.harmonic_index.size >= _FFT_MIN_WORK:
            plan = self._fft_plan(flat)
        z = self._sum_fft(flat, *plan) if plan is not None else self._sum_direct(flat)
        return z.reshape(t.shape)

    def _sum_direct(self, t: np.ndarray) -> np.ndarray:
        """Exact sum at arbitrary t: exp(2 pi i k u) = exp(2 pi i (k0 + B b) u) exp(2 pi i r u).

        With k = k0 + B b + r (0 <= r < B), sum_k c_k e^{2 pi i k u} =
        sum_b E_b(u) sum_r C[b, r] e_r(u): 2 sqrt(K) complex exponentials per
        point and one matrix product, instead of K cosines. u = t/duration mod 1.
        """
        k = self.harmonic_index
        n_h = k.size
        width = max(1, int(math.isqrt(n_h)))
        n_blocks = -(-n_h // width)
        coef = np.zeros(n_blocks * width, dtype=complex)
        coef[:n_h] = self.amplitudes * np.exp(1j * self.phases)
        coef = coef.reshape(n_blocks, width)
        r = np.arange(width, dtype=float)
        base = (int(k[0]) + width * np.arange(n_blocks)).astype(float)
        u = np.mod(t / self.duration, 1.0)          # the sum has period `duration`
        out = np.empty(t.size)
        cols = max(1, _DIRECT_BLOCK // (n_blocks + width))
        for s in range(0, t.size, cols):
            us = u[s:s + cols]
            e_r = np.exp(2j * np.pi * np.mod(np.outer(r, us), 1.0))        # (width, m)
            e_b = np.exp(2j * np.pi * np.mod(np.outer(base, us), 1.0))     # (n_blocks, m)
            out[s:s + cols] = np.einsum("bm,bm->m", e_b, coef @ e_r).real
        return out

    def _fft_plan(self, t: np.ndarray):
        """(t0, p, N) if t = t0 + j p duration / N (to rounding), else None."""
        m = t.size
        if m < 2:
            return None
        t0 = float(t[0])
        h = (float(t[-1]) - t0) / (m - 1)
        if not h > 0.0:
            return None
        ratio = Fraction(h / self.duration).limit_denominator(4 * m + 65536)
        p, n_fft = ratio.numerator, ratio.denominator
        if p == 0:
            return None
        h_grid = p * self.duration / n_fft
        g = np.arange(m, dtype=float)  # t0 + j h_grid - t, in place (one temporary, not four)
        g *= h_grid
        g += t0
        g -= t
        dev = max(float(g.max()), -float(g.min()))
        scale = max(abs(t0), abs(float(t[-1])), self.duration)
        tol = max(8.0 * np.finfo(float).eps * scale, _GRID_TOL_M / max(self._slope_bound, 1e-300))
        return (t0, p, n_fft) if dev <= tol else None

    def _sum_fft(self, t: np.ndarray, t0: float, p: int, n_fft: int) -> np.ndarray:
        """z(t0 + j p duration / N) by one inverse real FFT of length N.

        With c_k the harmonic's complex amplitude at t0 and s = k mod N its slot,
        z_j = Re sum_k c_k w^(k j p) (w = exp(2 pi i / N)) = sum_m H_m w^(m j p), where the
        Hermitian spectrum is H_m = (S_m + conj(S_(N-m))) / 2 and S_m = sum_(s=m) c_k. The
        inverse real FFT reads only m = 0 .. N/2: each c_k adds c_k / 2 to H_s when s <= N/2
        and conj(c_k) / 2 to H_(N-s) when N - s <= N/2 (s = 0 adds both, to H_0).
        """
        k = self.harmonic_index
        shift = np.mod(k * (t0 / self.duration), 1.0)   # phase of each harmonic at t0, in cycles
        c = 0.5 * self.amplitudes * np.exp(1j * (self.phases + 2.0 * np.pi * shift))
        slot = k % n_fft                                   # exp(2 pi i k m / N) is N-periodic in k
        half = n_fft // 2
        lo = slot <= half
        hi = (n_fft - slot <= half) | (slot == 0)
        idx = np.concatenate([slot[lo], (n_fft - slot[hi]) % n_fft])
        val = np.concatenate([c[lo], np.conj(c[hi])])
        spec = np.zeros(half + 1, dtype=complex)
        np.add.at(spec, idx, val)
        zgrid = np.fft.irfft(spec, n=n_fft, norm="forward")  # no 1/N: z_j = sum_m H_m w^(m j)
        if p == 1:  # consecutive grid points: the grid itself, repeated cyclically past one period
            return zgrid[:t.size] if t.size <= n_fft else np.resize(zgrid, t.size)
        idx = (p * np.arange(t.size, dtype=np.int64)) % n_fft
        return zgrid[idx]

    def describe(self) -> dict:
        return {"kind": self.kind, "road_class": self.road_class, "speed": self.speed,
                "duration": self.duration, "seed": self.seed, "f_min": self.f_min,
                "f_max": self.f_max, "gd_n0": ISO8608_GD_N0[self.road_class], "n0": N0,
                "waviness": WAVINESS, "n_harmonics": int(self.harmonic_index.size),
                "spacing": self.spacing, "f_low": float(self.frequencies_hz[0]),
                "f_high": float(self.frequencies_hz[-1]), "rms": self.rms,
                "units": {"speed": "m/s", "duration": "s", "f_min": "Hz", "f_max": "Hz",
                          "gd_n0": "m^3", "n0": "cycles/m", "spacing": "cycles/m",
                          "f_low": "Hz", "f_high": "Hz", "rms": "m"},
                "source": "ISO 8608:2016 geometric-mean class PSD, harmonic superposition "
                          "(Tyan et al. 2009); periodic with period `duration`"}
