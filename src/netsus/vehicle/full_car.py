"""Non-linear 7-DOF full-vehicle ride model (the open stand-in for CarSim).

The paper (Section IV) validates four decoupled quarter-car controllers on a
non-linear CarSim model of the Goka 650 buggy. CarSim is closed, so netsus
uses the usual open replacement (design/references.md, "Full vehicle"): a
rigid sprung body with heave, pitch and roll on four independent corner
suspensions, each with one wheel that moves vertically.

Coordinates and sign convention (ISO 8855, stated once, used everywhere)
-----------------------------------------------------------------------
* Axes: x forward, y left, z up, right handed, origin at the sprung-mass
  centre of gravity (CG).
* ``z`` heave of the CG [m], positive up.
* ``theta`` pitch [rad], right-handed about +y, so **positive = nose down**.
* ``phi`` roll [rad], right-handed about +x, so **positive = left side up**
  (body rolls towards the right).
* Corners, in this order everywhere: ``FL, FR, RL, RR`` (index 0..3). Corner
  ``i`` sits at ``x_i`` (+forward of the CG) and ``y_i`` (+left)::

      FL: ( a, +t_f/2)   FR: ( a, -t_f/2)   RL: (-b, +t_r/2)   RR: (-b, -t_r/2)

  with ``a`` the CG-to-front-axle distance and ``b = L - a``.
* Corner body height (small angles, sin x = x, cos x = 1)::

      z_c,i = z - x_i theta + y_i phi

* ``zu_i`` wheel (unsprung mass) heave [m], positive up; ``zr_i`` road height
  under wheel ``i`` [m], positive up.
* Suspension deflection ``d_i = z_c,i - zu_i`` [m]: **positive = extension
  (rebound)**, the same sign as the quarter car's ``x1 = zs - zu``.
* Actuator force ``u_i`` [N] acts between body and wheel at corner ``i``;
  positive pushes them apart (up on the body, down on the wheel), as in the
  quarter car (eq. 1-2).

All displacements are measured **from the static equilibrium on a flat road**
(``zr = 0``): ``x = 0`` is the loaded rest position. Gravity therefore only
enters through the static preloads: the static suspension force at corner
``i`` is ``F0_i`` (front ``M g b / (2L)``, rear ``M g a / (2L)``, CG on the
centre line) and the static tyre load is ``N0_i = F0_i + m_u,i g``
(:func:`static_tyre_loads`). Spring, bump-stop and anti-roll-bar forces below
are changes from those preloads.

Equations of motion
-------------------
Force of suspension ``i`` on the body, change from static (up positive)::

    dF_i = - f_k,i(d_i) - f_c,i(d_i') - f_bs(d_i) - f_arb,i + F_act,i

* spring: ``f_k(d) = k_s d + k_s3 d^3`` (``k_s3 >= 0`` progressive, optional);
* damper: ``f_c(v) = c_reb v`` for ``v > 0`` (rebound, extension) and
  ``c_comp v`` for ``v <= 0`` (compression), with
  ``c_reb = 2 r c_s / (1 + r)``, ``c_comp = 2 c_s / (1 + r)``; ``r`` is
  ``damper_rebound_ratio`` (``r = 1``: linear). The mean of the two slopes
  is ``c_s``, which the linearisation uses;
* bump stop (optional): with ``e = |d| - travel_limit > 0``,
  ``f_bs = sign(d) (k_bs e + k_bs3 e^3)``, zero inside the travel;
* anti-roll bar of an axle (optional), rate ``k_arb`` [N/m] per metre of
  left-right deflection difference: ``f_arb,L = k_arb (d_L - d_R)``,
  ``f_arb,R = -k_arb (d_L - d_R)``; it adds the roll stiffness
  ``k_arb t^2`` [N m/rad] of that axle;
* actuator: ``F_act = sat(u)``, ``|sat(u)| <= actuator_force_limit``, or,
  with a finite ``actuator_bandwidth`` f_a [Hz], the first-order lag
  ``F_act' = 2 pi f_a (sat(u) - F_act)`` (four extra states).

Tyre (point contact, vertical only, can lift off)::

    N_i = max(0, N0_i - k_t (zu_i - zr_i) - c_t (zu_i' - zr_i'))

Body and wheels (Newton-Euler about the CG, small angles)::

    M       z''     =  sum_i dF_i
    I_yy    theta'' = -sum_i x_i dF_i
    I_xx    phi''   =  sum_i y_i dF_i
    m_u,i   zu_i''  = (N_i - N0_i) - dF_i

Neglected: products of inertia (I_xz), suspension kinematics (roll/pitch
centres, motion ratios: all rates are wheel rates), longitudinal and lateral
dynamics (no braking, cornering, CG height has no effect), tyre enveloping
and contact-patch filtering, wheel spin and camber, large angles, body
flexibility, seat and occupant dynamics, actuator hydraulics beyond a
first-order lag.

State layout (n = 14, or 18 with a finite actuator bandwidth)::

    x = [z, theta, phi, zu_FL, zu_FR, zu_RL, zu_RR,            # 0..6
         z', theta', phi', zu_FL', zu_FR', zu_RL', zu_RR',     # 7..13
         (F_act_FL, F_act_FR, F_act_RL, F_act_RR)]             # 14..17

Inputs: ``u`` (4,) actuator commands [N]; ``zr`` (4,) road heights [m];
``zr_dot`` (4,) road vertical velocities [m/s], all in corner order.

Sources: the 7-DOF ride model is textbook (e.g. T. D. Gillespie,
*Fundamentals of Vehicle Dynamics*, SAE 1992, ch. 5; the full-car models of
the active-suspension literature); the element list follows
/work/shared/design/references.md ("Full vehicle"). The quarter-car sign
conventions follow eq. (1)-(2) of the paper (``netsus.vehicle.quarter_car``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numba
import numpy as np

from .. import _validate as v
from .quarter_car import GRAVITY

__all__ = [
    "FullCarParams", "CORNERS", "N_BODY_STATES", "state_size", "state_names",
    "corner_positions", "static_suspension_forces", "static_tyre_loads",
    "linear_matrices", "make_rhs", "rhs_py", "corner_outputs", "CornerOutputs",
    "simulate", "full_car",
]

CORNERS = ("FL", "FR", "RL", "RR")
N_BODY_STATES = 14  # 7 positions + 7 velocities

# --------------------------------------------------------------------------
# parameters
# --------------------------------------------------------------------------
_UNITS = {
    "sprung_mass": "kg", "pitch_inertia": "kg m^2", "roll_inertia": "kg m^2",
    "wheelbase": "m", "cg_to_front_axle": "m", "track_front": "m", "track_rear": "m",
    "unsprung_mass_front": "kg", "unsprung_mass_rear": "kg",
    "suspension_stiffness_front": "N/m", "suspension_stiffness_rear": "N/m",
    "suspension_damping_front": "N s/m", "suspension_damping_rear": "N s/m",
    "tyre_stiffness_front": "N/m", "tyre_stiffness_rear": "N/m",
    "tyre_damping_front": "N s/m", "tyre_damping_rear": "N s/m",
    "spring_cubic_front": "N/m^3", "spring_cubic_rear": "N/m^3",
    "damper_rebound_ratio": "-", "anti_roll_bar_front": "N/m", "anti_roll_bar_rear": "N/m",
    "travel_limit": "m", "bump_stop_stiffness": "N/m", "bump_stop_cubic": "N/m^3",
    "actuator_force_limit": "N", "actuator_bandwidth": "Hz",
}
_POSITIVE = ("sprung_mass", "pitch_inertia", "roll_inertia", "wheelbase", "track_front",
             "track_rear", "unsprung_mass_front", "unsprung_mass_rear",
             "suspension_stiffness_front", "suspension_stiffness_rear",
             "tyre_stiffness_front", "tyre_stiffness_rear", "damper_rebound_ratio", "travel_limit")
_NONNEGATIVE = ("suspension_damping_front", "suspension_damping_rear", "tyre_damping_front",
                "tyre_damping_rear", "spring_cubic_front", "spring_cubic_rear",
                "anti_roll_bar_front", "anti_roll_bar_rear", "bump_stop_stiffness",
                "bump_stop_cubic")
_POSITIVE_OR_INF = ("actuator_force_limit", "actuator_bandwidth")


@dataclass(frozen=True)
class FullCarParams:
    """Parameters of the 7-DOF full-car ride model (SI units; see the module docstring).

    Rates are wheel rates (per corner, at the wheel centre). ``*_front``
    applies to FL and FR, ``*_rear`` to RL and RR.

    Parameters
    ----------
    sprung_mass : M [kg], > 0, the whole sprung body
    pitch_inertia : I_yy [kg m^2] about the CG, > 0
    roll_inertia : I_xx [kg m^2] about the CG, > 0
    wheelbase : L [m], > 0
    cg_to_front_axle : a [m], 0 < a < L (CG strictly inside the wheelbase)
    track_front, track_rear : t_f, t_r [m], > 0
    unsprung_mass_front, unsprung_mass_rear : m_u per wheel [kg], > 0
    suspension_stiffness_front/rear : k_s [N/m], > 0
    suspension_damping_front/rear : c_s [N s/m], >= 0 (mean of rebound and compression)
    tyre_stiffness_front/rear : k_t [N/m], > 0
    tyre_damping_front/rear : c_t [N s/m], >= 0
    spring_cubic_front/rear : k_s3 [N/m^3], >= 0; 0 = linear spring
    damper_rebound_ratio : r = c_reb / c_comp [-], > 0; 1 = symmetric damper
    anti_roll_bar_front/rear : k_arb [N/m], >= 0; 0 = no bar
    travel_limit : suspension travel either side of static [m], > 0 (paper: 0.060)
    bump_stop_stiffness : k_bs [N/m], >= 0, linear part beyond the travel limit
    bump_stop_cubic : k_bs3 [N/m^3], >= 0, progressive part beyond the travel limit
    actuator_force_limit : |u| bound [N], > 0 or ``inf`` (no limit)
    actuator_bandwidth : first-order lag corner frequency [Hz], > 0 or ``inf`` (ideal)
    tyre_liftoff : if True the tyre force is clipped at zero (cannot pull)
    bump_stops : if True the bump stops act beyond ``travel_limit``
    name : label for reports
    """

    sprung_mass: float
    pitch_inertia: float
    roll_inertia: float
    wheelbase: float
    cg_to_front_axle: float
    track_front: float
    track_rear: float
    unsprung_mass_front: float
    unsprung_mass_rear: float
    suspension_stiffness_front: float
    suspension_stiffness_rear: float
    suspension_damping_front: float
    suspension_damping_rear: float
    tyre_stiffness_front: float
    tyre_stiffness_rear: float
    tyre_damping_front: float = 0.0
    tyre_damping_rear: float = 0.0
    spring_cubic_front: float = 0.0
    spring_cubic_rear: float = 0.0
    damper_rebound_ratio: float = 1.0
    anti_roll_bar_front: float = 0.0
    anti_roll_bar_rear: float = 0.0
    travel_limit: float = 0.060
    bump_stop_stiffness: float = 2.0e5
    bump_stop_cubic: float = 1.0e9
    actuator_force_limit: float = math.inf
    actuator_bandwidth: float = math.inf
    tyre_liftoff: bool = True
    bump_stops: bool = True
    name: str = field(default="full car")

    def __post_init__(self) -> None:
        for key in _POSITIVE:
            object.__setattr__(self, key, v.positive(key, getattr(self, key), _UNITS[key]))
        for key in _NONNEGATIVE:
            object.__setattr__(self, key, v.nonnegative(key, getattr(self, key), _UNITS[key]))
        for key in _POSITIVE_OR_INF:
            val = getattr(self, key)
            if val is None or (isinstance(val, (int, float)) and math.isinf(val) and val > 0):
                object.__setattr__(self, key, math.inf)
            else:
                object.__setattr__(self, key, v.positive(key, val, _UNITS[key]))
        L = self.wheelbase
        object.__setattr__(self, "cg_to_front_axle", v.in_range(
            "cg_to_front_axle", self.cg_to_front_axle, 0.0, L, "m", lo_open=True, hi_open=True))
        for key in ("tyre_liftoff", "bump_stops"):
            val = getattr(self, key)
            if not isinstance(val, (bool, np.bool_)):
                raise ValueError(f"{key} must be True or False; got {val!r}")
            object.__setattr__(self, key, bool(val))

    # -- derived geometry --------------------------------------------------
    @property
    def cg_to_rear_axle(self) -> float:
        """b = L - a [m]."""
        return self.wheelbase - self.cg_to_front_axle

    @property
    def has_actuator_lag(self) -> bool:
        """True when the actuator bandwidth is finite (4 extra states)."""
        return math.isfinite(self.actuator_bandwidth)

    @property
    def unsprung_masses(self) -> np.ndarray:
        """m_u per corner (FL, FR, RL, RR) [kg]."""
        return _pair(self.unsprung_mass_front, self.unsprung_mass_rear)

    @property
    def corner_sprung_masses(self) -> np.ndarray:
        """Static share of the sprung mass per corner, F0_i / g [kg]: M b/(2L) front, M a/(2L) rear."""
        return static_suspension_forces(self) / GRAVITY

    @property
    def total_mass(self) -> float:
        """M + sum of the four unsprung masses [kg]."""
        return self.sprung_mass + 2 * (self.unsprung_mass_front + self.unsprung_mass_rear)

    def replace(self, **changes) -> "FullCarParams":
        """Return a copy with some fields changed (validated again)."""
        data = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(data)
        if unknown:
            raise ValueError(f"unknown full-car parameter(s) {sorted(unknown)}; allowed: {sorted(data)}")
        data.update(changes)
        return FullCarParams(**data)

    def linear(self) -> "FullCarParams":
        """Copy with every non-linear element switched off (the model of :func:`linear_matrices`)."""
        return self.replace(tyre_liftoff=False, bump_stops=False, spring_cubic_front=0.0,
                            spring_cubic_rear=0.0, damper_rebound_ratio=1.0,
                            actuator_force_limit=math.inf)


def _pair(front: float, rear: float) -> np.ndarray:
    return np.array([front, front, rear, rear], dtype=float)


def state_size(params: FullCarParams) -> int:
    """Number of states: 14, or 18 with a finite actuator bandwidth."""
    return N_BODY_STATES + (4 if params.has_actuator_lag else 0)


def state_names(params: FullCarParams) -> list[str]:
    """Names of the states in the layout of the module docstring."""
    pos = ["z", "theta", "phi"] + [f"zu_{c}" for c in CORNERS]
    names = pos + [p + "_dot" for p in pos]
    if params.has_actuator_lag:
        names += [f"F_act_{c}" for c in CORNERS]
    return names


def corner_positions(params: FullCarParams) -> tuple[np.ndarray, np.ndarray]:
    """(x_i, y_i) of the corners FL, FR, RL, RR relative to the CG [m] (x +forward, y +left)."""
    a, b = params.cg_to_front_axle, params.cg_to_rear_axle
    tf, tr = params.track_front, params.track_rear
    return (np.array([a, a, -b, -b]), np.array([tf / 2, -tf / 2, tr / 2, -tr / 2]))


def static_suspension_forces(params: FullCarParams) -> np.ndarray:
    """Static suspension force F0_i on the body per corner [N].

    Front ``M g b / (2L)``, rear ``M g a / (2L)``: the moment balance about
    the CG with the CG on the centre line and equal left/right corner
    weights (the four-support problem is statically indeterminate; equal
    left/right loads is the assumption of a set-up, symmetric car).
    """
    M, L = params.sprung_mass, params.wheelbase
    a, b = params.cg_to_front_axle, params.cg_to_rear_axle
    return _pair(M * GRAVITY * b / (2 * L), M * GRAVITY * a / (2 * L))


def static_tyre_loads(params: FullCarParams) -> np.ndarray:
    """Static vertical tyre loads N0_i = F0_i + m_u,i g per corner (FL, FR, RL, RR) [N].

    Their sum is the total weight ``(M + sum m_u) g``.
    """
    return static_suspension_forces(params) + params.unsprung_masses * GRAVITY


# --------------------------------------------------------------------------
# packed parameters for the compiled right-hand side
# --------------------------------------------------------------------------
# scalar slots
_P_M, _P_IYY, _P_IXX, _P_TRAVEL, _P_KBS, _P_KBS3, _P_UMAX, _P_OMEGA, _P_LIFTOFF, _P_BUMP, \
    _P_ARB_F, _P_ARB_R = range(12)
# per-corner blocks of 4
_P_X, _P_Y, _P_MU, _P_KS, _P_KS3, _P_CCOMP, _P_CREB, _P_KT, _P_CT, _P_N0 = (12 + 4 * k for k in range(10))
# reciprocals of the masses and inertias: the right-hand side multiplies instead of dividing
# (a division on each Runge-Kutta stage's critical path; about 2-3 % of the full-car kernel)
_P_INV_M, _P_INV_IYY, _P_INV_IXX = 52, 53, 54
_P_INV_MU = 55
_P_SIZE = 59


def pack_parameters(params: FullCarParams) -> np.ndarray:
    """Flat float64 array of the parameters for :func:`_rhs` (layout in the ``_P_*`` constants)."""
    p = np.zeros(_P_SIZE)
    p[_P_M], p[_P_IYY], p[_P_IXX] = params.sprung_mass, params.pitch_inertia, params.roll_inertia
    p[_P_TRAVEL] = params.travel_limit
    p[_P_KBS], p[_P_KBS3] = params.bump_stop_stiffness, params.bump_stop_cubic
    p[_P_UMAX] = params.actuator_force_limit  # may be inf
    p[_P_OMEGA] = 2 * math.pi * params.actuator_bandwidth if params.has_actuator_lag else 0.0
    p[_P_LIFTOFF] = 1.0 if params.tyre_liftoff else 0.0
    p[_P_BUMP] = 1.0 if params.bump_stops else 0.0
    p[_P_ARB_F], p[_P_ARB_R] = params.anti_roll_bar_front, params.anti_roll_bar_rear
    xs, ys = corner_positions(params)
    r = params.damper_rebound_ratio
    cs = _pair(params.suspension_damping_front, params.suspension_damping_rear)
    blocks = {
        _P_X: xs, _P_Y: ys, _P_MU: params.unsprung_masses,
        _P_KS: _pair(params.suspension_stiffness_front, params.suspension_stiffness_rear),
        _P_KS3: _pair(params.spring_cubic_front, params.spring_cubic_rear),
        _P_CCOMP: 2.0 * cs / (1.0 + r), _P_CREB: 2.0 * r * cs / (1.0 + r),
        _P_KT: _pair(params.tyre_stiffness_front, params.tyre_stiffness_rear),
        _P_CT: _pair(params.tyre_damping_front, params.tyre_damping_rear),
        _P_N0: static_tyre_loads(params),
    }
    for start, vals in blocks.items():
        p[start:start + 4] = vals
    p[_P_INV_M], p[_P_INV_IYY], p[_P_INV_IXX] = 1.0 / p[_P_M], 1.0 / p[_P_IYY], 1.0 / p[_P_IXX]
    p[_P_INV_MU:_P_INV_MU + 4] = 1.0 / p[_P_MU:_P_MU + 4]
    return p


@numba.njit(cache=True, inline="always", error_model="numpy")
def _saturate(u, umax):
    """The actuator force limit: u clipped to [-umax, umax] (umax may be inf)."""
    if u > umax:
        return umax
    if u < -umax:
        return -umax
    return u


@numba.njit(cache=True, error_model="numpy")
def _corner(xi, yi, ks, ks3, c_comp, c_reb, kt, ct, n0, zu, zu_dot, zr, zr_dot, fa,
            z, th, ph, zd, thd, phd, bump, travel, kbs, kbs3, liftoff):
    """One corner on scalars: ``(fa - f, N, d)``, the force on the body without the anti-roll
    bar [N], the tyre load [N] and the deflection d [m].

    Only scalars cross this call (an array argument of an inlined function costs reference
    counting on every call); the caller loads the parameters and keeps the results in registers.
    Not inlined by numba: LLVM inlines the call anyway (same kernel time), and numba-level inlining
    of its 28 call sites made the kernel's compile from an empty cache 9.6 -> 17.6 s.
    """
    d = (z - xi * th + yi * ph) - zu
    v = (zd - xi * thd + yi * phd) - zu_dot
    # asymmetric damper, written without a branch on the sign of v (which is as often + as -,
    # so a branch is mispredicted half the time): c_comp v + (c_reb - c_comp) max(v, 0)
    vpos = v if v > 0.0 else 0.0
    f = ks * d + ks3 * d * d * d + c_comp * v + (c_reb - c_comp) * vpos
    if bump:
        e = abs(d) - travel
        if e > 0.0:
            fb = kbs * e + kbs3 * e * e * e
            f += fb if d > 0.0 else -fb
    n = n0 - kt * (zu - zr) - ct * (zu_dot - zr_dot)
    if liftoff and n < 0.0:
        n = 0.0
    return fa - f, n, d


@numba.njit(cache=True, error_model="numpy")
def _rhs(x, u, zr, zr_dot, p, out):
    """dx/dt of the 7-DOF model into ``out`` (same length as ``x``: 14 or 18).

    Pure scalar/array code (numba ``nopython``): ``x`` state, ``u`` (4)
    actuator commands [N], ``zr``/``zr_dot`` (4) road height [m] / rate
    [m/s], ``p`` from :func:`pack_parameters`.
    """
    _rhs_work(x, u, zr, zr_dot, p, out, np.empty(12))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _rhs_work(x, u, zr, zr_dot, p, out, work):
    """:func:`_rhs` with a caller-supplied work array (12 floats): no allocation in a hot loop.
    On return work[0:4] holds the force changes on the body dF [N], work[4:8] the tyre loads N [N]
    and work[8:12] the deflections d [m] (read by :func:`_write_outputs`).

    The four corners are computed on scalars (:func:`_corner`) and the sums read them from
    registers, not back from ``work``; indexed, never sliced (a slice is a new array view, which
    costs reference counting in the hot loop). One function: splitting the corner forces into an
    inlined function of their own (arrays in, a tuple out) made the full-car kernel 3.8x slower.
    """
    z, th, ph = x[0], x[1], x[2]
    zd, thd, phd = x[7], x[8], x[9]
    lag = p[_P_OMEGA] > 0.0
    umax = p[_P_UMAX]
    bump = p[_P_BUMP] > 0.0
    liftoff = p[_P_LIFTOFF] > 0.0
    travel, kbs, kbs3 = p[_P_TRAVEL], p[_P_KBS], p[_P_KBS3]
    # the applied force: the lag state, or the saturated command (x[14 + i] exists only with the lag)
    fa0 = x[14] if lag else _saturate(u[0], umax)
    fa1 = x[15] if lag else _saturate(u[1], umax)
    fa2 = x[16] if lag else _saturate(u[2], umax)
    fa3 = x[17] if lag else _saturate(u[3], umax)
    f0, n0, d0 = _corner(p[_P_X], p[_P_Y], p[_P_KS], p[_P_KS3], p[_P_CCOMP], p[_P_CREB], p[_P_KT], p[_P_CT],
                         p[_P_N0], x[3], x[10], zr[0], zr_dot[0], fa0, z, th, ph, zd, thd, phd,
                         bump, travel, kbs, kbs3, liftoff)
    f1, n1, d1 = _corner(p[_P_X + 1], p[_P_Y + 1], p[_P_KS + 1], p[_P_KS3 + 1], p[_P_CCOMP + 1],
                         p[_P_CREB + 1], p[_P_KT + 1], p[_P_CT + 1], p[_P_N0 + 1], x[4], x[11], zr[1],
                         zr_dot[1], fa1, z, th, ph, zd, thd, phd, bump, travel, kbs, kbs3, liftoff)
    f2, n2, d2 = _corner(p[_P_X + 2], p[_P_Y + 2], p[_P_KS + 2], p[_P_KS3 + 2], p[_P_CCOMP + 2],
                         p[_P_CREB + 2], p[_P_KT + 2], p[_P_CT + 2], p[_P_N0 + 2], x[5], x[12], zr[2],
                         zr_dot[2], fa2, z, th, ph, zd, thd, phd, bump, travel, kbs, kbs3, liftoff)
    f3, n3, d3 = _corner(p[_P_X + 3], p[_P_Y + 3], p[_P_KS + 3], p[_P_KS3 + 3], p[_P_CCOMP + 3],
                         p[_P_CREB + 3], p[_P_KT + 3], p[_P_CT + 3], p[_P_N0 + 3], x[6], x[13], zr[3],
                         zr_dot[3], fa3, z, th, ph, zd, thd, phd, bump, travel, kbs, kbs3, liftoff)
    # anti-roll bars: front pair (0, 1), rear pair (2, 3)
    fa_f = p[_P_ARB_F] * (d0 - d1)
    fa_r = p[_P_ARB_R] * (d2 - d3)
    f0 -= fa_f
    f1 += fa_f
    f2 -= fa_r
    f3 += fa_r
    work[0], work[1], work[2], work[3] = f0, f1, f2, f3
    work[4], work[5], work[6], work[7] = n0, n1, n2, n3
    work[8], work[9], work[10], work[11] = d0, d1, d2, d3
    for k in range(7):
        out[k] = x[7 + k]
    out[7] = (f0 + f1 + f2 + f3) * p[_P_INV_M]
    out[8] = -(p[_P_X] * f0 + p[_P_X + 1] * f1 + p[_P_X + 2] * f2 + p[_P_X + 3] * f3) * p[_P_INV_IYY]
    out[9] = (p[_P_Y] * f0 + p[_P_Y + 1] * f1 + p[_P_Y + 2] * f2 + p[_P_Y + 3] * f3) * p[_P_INV_IXX]
    out[10] = ((n0 - p[_P_N0]) - f0) * p[_P_INV_MU]
    out[11] = ((n1 - p[_P_N0 + 1]) - f1) * p[_P_INV_MU + 1]
    out[12] = ((n2 - p[_P_N0 + 2]) - f2) * p[_P_INV_MU + 2]
    out[13] = ((n3 - p[_P_N0 + 3]) - f3) * p[_P_INV_MU + 3]
    if p[_P_OMEGA] > 0.0:
        umax = p[_P_UMAX]
        for i in range(4):
            out[14 + i] = p[_P_OMEGA] * (_saturate(u[i], umax) - x[14 + i])


def make_rhs(params: FullCarParams):
    """Return ``(p, rhs)`` for a compiled simulation loop.

    ``p`` is a flat ``float64`` array packing every parameter (see
    :func:`pack_parameters`); ``rhs(x, u, zr, zr_dot, p, out)`` is an
    ``@numba.njit`` function that writes dx/dt into ``out`` (length
    :func:`state_size`). All arrays must be ``float64``; ``u``, ``zr``,
    ``zr_dot`` have length 4 in corner order FL, FR, RL, RR.
    """
    return pack_parameters(params), _rhs


def rhs_py(x, u, zr, zr_dot, params: FullCarParams | np.ndarray) -> np.ndarray:
    """Python-callable dx/dt (returns a new array); ``params`` may be packed already."""
    p = params if isinstance(params, np.ndarray) else pack_parameters(params)
    x = np.ascontiguousarray(x, dtype=float)
    out = np.empty_like(x)
    _rhs(x, _vec4("u", u), _vec4("zr", zr), _vec4("zr_dot", zr_dot), p, out)
    return out


def _vec4(name, a) -> np.ndarray:
    arr = np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=float), (4,)))
    return arr


# --------------------------------------------------------------------------
# linearisation
# --------------------------------------------------------------------------
def linear_matrices(params: FullCarParams):
    """Small-amplitude linearisation about static equilibrium: ``(A, B_u, B_road, B_road_rate)``.

    ``dx/dt = A x + B_u u + B_road zr + B_road_rate zr'`` with the state
    layout of the module docstring (14 states, or 18 with a finite actuator
    bandwidth, in which case ``u`` drives the lag states). Valid while no
    tyre lifts off, no bump stop is touched and the actuator is not
    saturated; springs are linear (``k_s``) and dampers use the mean slope
    ``c_s`` (for an asymmetric damper this is what a central finite
    difference at zero rate gives; the true model is not differentiable
    there). Assembled from mass, damping and stiffness matrices::

        M q'' + C q' + K q = K_r zr + C_r zr' + B_f F_act,  q = [z, theta, phi, zu_1..4]
    """
    xs, ys = corner_positions(params)
    ks = _pair(params.suspension_stiffness_front, params.suspension_stiffness_rear)
    cs = _pair(params.suspension_damping_front, params.suspension_damping_rear)
    kt = _pair(params.tyre_stiffness_front, params.tyre_stiffness_rear)
    ct = _pair(params.tyre_damping_front, params.tyre_damping_rear)
    # deflection d = T q, T (4x7): d_i = z - x_i theta + y_i phi - zu_i
    T = np.zeros((4, 7))
    T[:, 0], T[:, 1], T[:, 2] = 1.0, -xs, ys
    T[:, 3:] = -np.eye(4)
    # anti-roll bar: potential 1/2 k (d_L - d_R)^2 per axle
    Ksusp = np.diag(ks)
    Ksusp[0:2, 0:2] += params.anti_roll_bar_front * np.array([[1, -1], [-1, 1]])
    Ksusp[2:4, 2:4] += params.anti_roll_bar_rear * np.array([[1, -1], [-1, 1]])
    Mm = np.diag([params.sprung_mass, params.pitch_inertia, params.roll_inertia,
                  *params.unsprung_masses])
    W = np.zeros((4, 7))  # wheel selector
    W[:, 3:] = np.eye(4)
    K = T.T @ Ksusp @ T + W.T @ np.diag(kt) @ W
    C = T.T @ np.diag(cs) @ T + W.T @ np.diag(ct) @ W
    Kr = W.T @ np.diag(kt)
    Cr = W.T @ np.diag(ct)
    Bf = T.T  # generalised force of a pair of forces +F on body, -F on wheel
    Minv = np.linalg.inv(Mm)
    n = state_size(params)
    A = np.zeros((n, n))
    A[0:7, 7:14] = np.eye(7)
    A[7:14, 0:7] = -Minv @ K
    A[7:14, 7:14] = -Minv @ C
    B_u = np.zeros((n, 4))
    if params.has_actuator_lag:
        w = 2 * math.pi * params.actuator_bandwidth
        A[7:14, 14:18] = Minv @ Bf
        A[14:18, 14:18] = -w * np.eye(4)
        B_u[14:18, :] = w * np.eye(4)
    else:
        B_u[7:14, :] = Minv @ Bf
    B_road = np.zeros((n, 4))
    B_road[7:14, :] = Minv @ Kr
    B_road_rate = np.zeros((n, 4))
    B_road_rate[7:14, :] = Minv @ Cr
    return A, B_u, B_road, B_road_rate


# --------------------------------------------------------------------------
# outputs
# --------------------------------------------------------------------------
@dataclass(frozen=True)
class CornerOutputs:
    """Measured and performance outputs, shape (..., 4) per corner or (...,) scalars.

    suspension_deflection : d_i = z_c,i - zu_i [m], + = extension
    tyre_load : total vertical tyre load N_i [N] (>= 0 with lift-off on)
    corner_acceleration : vertical acceleration of the body above each wheel
        (the paper's accelerometer, "along the king-pin axis") [m/s^2]
    heave_acceleration : z'' at the CG [m/s^2]
    pitch_acceleration : theta'' [rad/s^2] (+ nose down)
    roll_acceleration : phi'' [rad/s^2] (+ left up)
    actuator_force : force actually applied F_act,i [N] (after limit/lag)
    """

    suspension_deflection: np.ndarray
    tyre_load: np.ndarray
    corner_acceleration: np.ndarray
    heave_acceleration: np.ndarray
    pitch_acceleration: np.ndarray
    roll_acceleration: np.ndarray
    actuator_force: np.ndarray


def corner_outputs(x, zr, zr_dot, params: FullCarParams, u=None) -> CornerOutputs:
    """Outputs at one instant (``x`` shape (n,)) or over time (``x`` shape (T, n)).

    ``zr``, ``zr_dot``, ``u`` are (4,) or (T, 4); ``u`` defaults to zero.
    Accelerations come from the same right-hand side as the simulation.
    """
    p = pack_parameters(params)
    X = np.atleast_2d(np.asarray(x, dtype=float))
    T = X.shape[0]
    n = state_size(params)
    if X.shape[1] != n:
        raise ValueError(f"x has {X.shape[1]} states; this parameter set needs {n}")
    ZR = np.ascontiguousarray(np.broadcast_to(np.asarray(zr, dtype=float), (T, 4)))
    ZRD = np.ascontiguousarray(np.broadcast_to(np.asarray(zr_dot, dtype=float), (T, 4)))
    U = np.zeros((T, 4)) if u is None else np.ascontiguousarray(
        np.broadcast_to(np.asarray(u, dtype=float), (T, 4)))
    X = np.ascontiguousarray(X)
    defl, load, acc_c, acc3, fact = _outputs_loop(X, U, ZR, ZRD, p)
    squeeze = np.ndim(x) == 1
    pick = (lambda a: a[0]) if squeeze else (lambda a: a)
    return CornerOutputs(
        suspension_deflection=pick(defl), tyre_load=pick(load), corner_acceleration=pick(acc_c),
        heave_acceleration=pick(acc3[:, 0]), pitch_acceleration=pick(acc3[:, 1]),
        roll_acceleration=pick(acc3[:, 2]), actuator_force=pick(fact))


# columns of the packed output rows written by :func:`_write_outputs`
OUT_DEFLECTION, OUT_TYRE_LOAD, OUT_CORNER_ACC, OUT_CG_ACC, OUT_FORCE, OUT_WIDTH = 0, 4, 8, 12, 15, 19


@numba.njit(cache=True, inline="always", error_model="numpy")
def _write_outputs(x, u, dx, work, p, OUT, k):
    """Row ``k`` of the packed outputs from the state ``x``, the command ``u``, and ``dx`` and
    ``work`` as left by :func:`_rhs_work` at that instant (work[4:8] tyre loads N, work[8:12]
    deflections d): deflections, tyre loads, corner and CG accelerations, applied forces."""
    umax = p[_P_UMAX]
    OUT[k, OUT_CG_ACC] = dx[7]
    OUT[k, OUT_CG_ACC + 1] = dx[8]
    OUT[k, OUT_CG_ACC + 2] = dx[9]
    for i in range(4):
        xi = p[_P_X + i]
        yi = p[_P_Y + i]
        OUT[k, OUT_DEFLECTION + i] = x[0] - xi * x[1] + yi * x[2] - x[3 + i]
        OUT[k, OUT_TYRE_LOAD + i] = work[4 + i]
        OUT[k, OUT_CORNER_ACC + i] = dx[7] - xi * dx[8] + yi * dx[9]
        OUT[k, OUT_FORCE + i] = x[14 + i] if p[_P_OMEGA] > 0.0 else _saturate(u[i], umax)


@numba.njit(cache=True, error_model="numpy")
def _outputs_loop(X, U, ZR, ZRD, p):
    T, n = X.shape
    OUT = np.empty((T, OUT_WIDTH))
    out = np.empty(n)
    work = np.empty(12)
    for k in range(T):
        _rhs_work(X[k], U[k], ZR[k], ZRD[k], p, out, work)
        _write_outputs(X[k], U[k], out, work, p, OUT, k)
    return (OUT[:, OUT_DEFLECTION:OUT_DEFLECTION + 4], OUT[:, OUT_TYRE_LOAD:OUT_TYRE_LOAD + 4],
            OUT[:, OUT_CORNER_ACC:OUT_CORNER_ACC + 4], OUT[:, OUT_CG_ACC:OUT_CG_ACC + 3],
            OUT[:, OUT_FORCE:OUT_FORCE + 4])


# --------------------------------------------------------------------------
# reference simulation (scipy), for tests and small studies
# --------------------------------------------------------------------------
def simulate(params: FullCarParams, t_eval, road, u=None, x0=None, max_step: float = 1e-3,
             rtol: float = 1e-8, atol: float = 1e-10, method: str = "RK45"):
    """Integrate the model with ``scipy.integrate.solve_ivp`` (reference, not the fast path).

    ``road(t) -> (zr (4,), zr_dot (4,))`` gives the four wheel inputs, e.g.
    ``TrackPair.wheel_inputs``; ``u(t, x) -> (4,)`` the actuator commands
    (default passive, zero). Returns ``(t, X)`` with ``X`` of shape (T, n).
    ``max_step`` should resolve the shortest road feature and the wheel-hop
    mode (~10-20 Hz) and the bump-stop contact.
    """
    from scipy.integrate import solve_ivp

    p = pack_parameters(params)
    n = state_size(params)
    x0 = np.zeros(n) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (n,):
        raise ValueError(f"x0 has shape {x0.shape}; expected ({n},)")
    t_eval = np.asarray(t_eval, dtype=float)
    out = np.empty(n)
    zero4 = np.zeros(4)

    def f(t, x):
        zr, zrd = road(t)
        uu = zero4 if u is None else _vec4("u", u(t, x))
        _rhs(np.ascontiguousarray(x), uu, _vec4("zr", zr), _vec4("zr_dot", zrd), p, out)
        return out.copy()

    sol = solve_ivp(f, (t_eval[0], t_eval[-1]), x0, t_eval=t_eval, method=method,
                    max_step=max_step, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"full-car integration failed: {sol.message}")
    return sol.t, sol.y.T


def full_car(parameter_set: str = "goka650_buggy", **overrides) -> FullCarParams:
    """Build :class:`FullCarParams` from a named set (see ``parameters.full_car_sets``) with overrides."""
    from .parameters.full_car_sets import full_car_set

    data = full_car_set(parameter_set)
    data.update(overrides)
    data.setdefault("name", parameter_set)
    allowed = {f.name for f in fields(FullCarParams)}
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f"unknown full-car parameter(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    return FullCarParams(**data)
