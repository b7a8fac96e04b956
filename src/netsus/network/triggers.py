"""Event triggers evaluated at the sensor node every sample period h.

All triggers act on the scalar sampled measurement y_l = y(l h) (the
accelerometer) and the last transmitted value y(i_k h); the error is
e_l = y(i_k h) - y(l h) (eq. 6). The first sample is always sent (the
register is empty). With a scalar output the weight Omega of eq. (5) and
(17) cancels out of every condition below (``paper-audit.md``); it is
accepted and stored for completeness.

* :class:`PeriodicTrigger`: every sample is sent (time-triggered).
* :class:`RelativeTrigger`: the "traditional" static relative trigger of
  the paper's cases 2-3 (Peng and Han, IEEE TAC 2013, ref. [16];
  Yue, Tian, Han, IEEE TAC 2013): send when
  ``e_l' Omega e_l > eps^2 y_l' Omega y_l``; optionally also after
  ``max_interval`` without a transmission.
* :class:`IntegralTrigger`: the paper's integral trigger, eq. (5)-(7): send
  when ``int e' Omega e > eps^2 int (.)' Omega (.)`` over a window of length
  ``h_M``, and always when ``h_M`` has passed since the last transmission.
  All integrands are piecewise constant over a sample period (sampled and
  held), so each integral is ``h`` times a sum over the samples in the
  window. The paper leaves two things open; they are named options:

  ``window``
     ``"since_last"`` (default): the window restarts at each transmission,
     i.e. it covers the samples i_k+1 .. l (at most h_M/h of them). This is
     the form of the integral triggers the paper cites (Mousavi, Ghodrat,
     Marquez, ref. [17]) and the only reading in which e(t) of eq. (6) is
     defined over the whole window. ``"sliding"``: the last h_M/h samples,
     whatever transmissions happened in between (the literal
     ``[t - h_M, t]`` of eq. 5), with e recorded as it was at each sample
     (zero at a transmission).
  ``rhs``
     ``"samples"`` (default): ``eps^2 h sum_m y_m' Omega y_m`` over the window,
     the integral of the sampled measurement. ``"current"``: eq. (5) read
     literally, whose integrand ``y((i_k + j) h)`` does not depend on the
     integration variable: ``eps^2 |window| y_l' Omega y_l``. ``"held"``:
     eq. (17)-(18) with zeta = e + y(t - eta) = y(i_k h), the held
     transmitted value (eq. 14): ``eps^2 h sum_m zeta_m' Omega zeta_m``.

* :class:`DynamicTrigger`: Girard's dynamic trigger (IEEE TAC 2015) in the
  discrete form of Dolk, Borgers, Heemels (IEEE TAC 2017): an internal
  variable ``v_{l+1} = lambda v_l + (sigma y_l^2 - e_l^2) h`` (clipped at 0),
  and a transmission when ``v_l + theta (sigma y_l^2 - e_l^2) h < 0``. The
  internal variable is updated after the decision with the error after it
  (e_l = 0 if the sample was sent), the usual form.

Encoding for the compiled kernel: ``kind_code`` and ``params()``.
"""
from __future__ import annotations

from dataclasses import dataclass

from .. import _validate as v

__all__ = ["Trigger", "PeriodicTrigger", "RelativeTrigger", "IntegralTrigger", "DynamicTrigger",
           "trigger_from_dict", "KIND_PERIODIC", "KIND_RELATIVE", "KIND_INTEGRAL", "KIND_DYNAMIC"]

KIND_PERIODIC, KIND_RELATIVE, KIND_INTEGRAL, KIND_DYNAMIC = 0, 1, 2, 3
WINDOWS = {"since_last": 0, "sliding": 1}
RHS = {"samples": 0, "current": 1, "held": 2}


class Trigger:
    """Interface: a trigger is plain data; the sensor node evaluates it.

    Subclasses give ``kind_code`` and ``params(h) -> dict`` of numbers for the
    kernel (``eps2``, ``omega``, ``window_samples``, ``force_samples``,
    ``window_mode``, ``rhs_mode``, ``lam``, ``theta``).
    """
    kind_code: int = -1
    label: str = "trigger"

    def params(self, sample_period: float) -> dict:
        raise NotImplementedError

    def describe(self) -> dict:
        raise NotImplementedError


def _force_samples(name: str, interval: float | None, h: float) -> int:
    """Samples after which a transmission is forced (0 = never)."""
    if interval is None:
        return 0
    if interval < h:
        raise ValueError(f"{name} = {interval:.6g} s must be >= the sample period h = {h:.6g} s")
    return int(interval / h + 1e-9)


def _base(**kw) -> dict:
    d = {"eps2": 0.0, "omega": 1.0, "window_samples": 1, "force_samples": 0,
         "window_mode": 0, "rhs_mode": 0, "lam": 0.0, "theta": 0.0}
    d.update(kw)
    return d


@dataclass(frozen=True)
class PeriodicTrigger(Trigger):
    """Send every sample (transmission rate 1)."""
    kind_code = KIND_PERIODIC
    label = "periodic"

    def params(self, sample_period):
        return _base()

    def describe(self):
        return {"kind": "periodic"}


@dataclass(frozen=True)
class RelativeTrigger(Trigger):
    """Traditional relative trigger: send if e'Omega e > eps^2 y'Omega y (ref. [16]).

    Parameters
    ----------
    epsilon : threshold eps in (0, 1); the paper's Table II gives eps^2 = 0.1
    omega : weight Omega > 0 (cancels for a scalar output)
    max_interval : optional forced transmission after this time [s], >= h
    """
    epsilon: float = 0.1 ** 0.5
    omega: float = 1.0
    max_interval: float | None = None
    kind_code = KIND_RELATIVE
    label = "relative"

    def __post_init__(self):
        v.in_range("epsilon", self.epsilon, 0.0, 1.0, "(dimensionless)", lo_open=True, hi_open=True)
        v.positive("omega", self.omega, "(weight)")
        if self.max_interval is not None:
            v.positive("max_interval", self.max_interval, "s")

    def params(self, sample_period):
        return _base(eps2=self.epsilon ** 2, omega=self.omega,
                     force_samples=_force_samples("max_interval", self.max_interval, sample_period))

    def describe(self):
        return {"kind": "relative", "epsilon": self.epsilon, "omega": self.omega,
                "max_interval": self.max_interval}


@dataclass(frozen=True)
class IntegralTrigger(Trigger):
    """The paper's integral event trigger, eq. (5)-(7) (see the module docstring).

    Parameters
    ----------
    epsilon : eps in (0, 1); Table II: eps^2 = 0.1
    max_interval : h_M [s], >= h; Table II: 1 s. Window length and forced transmission.
    omega : Omega > 0 (cancels for a scalar output)
    window : "since_last" (default) or "sliding"
    rhs : "samples" (default), "current" (eq. 5 literal) or "held" (eq. 17)
    """
    epsilon: float = 0.1 ** 0.5
    max_interval: float = 1.0
    omega: float = 1.0
    window: str = "since_last"
    rhs: str = "samples"
    kind_code = KIND_INTEGRAL
    label = "integral"

    def __post_init__(self):
        v.in_range("epsilon", self.epsilon, 0.0, 1.0, "(dimensionless)", lo_open=True, hi_open=True)
        v.positive("max_interval (h_M)", self.max_interval, "s")
        v.positive("omega", self.omega, "(weight)")
        if self.window not in WINDOWS:
            raise ValueError(f"integral trigger window = {self.window!r} unknown; allowed: {sorted(WINDOWS)}")
        if self.rhs not in RHS:
            raise ValueError(f"integral trigger rhs = {self.rhs!r} unknown; allowed: {sorted(RHS)}")

    def params(self, sample_period):
        n = _force_samples("max_interval (h_M)", self.max_interval, sample_period)
        return _base(eps2=self.epsilon ** 2, omega=self.omega, window_samples=n, force_samples=n,
                     window_mode=WINDOWS[self.window], rhs_mode=RHS[self.rhs])

    def describe(self):
        return {"kind": "integral", "epsilon": self.epsilon, "max_interval": self.max_interval,
                "omega": self.omega, "window": self.window, "rhs": self.rhs}


@dataclass(frozen=True)
class DynamicTrigger(Trigger):
    """Dynamic (integral-type) trigger with an internal variable (Girard 2015; Dolk et al. 2017).

    v_{l+1} = max(0, lambda v_l + h (sigma y_l^2 - e_l^2)); send when
    v_l + theta h (sigma y_l^2 - e_l^2) < 0 (before the update), with sigma = eps^2.
    With theta -> infinity it reduces to the relative trigger. With ``theta >= 1`` (any ``lam``) each step of
    the internal variable grows it by at most ``h (sigma y_l^2 - e_l^2)``, clipped or not, so
    ``sum (e^2 - sigma y^2) <= 0`` over every horizon (sent samples included): the constraint the time-stamped
    receiver's dynamic trigger proof uses (:mod:`netsus.control.trigger_certificate`, ``trigger = "dynamic"``).
    With ``theta < 1`` the same sum holds with ``sigma / theta`` in place of ``sigma``
    (:func:`netsus.control.trigger_certificate.dynamic_proof_epsilon`).

    Parameters
    ----------
    epsilon : eps in (0, 1), sigma = eps^2
    lam : decay lambda in [0, 1) per sample
    theta : theta > 0
    max_interval : optional forced transmission [s]
    """
    epsilon: float = 0.1 ** 0.5
    lam: float = 0.9
    theta: float = 10.0
    max_interval: float | None = None
    kind_code = KIND_DYNAMIC
    label = "dynamic"

    def __post_init__(self):
        v.in_range("epsilon", self.epsilon, 0.0, 1.0, "(dimensionless)", lo_open=True, hi_open=True)
        v.in_range("lam", self.lam, 0.0, 1.0, "(per sample)", hi_open=True)
        v.positive("theta", self.theta, "(dimensionless)")
        if self.max_interval is not None:
            v.positive("max_interval", self.max_interval, "s")

    def params(self, sample_period):
        return _base(eps2=self.epsilon ** 2, lam=self.lam, theta=self.theta,
                     force_samples=_force_samples("max_interval", self.max_interval, sample_period))

    def describe(self):
        return {"kind": "dynamic", "epsilon": self.epsilon, "lam": self.lam, "theta": self.theta,
                "max_interval": self.max_interval}


def trigger_from_dict(d: dict) -> Trigger:
    """Build a trigger from ``{"kind": ..., **params}``."""
    d = dict(d)
    kind = d.pop("kind", None)
    kinds = {"periodic": PeriodicTrigger, "relative": RelativeTrigger, "traditional": RelativeTrigger,
             "integral": IntegralTrigger, "dynamic": DynamicTrigger}
    if kind not in kinds:
        raise ValueError(f"trigger kind {kind!r} unknown; allowed: {sorted(kinds)}")
    if "epsilon2" in d:
        d["epsilon"] = float(d.pop("epsilon2")) ** 0.5
    try:
        return kinds[kind](**d)
    except TypeError as exc:
        raise ValueError(f"trigger {kind!r}: {exc}") from None
