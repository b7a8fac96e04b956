"""A certificate for the time-stamped receiver with fixed gains (:mod:`netsus.control.timestamped`).

With ``gain = "stationary"`` the receiver is linear: every packet, and with ``silence`` every unsent
sample, updates its estimate with a fixed gain (``K``, or ``K_silence`` for an unsent sample). The
closed loop at the controller ticks is then a switched linear system whose mode is what the network
did at that tick. This module writes that system out exactly and proves a bound on it by a
mode-dependent quadratic Lyapunov function (a guaranteed-cost LMI), for

* **every delay pattern** of a FIFO channel with delays in ``[delay_min, delay_max]``: sample ``l``
  (tick ``lN``) is delivered at a tick in ``[lN + d_m, lN + d_M]``, ``d = ceil(tau / T)``, in index
  order; the samples in flight and their ages are the mode;
* **every effectiveness path** ``rho(t)`` in ``[rho_min, rho_max]`` that is constant over each
  controller tick (the simulator's fault model: :func:`netsus.sim.node_loop.run_node_loop` holds
  rho per tick), taken independently at each tick;
* with ``silence``: **every sequence of sent and unsent samples** of the relative trigger
  (:class:`netsus.network.RelativeTrigger`, ``epsilon``, by default the receiver's ``silence``): an unsent
  sample reaches the filter as ``y_ref = y_l + e_l`` with ``e_l^2 <= eps^2 y_l^2``, handled by the
  S-procedure (Yakubovich 1971; Boyd et al., *LMIs in System and Control Theory*, 1994, sec. 2.6.3).
  With ``trigger = "integral"`` or ``"dynamic"`` the sector holds only summed, as in
  :mod:`netsus.control.trigger_certificate` ("Three triggers", where the sums are derived): every run of
  unsent samples of the paper's integral trigger keeps ``sum (e^2 - eps^2 y^2) <= 0`` on every prefix, the
  dynamic trigger (``theta >= 1``) over every horizon with the sent samples (``e = 0``) counted. One
  multiplier ``tau`` for the whole horizon then turns the summed sector into the sum of the per-tick
  inequalities (an integral quadratic constraint with a multiplier constant in time, Megretski & Rantzer,
  IEEE TAC 42(6), 1997): the same long-run bound, and a decrease only summed (the state square-summable
  without noise), not per tick. Without ``silence``, or with ``epsilon = 0``, every sample is sent
  (periodic transmission; the silence rule then never fires).

Closed-loop state at tick ``n`` (before the sensor samples and the packets of that tick are
processed), for a mode with ``m`` samples in flight, newest first::

    xi_n = [xbar_n (plant, road filter and Wk filter); xhat_n (the receiver's prediction); r_1 .. r_m]

(the last force is not a state of its own: ``xhat_n = Phi_f xhat_(n-1)^+ + Gamma_f u_(n-1)`` and
``u_(n-1) = -L xhat_(n-1)^+`` give ``u_(n-1) = -L Phi_f^-1 xhat_n / (1 - L Phi_f^-1 Gamma_f)``)

``r_i`` is the innovation sample ``i`` will bring, ``y_i - Cy xhat(l_i N) - Dy u_(l_i N - 1)`` with
``xhat(l_i N)`` the receiver's present estimate of the state at the sample instant; processing an
older sample ``j`` changes it by ``-Cy Phi^((l_i - l_j) N) K_j r_j`` and the prediction by
``Phi^(n - l_j N) K_j r_j`` (the update of :class:`netsus.control.timestamped.TimeStampedNode`,
written on innovations; ``tests/control/test_receiver_certificate.py`` checks the two agree tick by
tick). One tick maps ``xi_n`` to ``xi_(n+1) = A xi_n + [v_n; 0]`` (``v_n ~ N(0, Qd)``) and costs
``E int z^2 dt = |F zeta|^2 + n_z`` over the tick (:func:`netsus.bound.model.discretise`:
``M = F' F`` on ``[xbar_n; rho u_n]``).

Certificate: matrices ``P_s > 0`` per mode (or per tick phase; or, ``lyapunov = "path"``, per transition:
``V`` then uses the matrix of the tick just taken, and each block below pairs a tick with each tick that
can come before it, whose matrix plays ``P_s``), ``tau >= 0`` per unsent-sample
transition (relative trigger; integral: one ``tau`` for all of them; dynamic: that one also at every
sent-sample transition, whose ``e`` is 0) and, for every transition ``s -> s'`` and every vertex of
``(rho at the sample, rho over the tick)``::

    Pi - tau eps^2 y'y - F'F - A' P_s' A  >=  0,     Pi = diag(P_s - delta I, tau - delta [e], gamma - delta [noise])

i.e. ``V_s'(xi') - V_s(xi) <= -|F zeta|^2 - delta |xi|^2`` for every admissible ``e``. The matrix is
concave in ``(A, F, y)`` (``P_s' >= 0``), and ``A``, ``F``, ``y`` are affine in each of the two rho's
(multi-affine: the force may use the new sample, so ``rho over the tick x u`` holds both), so the
smallest eigenvalue is concave along each rho and the box's vertices prove it on the whole box.
That box admits a rho that switches every tick, and the sample's rho differing from the tick's; for a
**constant** rho (``rho_model = "constant"``) both are one ``rho``, and the maps, bilinear in the two, are
affine in ``(rho, sigma = rho^2)`` (:func:`tick_map_rho_sigma`). The arc ``sigma = rho^2`` over ``[lo, hi]``
lies in the triangle of its ends and the crossing of its end tangents (:func:`constant_rho_vertices`), the
matrix is concave in ``(rho, sigma)``, so the triangle's three vertices prove every constant rho in the
piece. (Behind the dynamic trigger at epsilon 0.1 the fast receiver's box over [0.2, 0.21] gives 0.988 x
passive and over [0.2, 0.225] 1.0073, against 0.984 at rho = 0.2 alone: the switching rho is what costs.)

**A Lyapunov function moving with rho** (``rho_lyapunov = "quadratic"``, a constant rho only): one set of
matrices for a whole piece is what makes wide pieces conservative (the fast receiver behind the dynamic trigger
at epsilon 0.1: 0.984 at rho = 0.2, 1.166 over the piece [0.2, 0.25]). For a rho that does not move, ``V`` may
depend on it: ``P_s(rho) = P0 + rho P1 + rho^2 P2``. The tick maps at a constant rho are quadratic in it (bilinear
in the two rho's), so every block is a symmetric matrix polynomial of degree 6 in rho, linear in the unknowns at
each fixed rho. The solver is given the blocks at ``rho_grid`` Chebyshev points of the piece (the ends
included); the proof is the re-check on the whole piece: each block (plus ``delta/2 I``) and each ``P_s(rho)`` is
fitted from its values at Chebyshev nodes (degree 6 and 2, checked at one more point) and shown positive
definite for every rho of the piece, positive at one point and singular nowhere, the singular points being the
real eigenvalues of its companion pencil (:mod:`netsus.control.matrix_polynomial`); the noise term takes the
exact maximum of the quadratic ``tr(P_s(rho) Qd)``. A point that fails between the grid's points is an error
(``RecheckError``, naming the rho), never a claim; a finer ``rho_grid`` asks the solver there. Each rho of the
piece then has its own quadratic Lyapunov function, and the bound is the largest over the piece.
``rho_lyapunov = "linear"`` drops ``P2`` (``P_s(rho) = P0 + rho P1``: blocks of degree 5, two matrices per mode
instead of three, so a smaller SDP; it can prove no more than the quadratic one). The slack
form that keeps such an LMI affine in rho (de Oliveira, Bernussou & Geromel, Systems & Control Letters 37(4),
1999: a matrix ``G`` per destination, ``[[X, A' G'], [G A, G + G' - P_s'(rho)]]``, concave in ``(rho, rho^2)``, so
the triangle's vertices would prove it) doubles every block: on the 1-2 tick case here (26-27 states, 45 blocks
of 55 x 55) one Clarabel iteration took over a minute at 7.0 GB, where the grid's blocks keep their size.

Summed over time (the noise enters as ``tr(P_s' Qd)``)::

    mean square of z  <=  ( sum_q t_q / N + gamma R / N ) / T + n_z / T,   t_q >= tr(P_s[x] Qd) for every mode of phase q

for every admissible pattern, rho path and trigger sequence (a guaranteed cost, Petersen & McFarlane,
IEEE TAC 39(9), 1994, in the switched form of Daafouz, Riedinger & Iung, IEEE TAC 47(11), 2002),
and ``delta > 0`` makes every such loop exponentially stable. The bound minimises this figure; it is
re-checked in numpy (eigenvalues of every block, the solver's round-off absorbed by half the margin)
and an error is raised if the check fails.

**Known limit** (``docs/bound.md``, section 9): at a constant delay (one cycle of modes) the bound is
the exact mean square and Clarabel solves it. With a delay interval it is fragile: in the coordinates
``[xbar; xhat; r]`` it solves a 2-3 tick case and the fast network at rho = 1 and stalls on most others
(``NumericalError``, or a point that fails the re-check by about 1e-5; on the paper network the objective
grows without settling); in the error coordinates (default) it also solves the paper network's
bound-own receiver at rho = 1, still fails for a filter at rho_f = 0.8 (rightly: that receiver is
unstable at a constant 15 ms delay and rho = 1, :func:`netsus.control.timestamped.constant_delay_check`),
and finds no decrease for rho switching in [0.2, 1]. The error says so. Behind the integral or the
dynamic trigger, with one matrix per mode, it solves the shipped fast receiver at a constant rho
(83-234 s) and on pieces of a constant rho 0.05 wide near rho = 1, 0.01 wide at rho = 0.2 (wider ones
go far above passive: one Lyapunov function for the whole piece; ``docs/design-sound-receiver.md``,
"A sixth proof"). For a constant fault,
:func:`certify_receiver_pieces` proves the range piece by piece; Clarabel solves all eight pieces of
[0.2, 1] for the robust receiver of ``docs/bound.md`` section 10 (``force_scale`` of
:meth:`netsus.control.timestamped.TimeStampedLQG.from_bound`), which is stable at every constant delay.
At ``rho = rho_f`` with every sample sent the exact worst case is known without an LMI
(:mod:`netsus.control.separation`), and this bound is never below it.

**A slowly moving fault** (:func:`slow_fault`, ``docs/bound.md`` section 11): with overlapping pieces,
a decrease per tick asked of each (``decay``) and neighbouring pieces' Lyapunov matrices held close
(``couple``), a dwell-time argument proves exponential stability for every rho path whose rate of change
is below a computed bound, and a (looser) mean-square bound at a given rate; :func:`path_bound` gives
the mean square along one given path (the paper's rho(t)) from the certificate's plain data.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import matrix_polynomial as mpoly
from .matrix_polynomial import chebyshev_nodes

__all__ = ["Mode", "Transition", "ReceiverCertificate", "automaton", "closed_loop", "certify_receiver",
           "certify_receiver_pieces", "slow_fault", "path_bound",
           "simulate_switched", "noise_factor", "tick_map", "by_source", "mode_of"]


@dataclass(frozen=True)
class Mode:
    """Tick phase ``phase`` (``n mod N``) and the samples in flight before the tick, newest first
    (True: an unsent sample, which the receiver will process as ``y_ref``)."""

    phase: int
    flags: tuple = ()

    @property
    def m(self) -> int:
        return len(self.flags)


@dataclass(frozen=True)
class Transition:
    """One tick from ``src`` to ``dst``: ``new`` the new sample's flag at phase 0 (None otherwise),
    ``k`` the number of samples processed (the oldest ``k``)."""

    src: Mode
    dst: Mode
    new: bool | None
    k: int

    @classmethod
    def step(cls, src: Mode, new: bool | None, k: int, N: int) -> "Transition":
        """The tick out of ``src`` on which the sample taken (phase 0) has flag ``new`` and the oldest
        ``k`` samples in flight are processed (``N`` ticks per sample)."""
        slots = src.flags if new is None else (new,) + src.flags
        return cls(src, Mode((src.phase + 1) % N, slots[:len(slots) - k]), new, k)


def mode_of(key) -> Mode:
    """The mode a Lyapunov matrix lives in: the mode itself, a transition's destination (``lyapunov =
    "path"``), or ``("start", mode)`` for a mode no transition enters."""
    if isinstance(key, Mode):
        return key
    if isinstance(key, Transition):
        return key.dst
    return key[1]


def automaton(N: int, d_min: int, d_max: int, silence: bool) -> tuple[list[Mode], list[Transition]]:
    """The modes reachable from an empty channel and the transitions between them.

    At phase ``p`` the in-flight sample in slot ``i`` (newest first, after the phase-0 sample is
    taken) is ``p + iN`` ticks old; it can be processed when at least ``d_min`` old and must be by
    ``d_max``; FIFO: the processed ones are the oldest.
    """
    if not (isinstance(N, int) and N >= 1):
        raise ValueError(f"N = {N!r} (ticks per sample) must be an integer >= 1")
    if not (0 <= d_min <= d_max):
        raise ValueError(f"delay ticks [{d_min}, {d_max}] must satisfy 0 <= d_min <= d_max")
    start = Mode(0, ())
    modes, trans, todo = {start: None}, [], [start]
    while todo:
        s = todo.pop()
        news = ((False, True) if silence else (False,)) if s.phase == 0 else (None,)
        for new in news:
            m = s.m + (new is not None)
            for k in range(m + 1):
                if k and s.phase + (m - k) * N < d_min:
                    continue                              # the newest one processed is too young
                if m - k and s.phase + (m - k - 1) * N >= d_max:
                    continue                              # the oldest left is at its deadline
                trans.append(Transition.step(s, new, k, N))
                dst = trans[-1].dst
                if dst not in modes:
                    modes[dst] = None
                    todo.append(dst)
    order = sorted(modes, key=lambda md: (md.phase, md.m, md.flags))
    return order, trans


@dataclass(frozen=True)
class _Loop:
    """The matrices of the receiver and the plant (plain arrays; see :func:`closed_loop`)."""

    n: int
    N: int
    T: float               # controller period [s]
    Phi: np.ndarray        # plant tick model
    Gamma1: np.ndarray     # at rho = 1 (n,)
    Cy1: np.ndarray
    Dy1: float
    Qd: np.ndarray
    F1: np.ndarray         # cost factor on [xbar; rho u] (r, n + 1)
    noise_int: float
    R: float               # sensor noise variance [(m/s^2)^2]
    Phi_f: np.ndarray      # receiver's model
    Gamma_f: np.ndarray
    Cy_f: np.ndarray
    Dy_f: float
    K: np.ndarray
    K_sil: np.ndarray | None
    L: np.ndarray
    cu: np.ndarray         # u_(n-1) = cu xhat_n
    powers: list = field(default_factory=list)

    def dim(self, mode: Mode) -> int:
        return 2 * self.n + mode.m


def closed_loop(ctrl, problem, output: str = "wk") -> _Loop:
    """The loop of ``ctrl`` (a stationary-gain :class:`netsus.control.timestamped.TimeStampedLQG`) on
    ``problem``'s tick model, with the cost of :data:`netsus.bound.model.OUTPUTS` ``output``."""
    from ..bound.core import _setup
    from ..bound.lqg import measurement_matrices
    from ..bound.model import OUTPUTS
    from .timestamped import require_same_model

    if ctrl.gain != "stationary":
        raise ValueError(f"gain = {ctrl.gain!r}: only the fixed-gain receiver (gain = 'stationary') is a "
                         f"switched linear system; the time-varying Kalman gain is not certified")
    if output not in OUTPUTS:
        raise ValueError(f"output = {output!r} is not allowed; use one of {OUTPUTS}")
    model, tick = _setup(problem)
    if abs(tick.T - ctrl.T) > 1e-12 or problem.ticks_per_sample != ctrl.N:
        raise ValueError(f"the controller (T = {ctrl.T:g} s, N = {ctrl.N}) does not match the problem "
                         f"(T = {tick.T:g} s, N = {problem.ticks_per_sample})")
    require_same_model(ctrl, model)
    if output == "we" and not model.has_we:
        raise ValueError("output = 'we' needs the model's We branch: give the problem a budget.we")
    Cy, Dy = measurement_matrices(tick)
    i = OUTPUTS.index(output)
    w, V = np.linalg.eigh(0.5 * (tick.M[i] + tick.M[i].T))
    keep = w > 1e-12 * max(w.max(), 1e-300)
    F1 = (V[:, keep] * np.sqrt(w[keep])).T
    nmax = max(ctrl.N * 4, problem.delay_ticks(problem.delay_max) + ctrl.N) + 1
    pw = [np.eye(ctrl.n)]
    for _ in range(nmax):
        pw.append(ctrl.Phi @ pw[-1])
    Pinv_L = np.linalg.solve(ctrl.Phi.T, ctrl.L)        # (L Phi_f^-1)'
    cu = -Pinv_L / (1.0 - float(Pinv_L @ ctrl.Gamma))   # u_(n-1) from xhat_n = Phi_f xhat^+_(n-1) + Gamma_f u_(n-1)
    return _Loop(n=ctrl.n, N=ctrl.N, T=tick.T, Phi=tick.Phi, Gamma1=tick.Gamma[:, 0].copy(), Cy1=Cy[0].copy(),
                 Dy1=float(Dy[0, 0]), Qd=tick.Qd, F1=F1, noise_int=float(tick.noise_int[i]),
                 R=float(problem.sensor_noise_rms) ** 2, Phi_f=ctrl.Phi, Gamma_f=ctrl.Gamma, Cy_f=ctrl.Cy,
                 Dy_f=float(ctrl.Dy[0]), K=ctrl.K, K_sil=ctrl.K_silence, L=ctrl.L, cu=cu, powers=pw)


def tick_map(lp: _Loop, tr: Transition, rho_s: float, rho_t: float):
    """The linear maps of one tick: ``(A, F, y, extra, u)``.

    Columns ``zeta = [xi; e (unsent new sample); n_s (sensor noise, R > 0)]``; ``A zeta`` is the next
    state (without the plant noise), ``F zeta`` the cost factor, ``y zeta`` the sampled accelerometer
    (phase 0; zero row otherwise), ``u zeta`` the force of the tick [N]; ``extra`` names the extra
    columns.
    """
    n, N = lp.n, lp.N
    s = tr.src
    p = s.phase
    ds = lp.dim(s)
    extra = []
    if tr.new is not None:
        if tr.new:
            extra.append("e")
        if lp.R > 0:
            extra.append("noise")
    I = np.eye(ds + len(extra))
    xbar, xhat = I[:n], I[n:2 * n]
    up = lp.cu[None, :] @ xhat
    r = [I[2 * n + i:2 * n + 1 + i] for i in range(s.m)]
    flags = list(s.flags)
    y = np.zeros((1, I.shape[1]))
    if tr.new is not None:
        y = lp.Cy1[None, :] @ xbar + rho_s * lp.Dy1 * up
        if "noise" in extra:
            y = y + I[ds + extra.index("noise"):ds + extra.index("noise") + 1]
        val = y + (I[ds + extra.index("e"):ds + extra.index("e") + 1] if tr.new else 0.0)
        r = [val - lp.Cy_f[None, :] @ xhat - lp.Dy_f * up] + r
        flags = [tr.new] + flags
    m = len(r)
    for j in range(m - 1, m - 1 - tr.k, -1):          # the oldest first
        K = lp.K_sil if flags[j] else lp.K
        nu = r[j]
        xhat = xhat + (lp.powers[p + j * N] @ K)[:, None] @ nu
        for i in range(j):
            r[i] = r[i] - float(lp.Cy_f @ lp.powers[(j - i) * N] @ K) * nu
    r = r[:m - tr.k]
    u = -lp.L[None, :] @ xhat
    F = lp.F1 @ np.vstack([xbar, rho_t * u])
    A = np.vstack([lp.Phi @ xbar + rho_t * lp.Gamma1[:, None] @ u, lp.Phi_f @ xhat + lp.Gamma_f[:, None] @ u] + r)
    return A, F, y, extra, u


def by_source(trans) -> dict:
    """The transitions out of each mode: ``{mode: [transitions]}``."""
    out: dict = {}
    for t in trans:
        out.setdefault(t.src, []).append(t)
    return out


def noise_factor(Q: np.ndarray) -> np.ndarray:
    """``G`` with ``G G' = Q`` for a covariance that may be singular (eigen-decomposition)."""
    w, V = np.linalg.eigh(0.5 * (Q + Q.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def simulate_switched(lp: _Loop, modes_trans, ticks: int, rho, choose, seed: int = 0, eps: float = 0.0,
                      warmup: int = 2000, state_aware: bool = False):
    """Run the switched system with the plant noise (a brute-force check of the certificate).

    ``choose(rng, options)`` picks a transition among the allowed ones (``choose(rng, options, xi)``, the
    loop's state before the tick, when ``state_aware``), ``rho(n)`` the effectiveness of tick ``n``, unsent
    samples get ``e`` uniform on ``+- eps |y|``. Returns ``(u, path, ms)``:
    the force per tick [N], the transitions taken and the mean square of the loop's cost output
    over the ticks after ``warmup`` (``sum |F zeta|^2 / (ticks T) + n_z / T``).
    """
    by_src = by_source(modes_trans[1])
    rng = np.random.default_rng(seed)
    Gv = noise_factor(lp.Qd)
    mode = Mode(0, ())
    xi = np.zeros(lp.dim(mode))
    us, path, cost = [], [], 0.0
    maps: dict = {}
    for k in range(ticks):
        tr = choose(rng, by_src[mode], xi) if state_aware else choose(rng, by_src[mode])
        rh = float(rho(k))
        if (tr, rh) not in maps:
            maps[(tr, rh)] = tick_map(lp, tr, rh, rh)
        A, F, y, extra, urow = maps[(tr, rh)]
        z = list(xi)
        if "e" in extra:
            yv = float(y[0, :xi.size] @ xi)
            z.append(eps * abs(yv) * rng.uniform(-1.0, 1.0))
        if "noise" in extra:
            z.append(math.sqrt(lp.R) * rng.standard_normal())
        z = np.array(z)
        us.append(float((urow @ z)[0]))
        if k >= warmup:
            cost += float(np.sum((F @ z) ** 2))
        xi = A @ z
        xi[:lp.n] += Gv @ rng.standard_normal(lp.n)
        path.append(tr)
        mode = tr.dst
    T = lp.T
    return np.array(us), path, cost / (max(ticks - warmup, 1) * T) + lp.noise_int / T


@dataclass
class ReceiverCertificate:
    """What :func:`certify_receiver` proved.

    ``proven``: the LMIs hold in the numpy re-check; ``output``, ``ms_bound`` the guaranteed mean
    square of that output (SI units squared), ``rms_bound``, ``passive_rms`` and ``ratio`` (RMS
    bound over passive); ``never_worse_than_passive`` = ``ratio <= 1``; ``claim`` the scope in words.
    """

    proven: bool
    output: str
    ms_bound: float
    rms_bound: float
    passive_rms: float
    ratio: float
    claim: str
    modes: int
    transitions: int
    lmis: int
    min_margin: float
    solve_s: float
    status: str
    info: dict = field(default_factory=dict)
    #: the proven Lyapunov matrices per mode, ``V_s(xi) = xi' P_s xi`` on the module's ``xi`` (for
    #: :func:`slow_fault`; not in :meth:`to_dict`)
    lyapunov_matrices: dict = field(default_factory=dict, repr=False)
    #: the pieces' own certificates (:func:`certify_receiver_pieces`)
    pieces: list = field(default_factory=list, repr=False)

    @property
    def never_worse_than_passive(self) -> bool:
        return self.proven and self.ratio <= 1.0

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("proven", "output", "ms_bound", "rms_bound", "passive_rms", "ratio",
                                           "claim", "modes", "transitions", "lmis", "min_margin", "solve_s",
                                           "status")}
        d["never_worse_than_passive"] = self.never_worse_than_passive
        d["improvement_guaranteed_pct"] = 100.0 * (1.0 - self.ratio)
        d.update(self.info)
        return d


def _scales(lp: _Loop, mt, eps: float) -> np.ndarray:
    """Coordinate scales (RMS of each state in a random-pattern run) for the solver's conditioning:
    ``[xbar (n); xhat (n); xbar - xhat (n); innovations (1)]``."""
    n = lp.n
    by_src = by_source(mt[1])
    rng = np.random.default_rng(1)
    Gv = noise_factor(lp.Qd)
    mode, xi = Mode(0, ()), np.zeros(lp.dim(Mode(0, ())))
    np_err = np.seterr(over="ignore", invalid="ignore")
    acc, cnt = np.zeros(3 * n + 1), np.zeros(3 * n + 1)
    maps: dict = {}                                     # tick_map per transition, built once
    for k in range(4000 * lp.N):
        opts = by_src[mode]
        tr = opts[rng.integers(len(opts))]
        if tr not in maps:
            maps[tr] = tick_map(lp, tr, 1.0, 1.0)
        A, _, y, extra, _u = maps[tr]
        z = list(xi) + [0.0] * len(extra)
        xi = A @ np.array(z)
        xi[:n] += Gv @ rng.standard_normal(n)
        mode = tr.dst
        if k > 200:
            acc[:2 * n] += xi[:2 * n] ** 2
            acc[2 * n:3 * n] += (xi[:n] - xi[n:2 * n]) ** 2
            cnt[:3 * n] += 1
            acc[-1] += float(np.sum(xi[2 * n:] ** 2))
            cnt[-1] += mode.m
    np.seterr(**np_err)
    sc = np.sqrt(acc / np.maximum(cnt, 1))
    if not np.all(np.isfinite(sc)):
        from ..design.errors import InfeasibleError
        raise InfeasibleError("receiver certificate: the loop diverges on a random delay pattern at rho = 1; "
                              "it is not stable, so nothing can be certified")
    # no coordinate below 1 % of its block's largest: a tiny one would blow up the scaled A
    for blk in (slice(0, n), slice(n, 2 * n), slice(2 * n, 3 * n)):
        sc[blk] = np.maximum(sc[blk], 1e-2 * sc[blk].max())
    return np.where(sc > 0, sc, 1.0)


def _decay(blocks, Pv: dict, lp: _Loop) -> float:
    """The proven decay per tick without noise: the least ``lam`` with ``A' P_s' A <= lam P_s`` on the
    state columns of every block (a generalised eigenvalue per block). ``A`` is multi-affine in the two
    rho's (affine in (rho, rho^2) for a constant rho) and the inequality convex in ``A``, so the vertices of the box
    (or of the triangle) prove it there."""
    import scipy.linalg as sla

    lam = 0.0
    for b in blocks:
        tr, As, ks, kd = b[0], b[3], b[8], b[9]
        ds = lp.dim(tr.src)
        X = As[:, :ds]
        M = X.T @ Pv[kd] @ X
        lam = max(lam, float(sla.eigh(0.5 * (M + M.T), Pv[ks], eigvals_only=True)[-1]))
    return lam


@dataclass(frozen=True)
class _Coordinates:
    """The coordinates the LMIs are written in: ``T2`` on the first 2n (``[xbar; xhat]``, or in error
    coordinates ``[xhat; xbar - xhat]``; ``T2i`` its inverse), then a diagonal scaling (``head`` on the
    first 2n, the innovation scale ``r`` on each sample in flight), from :func:`_scales`' ``sc``."""

    n: int
    T2: np.ndarray
    T2i: np.ndarray
    head: np.ndarray
    r: float

    @classmethod
    def of(cls, n: int, sc: np.ndarray, error: bool) -> "_Coordinates":
        if not error:
            return cls(n, np.eye(2 * n), np.eye(2 * n), sc[:2 * n], float(sc[-1]))
        I, Z = np.eye(n), np.zeros((n, n))
        return cls(n, np.block([[Z, I], [I, -I]]), np.block([[I, I], [I, Z]]),
                   np.concatenate([sc[n:2 * n], sc[2 * n:3 * n]]), float(sc[-1]))

    def D(self, m: int) -> np.ndarray:
        """``xi = D xi_scaled`` (elementwise) for a mode with ``m`` samples in flight."""
        return np.concatenate([self.head, np.full(m, self.r)])

    def change(self, M: np.ndarray, state_rows: bool) -> np.ndarray:
        """``M`` (columns ``[xi_src; extra]``; rows the next state when ``state_rows``) in these
        coordinates before scaling: ``T M T^-1`` on the first 2n rows and columns."""
        n = self.n
        M = M.copy()
        M[:, :2 * n] = M[:, :2 * n] @ self.T2i
        if state_rows:
            M[:2 * n, :] = self.T2 @ M[:2 * n, :]
        return M

    def plant_noise(self, Qd: np.ndarray, m: int) -> np.ndarray:
        """The plant noise ``Qd`` (it enters ``xbar``) on the first 2n scaled coordinates of a mode with
        ``m`` samples in flight."""
        n = self.n
        Q2 = self.T2[:, :n] @ Qd @ self.T2[:, :n].T
        Ds = self.D(m)[:2 * n]
        return (Q2 / Ds[:, None]) / Ds[None, :]


def _cost_unit(lp: _Loop, problem, output: str) -> tuple[float, float]:
    """``(passive mean square of output, passive cost per tick)``: the latter, without the within-tick
    noise term, is the unit the certificates' ``V`` is written in."""
    from ..bound.core import _setup

    pas_ms = _setup(problem)[0].passive_ms[output]
    return pas_ms, max(pas_ms * lp.T - lp.noise_int, 1e-12 * pas_ms * lp.T)


#: how the Lyapunov matrices depend on the mode
LYAPUNOV = ("phase", "mode", "path")

#: what the effectiveness may do: any path in the interval, constant over each tick (the box of the two rho's
#: of a tick), or stay at one constant value (the triangle of :func:`constant_rho_vertices`)
RHO_MODELS = ("path", "constant")

#: how the Lyapunov matrices may depend on a constant rho: not at all, affinely or quadratically (``rho_model =
#: "constant"`` only; module docstring, "A Lyapunov function moving with rho")
RHO_LYAPUNOV = ("fixed", "linear", "quadratic")


def constant_rho_vertices(lo: float, hi: float) -> list[tuple[float, float]]:
    """The vertices ``(rho, sigma)`` of a triangle that holds the arc ``sigma = rho^2``, ``rho`` in ``[lo, hi]``:
    the arc's ends and the crossing of its end tangents, ``((lo + hi) / 2, lo hi)`` (the arc is convex: it lies
    below its chord and above both tangents). One vertex when ``lo == hi``."""
    if lo == hi:
        return [(lo, lo * lo)]
    return [(lo, lo * lo), (hi, hi * hi), (0.5 * (lo + hi), lo * hi)]


def tick_map_rho_sigma(lp: "_Loop", tr: "Transition", rho: float, sigma: float):
    """:func:`tick_map` at a constant effectiveness written as ``(rho, sigma)``, ``sigma`` standing for ``rho^2``.

    The map is affine in the rho at the sample ``r_s`` and in the rho over the tick ``r_t`` separately
    (bilinear: ``M(r_s, r_t) = M00 + r_s (M10 - M00) + r_t (M01 - M00) + r_s r_t (M11 - M10 - M01 + M00)``), so
    at ``r_s = r_t = rho`` it is affine in ``(rho, sigma = rho^2)``: this is that affine map, exact on the arc
    and defined off it (at the triangle's third vertex)."""
    m00, m10, m01, m11 = (tick_map(lp, tr, a, b) for a, b in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)))
    A, F, y, u = (m00[i] + rho * (m10[i] + m01[i] - 2.0 * m00[i]) + sigma * (m11[i] - m10[i] - m01[i] + m00[i])
                  for i in (0, 1, 2, 4))
    return A, F, y, m00[3], u
#: Clarabel's settings for the certificate: the bound stops at 1e-7 relative (the re-check, not the
#: solver's tolerance, is what proves the LMIs)
CLARABEL_SETTINGS = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-7, "tol_feas": 1e-7, "tol_ktratio": 1e-6,
                     "reduced_tol_gap_abs": 1e-3, "reduced_tol_gap_rel": 1e-3, "reduced_tol_feas": 1e-6,
                     "reduced_tol_ktratio": 1e-3}


#: the coordinates the LMIs are written in: ``[xbar; xhat; r]`` or ``[xhat; xbar - xhat; r]``
COORDINATES = ("estimate", "error")


def certify_receiver(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), margin: float = 1e-5,
                     lyapunov: str = "phase", solver: str = "CLARABEL", verbose: bool = False,
                     coordinates: str = "error", decay: float = 1.0,
                     near: tuple | None = None, trigger: str = "relative",
                     epsilon: float | None = None, rho_model: str = "path",
                     rho_lyapunov: str = "fixed", rho_grid: int = 5, rho_refine: int = 2) -> ReceiverCertificate:
    """Prove the guaranteed mean square of ``output`` for ``ctrl`` on ``problem`` (module docstring).

    ``ctrl``: a :class:`netsus.control.timestamped.TimeStampedLQG` with ``gain = "stationary"``
    (its ``silence``, if any, is the relative trigger's epsilon the certificate covers); ``problem``
    the :class:`netsus.bound.BoundProblem` it runs on (tick model, delay interval, sensor noise);
    ``rho_range`` [dimensionless] the effectiveness interval; ``margin`` the decrease
    ``V' <= V - cost - margin |xi|^2`` the LMIs ask for (scaled coordinates, V in units of the
    passive cost per tick; the re-check proves half of it, absorbing the solver's round-off); ``lyapunov``: ``"phase"`` one matrix per tick phase (a mode with fewer samples
    in flight uses its leading block: fewer variables, the solve is far cheaper) or ``"mode"`` one per
    mode (less conservative) or ``"path"`` one per transition, the matrix chosen by the tick just taken
    (a path-dependent Lyapunov function of memory one: Lee & Dullerud, Automatica 42(2), 2006; it holds
    ``"mode"`` as the case of equal matrices, so its bound is never above that one, at about twice the
    LMIs; not with ``near``); ``coordinates``: ``"error"`` (default: ``[xhat; xbar - xhat; r]``, the
    same LMIs after a change of coordinates, nearer block-triangular, since at ``rho = rho_f`` the error
    does not depend on the estimate, :mod:`netsus.control.separation`; in these Clarabel solves the
    paper network at rho = 1) or ``"estimate"`` (the module's ``xi``, where it does not); ``decay``
    in (0, 1] asks for ``V' <= decay V - cost - margin |xi|^2`` (below 1: a guaranteed decrease per
    tick without noise, for :func:`slow_fault`; the bound then rises); ``near = (P_ref, mu)`` asks for
    ``P_ref / mu <= P_s <= mu P_ref`` for every mode (``P_ref``: another piece's
    ``lyapunov_matrices``, same loop and coordinates), so that neighbouring pieces' Lyapunov functions
    differ by at most the factor ``mu``; ``epsilon`` [dimensionless, in [0, 1)] the trigger's (default the
    receiver's ``silence``; 0: periodic transmission, the silence rule never firing) and ``trigger`` which
    sector the unsent samples keep (:data:`netsus.control.trigger_certificate.TRIGGERS`, module docstring,
    "Three triggers"): ``"relative"`` (one ``tau`` per transition, a decrease per tick), ``"integral"`` (one
    ``tau`` for every unsent-sample transition: the paper's integral trigger) or ``"dynamic"`` (the same
    ``tau`` also at the sent samples, with ``e = 0``: the dynamic trigger); the last two need ``decay = 1``;
    ``rho_model``: ``"path"`` (every rho path in ``rho_range`` constant over each tick: the box of the two rho's
    of a tick) or ``"constant"`` (one constant rho in ``rho_range``: the triangle of :func:`constant_rho_vertices`,
    far less conservative over a wide range, module docstring); ``rho_lyapunov``: ``"fixed"`` (one set of
    Lyapunov matrices for the whole ``rho_range``), ``"linear"`` (``P(rho) = P0 + rho P1``) or ``"quadratic"``
    (``P(rho) = P0 + rho P1 + rho^2 P2``); the last two for ``rho_model = "constant"``, not with ``near`` (module
    docstring, "A Lyapunov function moving with rho"), asked at ``rho_grid`` (an integer in [3, 33]) Chebyshev points of ``rho_range`` and proven on all of it by the
    re-check; where that fails between the points, the re-check's worst rho's (at most three) are added and the
    LMIs solved again, up to ``rho_refine`` (an integer in [0, 5]) times (``info["rho_grid"]``, the points used,
    and ``info["rho_refine_rounds"]``); then ``lyapunov_matrices`` are ``P`` at the middle of the range and
    ``info["decay_per_tick"]`` is None. Clarabel's
    ``optimal_inaccurate`` (its reduced tolerances) is accepted only through the re-check, and reported
    in ``status``. Raises
    :class:`netsus.design.errors.InfeasibleError` when the LMIs are infeasible or the loop diverges,
    :class:`netsus.design.errors.SolverError` for any other status or a solver failure and
    :class:`netsus.design.errors.RecheckError` when the point fails the re-check.
    """
    import time

    import cvxpy as cp

    from ..design._sdp import LmiCheck, assemble, raise_on_failures, recheck
    from ..design.errors import InfeasibleError, SolverError

    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    if isinstance(margin, bool) or not isinstance(margin, (int, float)) or not (0.0 < margin < 0.1):
        raise ValueError(f"margin = {margin!r} (the decrease of V per tick asked for, in units of the "
                         f"passive cost per tick per unit scaled state) must be in (0, 0.1)")
    delta = margin
    if isinstance(decay, bool) or not isinstance(decay, (int, float)) or not (0.0 < decay <= 1.0):
        raise ValueError(f"decay = {decay!r} (the factor V may keep per tick, dimensionless) must be in (0, 1]")
    if near is not None:
        if not (isinstance(near, tuple) and len(near) == 2 and isinstance(near[0], dict)
                and isinstance(near[1], (int, float)) and near[1] >= 1.0):
            raise ValueError(f"near = {type(near).__name__}: use (lyapunov_matrices of another piece, mu >= 1)")
    from .trigger_certificate import SUMMED, TRIGGERS, trigger_epsilon

    if trigger not in TRIGGERS:
        raise ValueError(f"trigger = {trigger!r} is not allowed; use one of {TRIGGERS}")
    eps = trigger_epsilon(ctrl, epsilon, periodic=True)
    if rho_model not in RHO_MODELS:
        raise ValueError(f"rho_model = {rho_model!r} is not allowed; use one of {RHO_MODELS}")
    if rho_lyapunov not in RHO_LYAPUNOV:
        raise ValueError(f"rho_lyapunov = {rho_lyapunov!r} is not allowed; use one of {RHO_LYAPUNOV}")
    moving = rho_lyapunov != "fixed" and lo < hi
    if rho_lyapunov != "fixed" and (rho_model != "constant" or near is not None):
        raise ValueError(f"rho_lyapunov = {rho_lyapunov!r} needs rho_model = 'constant' (a Lyapunov function that "
                         f"moves with rho proves a rho that does not move) and near = None")
    p_degree = 2 if rho_lyapunov == "quadratic" else 1    # of P_s(rho); the blocks' is p_degree + 4
    if isinstance(rho_grid, bool) or not isinstance(rho_grid, (int, np.integer)) or not (3 <= rho_grid <= 33):
        raise ValueError(f"rho_grid = {rho_grid!r} (the values of rho the LMIs are asked at) must be an integer "
                         f"in [3, 33]")
    if isinstance(rho_refine, bool) or not isinstance(rho_refine, (int, np.integer)) or not (0 <= rho_refine <= 5):
        raise ValueError(f"rho_refine = {rho_refine!r} (re-solves with the re-check's worst rho's added) must be an "
                         f"integer in [0, 5]")
    summed = eps > 0 and trigger in SUMMED
    if summed and decay != 1.0:
        raise ValueError(f"decay = {decay!r} needs trigger = 'relative': the {trigger} trigger's sector holds only "
                         f"summed over the samples, which a decrease per tick does not sum to")
    lp = closed_loop(ctrl, problem, output)
    d_min, d_max = problem.delay_ticks(problem.delay_min), problem.delay_ticks(problem.delay_max)
    mt = automaton(lp.N, d_min, d_max, silence=eps > 0)
    modes, trans = mt
    n = lp.n
    sc = _scales(lp, mt, eps)
    if coordinates not in COORDINATES:
        raise ValueError(f"coordinates = {coordinates!r} is not allowed; use one of {COORDINATES}")
    err = coordinates == "error"
    co = _Coordinates.of(n, sc, err)
    T2 = co.T2

    def D(mode):                                        # xi = D xi_scaled
        return co.D(mode.m)

    def S(mode):                                        # xi_scaled = S xi (the module's xi)
        St = np.eye(lp.dim(mode))
        St[:2 * n, :2 * n] = T2
        return St / D(mode)[:, None]

    change = co.change

    if lyapunov not in LYAPUNOV:
        raise ValueError(f"lyapunov = {lyapunov!r} is not allowed; use one of {LYAPUNOV}")
    if lyapunov == "path" and near is not None:
        raise ValueError("near (coupled pieces) needs lyapunov = 'phase' or 'mode': the path-dependent "
                         "matrices belong to transitions, not to modes")
    # keys: which matrix V uses in a mode; src_keys(tr) the ones it may use where tr starts, dst_key(tr)
    # the one it uses after tr; mode_of(key) the mode a key's matrix lives in
    path = lyapunov == "path"
    into = {md: [] for md in modes}                     # the transitions entering each mode
    for tr in trans:
        into[tr.dst].append(tr)
    keys = (list(trans) + [("start", md) for md in modes if not into[md]]) if path else list(modes)

    def src_keys(tr):
        return (into[tr.src] or [("start", tr.src)]) if path else [tr.src]

    def dst_key(tr):
        return tr if path else tr.dst

    big = {}                                            # the largest mode of each tick phase
    for md in modes:
        big[md.phase] = max(big.get(md.phase, 0), lp.dim(md))

    def family():
        """One symmetric matrix variable per key (a mode's leading block of its phase's for ``"phase"``)."""
        if path:
            return {k: cp.Variable((lp.dim(mode_of(k)), lp.dim(mode_of(k))), symmetric=True) for k in keys}
        if lyapunov == "mode":
            return {md: cp.Variable((lp.dim(md), lp.dim(md)), symmetric=True) for md in modes}
        Pq = {q: cp.Variable((d, d), symmetric=True) for q, d in big.items()}
        return {md: Pq[md.phase][:lp.dim(md), :lp.dim(md)] for md in modes}

    if path:
        base = keys
    elif lyapunov == "mode":
        base = list(modes)
    else:
        base = [max((md for md in modes if md.phase == q), key=lp.dim) for q in sorted(big)]
    # V at a constant rho: P0 + rho P1 (+ rho^2 P2, "quadratic"), asked on a grid of rho, or P0 alone ("fixed")
    P = family()
    P1 = family() if moving else None
    P2 = family() if moving and p_degree == 2 else None

    def P_at(k, r):
        """The moving V's matrix of key ``k`` at ``rho = r`` (an expression in the unknowns)."""
        return P[k] + r * P1[k] + ((r * r) * P2[k] if P2 is not None else 0)

    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    grid = [mid + half * float(x) for x in chebyshev_nodes(rho_grid)] if moving else []
    t = cp.Variable(lp.N)
    gam = cp.Variable(nonneg=True) if lp.R > 0 else None
    cons, blocks, lmis = [], [], []
    Rs = lp.R / sc[-1] ** 2                             # the sensor noise variance, scaled
    pas_ms, cn = _cost_unit(lp, problem, output)
    Qs = {}                                             # the plant noise in each mode's scaled coordinates
    for md in modes:
        Qs[md] = co.plant_noise(lp.Qd, md.m)
    for k in ([] if moving else keys):                  # the noise enters V in the mode after the tick
        md = mode_of(k)                                 # (moving: on the grid, add_rhos; its maximum re-checked)
        cons.append(t[md.phase] >= cp.trace(P[k][:2 * n, :2 * n] @ Qs[md]))

    def block(b, Ps, Pd, tau, g, backend):
        """``Pi - tau eps^2 y'y - F'F - A' P_s' A`` (module docstring) for CVXPY or numpy values."""
        tr, As, Fs, ys, extra = b[0], b[3], b[4], b[5], b[6]
        ds, ne = lp.dim(tr.src), len(extra)
        Pi = decay * Ps - delta * np.eye(ds)
        if ne:
            # the extra columns carry the margin too: the re-check's slack (delta / 2) then leaves their
            # multipliers at most tau and gamma, which the sector and the noise bound need
            diag = [(tau if name == "e" else g) - delta for name in extra]
            Pe = cp.diag(cp.hstack(diag)) if backend == "cvxpy" else np.diag(diag)
            Pi = assemble({(0, 0): Pi, (1, 1): Pe}, [ds, ne], backend)
        if tau is not None:                             # an unsent sample, or (dynamic) a sent one
            Pi = Pi - tau * (eps ** 2) * (ys.T @ ys)
        return Pi - Fs.T @ Fs - As.T @ Pd @ As

    def scaled(tr, A, F, y, extra):
        """The tick map in the LMIs' (scaled, possibly error) coordinates."""
        if err:
            A, F, y = change(A, True), change(F, False), change(y, False)
        Dz = np.concatenate([D(tr.src), np.full(len(extra), sc[-1])])
        return (A * Dz[None, :]) / D(tr.dst)[:, None], F * Dz[None, :] / math.sqrt(cn), y * Dz[None, :]

    vertices_t = sorted({lo, hi})
    tau_common = cp.Variable(nonneg=True) if summed else None
    tau_of = {}
    for tr in trans:
        if not summed:
            tau_of[tr] = cp.Variable(nonneg=True) if tr.new else None
        else:                                           # one multiplier for the whole horizon
            tau_of[tr] = tau_common if (tr.new or (trigger == "dynamic" and tr.new is False)) else None

    def add_rhos(rhos):
        """The LMIs of a moving V at more values of rho (the grid, then the re-check's worst points)."""
        for tr in trans:
            for r in rhos:
                A, F, y, extra, _u = tick_map(lp, tr, r, r)
                As, Fs, ys = scaled(tr, A, F, y, extra)
                for ks in src_keys(tr):
                    blocks.append((tr, r, r, As, Fs, ys, extra, tau_of[tr], ks, dst_key(tr)))
                    M = block(blocks[-1], P_at(ks, r), P_at(dst_key(tr), r), tau_of[tr], gam, "cvxpy")
                    lmis.append(0.5 * (M + M.T))
        for r in rhos:
            for md in base:
                cons.append(P_at(md, r) >> delta * np.eye(lp.dim(mode_of(md))))
            for k in keys:
                cons.append(t[mode_of(k).phase] >= cp.trace(P_at(k, r)[:2 * n, :2 * n] @ Qs[mode_of(k)]))

    if moving:
        add_rhos(grid)
    for tr in ([] if moving else trans):
        tau = tau_of[tr]
        if tr.new is None:                            # no sample: the map is affine in rho over the tick
            points = [(1.0, rt, tick_map(lp, tr, 1.0, rt)) for rt in vertices_t]
        elif rho_model == "path":                       # the box of (rho at the sample, rho over the tick)
            points = [(rs, rt, tick_map(lp, tr, rs, rt)) for rs in vertices_t for rt in vertices_t]
        else:                                           # (rho, sigma = rho^2) at the triangle's vertices
            points = [(r, sg, tick_map_rho_sigma(lp, tr, r, sg)) for r, sg in constant_rho_vertices(lo, hi)]
        for rs, rt, (A, F, y, extra, _u) in points:
            As, Fs, ys = scaled(tr, A, F, y, extra)
            for ks in src_keys(tr):
                kd = dst_key(tr)
                blocks.append((tr, rs, rt, As, Fs, ys, extra, tau, ks, kd))
                M = block(blocks[-1], P[ks], P[kd], tau, gam, "cvxpy")
                lmis.append(0.5 * (M + M.T))
    for md in ([] if moving else base):
        cons.append(P[md] >> delta * np.eye(lp.dim(mode_of(md))))
        if near is not None:
            if md not in near[0] or near[0][md].shape != (lp.dim(md), lp.dim(md)):
                raise ValueError(f"near: the reference has no matrix of size {lp.dim(md)} for mode {md} "
                                 f"(another loop, or another lyapunov choice)")
            Si = np.linalg.inv(S(md))
            Pr = Si.T @ (0.5 * (near[0][md] + near[0][md].T)) @ Si     # into the scaled coordinates
            Pr = 0.5 * (Pr + Pr.T)
            cons += [P[md] << float(near[1]) * Pr, P[md] >> Pr / float(near[1])]
    obj = cp.sum(t) / lp.N + (gam * Rs / lp.N if gam is not None else 0.0)
    kw = dict(CLARABEL_SETTINGS) if solver.upper() == "CLARABEL" else {}
    where = (f"every FIFO delay pattern in [{d_min}, {d_max}] ticks, "
             f"{'every ' + trigger + '-trigger sequence (eps ' + format(eps, 'g') + '), ' if eps > 0 else ''}"
             f"rho in [{lo:g}, {hi:g}]")

    def solve(problem_):
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():             # the status is reported, and re-checked
                warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                problem_.solve(solver=solver, verbose=verbose, **kw)
        except cp.error.SolverError as err:
            raise SolverError(f"receiver certificate: the solver failed ({err}); no bound is proven for {where} "
                              f"(Clarabel is fragile on these LMIs beyond a constant delay: docs/bound.md, section 9)") from err
        return str(problem_.status), time.perf_counter() - t0

    def check():
        """The numpy re-check: ``P_s > 0`` and ``lambda_min(M) >= -margin / 2`` for every block, which
        proves ``V' <= V - cost - (margin / 2) |xi|^2`` (the solver's round-off absorbed by the margin)."""
        gv = float(gam.value) if gam is not None else 0.0
        if moving:
            return check_moving(gv)
        Pv = {k: 0.5 * (P[k].value + P[k].value.T) for k in keys}
        margins, failures = recheck([LmiCheck(f"P{k}", Pv[k], "pos") for k in keys])
        for bi, b in enumerate(blocks):
            tr, rs, rt, tau = b[0], b[1], b[2], b[7]
            tv = None if tau is None else float(tau.value)
            M = block(b, Pv[b[8]], Pv[b[9]], tv, gv, "numpy")
            ev = float(np.linalg.eigvalsh(0.5 * (M + M.T))[0])
            what = (f"rho {rs:g}, rho^2 {rt:g}" if rho_model == "constant" and tr.new is not None
                    else f"rho {rs:g}/{rt:g}")
            name = f"tick {bi} ({tr.src} -> {tr.dst}, {what})"
            margins[name] = ev
            if ev < -0.5 * delta:
                failures.append((name, -ev))
        return Pv, gv, margins, failures, max_noise(lambda k: [Pv[k]])

    def max_noise(P_of):
        """``t_q``: the largest ``tr(P_s Qd)`` over the modes of phase q (and, moving, over rho)."""
        tq = np.zeros(lp.N)
        for k in keys:
            md = mode_of(k)
            tq[md.phase] = max([tq[md.phase]] + [float(np.trace(Pk[:2 * n, :2 * n] @ Qs[md])) for Pk in P_of(k)])
        return tq

    def check_moving(gv):
        """The re-check of a Lyapunov function moving with rho (module docstring): every block, and every
        ``P_s(rho)``, is a matrix polynomial in rho (degrees 6 and 2; "linear": 5 and 1), fitted from its values at Chebyshev nodes
        (and checked at one more point), and proven positive on the whole piece by
        :func:`netsus.control.matrix_polynomial.positive_on_interval`; ``t_q`` is the exact maximum of the
        quadratic ``tr(P_s(rho) Qd)`` over the piece."""
        def rho_of(x):
            return mid + half * float(x)

        def poly(value_at, degree, name):
            nodes = chebyshev_nodes(degree + 1)
            C = mpoly.fit([value_at(rho_of(x)) for x in nodes], nodes)
            probe, direct = 0.3711, value_at(rho_of(0.3711))
            gap = float(np.abs(mpoly.evaluate(C, probe) - direct).max())
            if gap > 1e-7 * max(1.0, float(np.abs(direct).max())):
                raise RuntimeError(f"receiver certificate: {name} is not a polynomial of degree {degree} in rho "
                                   f"(off by {gap:.3g} at rho = {rho_of(probe):g}); a bug in the tick maps")
            return C

        pv = {k: (P[k].value, P1[k].value, P2[k].value if P2 is not None else np.zeros_like(P[k].value))
              for k in keys}

        def P_val(k, r):
            M = pv[k][0] + r * pv[k][1] + r * r * pv[k][2]
            return 0.5 * (M + M.T)

        margins, failures = {}, []
        worst.clear()
        for k in keys:
            ok, xw, lam = mpoly.positive_on_interval(poly(lambda r, k=k: P_val(k, r), p_degree, f"P{k}"))
            margins[f"P{k}"] = lam
            if not ok:
                failures.append((f"P{k} at rho {rho_of(xw):.6g}", -lam))
        maps: dict = {}
        groups: dict = {}
        for b in blocks:
            groups.setdefault((b[0], b[8]), b)
        for bi, ((tr, ks), b) in enumerate(groups.items()):
            tau, kd = b[7], b[9]
            tv = None if tau is None else float(tau.value)

            def value_at(r, tr=tr, ks=ks, kd=kd, tv=tv):
                if (tr, r) not in maps:
                    A, F, y, extra, _u = tick_map(lp, tr, r, r)
                    maps[(tr, r)] = (*scaled(tr, A, F, y, extra), extra)
                As, Fs, ys, extra = maps[(tr, r)]
                M = block((tr, r, r, As, Fs, ys, extra), P_val(ks, r), P_val(kd, r), tv, gv, "numpy")
                return 0.5 * (M + M.T) + 0.5 * delta * np.eye(M.shape[0])

            name = f"tick {bi} ({tr.src} -> {tr.dst}, rho in [{lo:g}, {hi:g}])"
            ok, xw, lam = mpoly.positive_on_interval(poly(value_at, p_degree + 4, name))
            margins[name] = lam - 0.5 * delta
            if not ok:
                failures.append((f"{name} at rho {rho_of(xw):.6g}", 0.5 * delta - lam))
                worst.append((0.5 * delta - lam, rho_of(xw)))

        def over_rho(k):                                # the quadratic's maximum: at an end or its vertex
            rs = [lo, hi]
            a2 = float(np.trace(pv[k][2][:2 * n, :2 * n] @ Qs[mode_of(k)]))
            a1 = float(np.trace(pv[k][1][:2 * n, :2 * n] @ Qs[mode_of(k)]))
            if a2 != 0.0 and lo < -a1 / (2.0 * a2) < hi:
                rs.append(-a1 / (2.0 * a2))
            return [P_val(k, r) for r in rs]

        Pm = {k: P_val(k, mid) for k in keys}
        return Pm, gv, margins, failures, max_noise(over_rho)

    # the least bound; a moving V that fails between its grid's points is asked there too (rho_refine rounds)
    worst: list = []                                    # (violation, rho) of the blocks failing the re-check
    secs, rounds = 0.0, 0
    while True:
        prob = cp.Problem(cp.Minimize(obj), cons + [M >> 0 for M in lmis])
        status, took = solve(prob)
        secs += took
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            raise InfeasibleError(f"receiver certificate: the LMIs are infeasible ({status}): no mode-dependent "
                                  f"quadratic decrease exists for {where}; nothing is proven")
        if status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            raise SolverError(f"receiver certificate: solver status {status!r}; no bound is proven for {where}")
        Pv, gv, margins, failures, tq = check()
        new = []
        for _v, r in sorted(worst, reverse=True):       # the worst first, at most three new values a round
            if len(new) < 3 and min(abs(r - g) for g in grid + new) > 1e-3 * (hi - lo):
                new.append(r)
        if not (failures and moving and new and rounds < rho_refine):
            break
        add_rhos(new)
        grid += new
        rounds += 1
    raise_on_failures(failures, "receiver certificate")
    lam_proven = _decay(blocks, Pv, lp) if eps == 0 and not moving else None
    ms = cn * (tq.sum() / lp.N + gv * Rs / lp.N) / ctrl.T + lp.noise_int / ctrl.T
    pas = math.sqrt(pas_ms)
    rms = math.sqrt(ms)
    trig_info = {"kind": trigger, "epsilon": eps} if eps > 0 else None
    rho_words = (f"every rho path in [{lo:g}, {hi:g}] constant over each tick" if rho_model == "path"
                 else f"every constant rho in [{lo:g}, {hi:g}]")
    claim = (f"for every FIFO delay pattern in [{problem.delay_min:g}, {problem.delay_max:g}] s "
             f"({d_min}..{d_max} ticks of {ctrl.T:g} s), {rho_words}, and {_trigger_words(trig_info)}: {_stability_words(trig_info)}, and the RMS of "
             f"{output} is at most {rms:.6g} ({rms / pas:.4f} x passive)")
    return ReceiverCertificate(proven=True, output=output, ms_bound=ms, rms_bound=rms, passive_rms=pas,
                               ratio=rms / pas, claim=claim, modes=len(modes), transitions=len(trans),
                               lmis=len(blocks), min_margin=min(margins.values()), solve_s=secs,
                               status=status, info={"margin_proven": delta / 2, "rho_range": [lo, hi],
                                                    "lyapunov": lyapunov, "coordinates": coordinates,
                                                    "silence": ctrl.silence, "trigger": trig_info,
                                                    "rho_model": rho_model, "rho_lyapunov": rho_lyapunov,
                                                    "rho_grid": sorted(grid) if moving else None,
                                                    "rho_refine_rounds": rounds,
                                                    "decay_per_tick": lam_proven,
                                                    "noise_per_phase": tq.tolist(), "sensor_noise_term": gv * Rs,
                                                    "cost_unit": cn, "noise_int": lp.noise_int},
                               lyapunov_matrices={k: S(mode_of(k)).T @ Pv[k] @ S(mode_of(k)) for k in keys})


def _trigger_words(trig: dict | None) -> str:
    """The triggers a proof with ``info["trigger"] = trig`` covers, in words (``None``: periodic transmission)."""
    from .trigger_certificate import COVERED

    if trig is None:
        return "periodic transmission"
    return (f"every sequence of sent and unsent samples that {COVERED[trig['kind']]} with epsilon "
            f"{trig['epsilon']:g} admit (unsent samples used as y_ref by the silence rule)")


def _stability_words(trig: dict | None) -> str:
    """What a proof's decrease gives: per tick (periodic, relative trigger) or only summed (integral, dynamic)."""
    from .trigger_certificate import SUMMED

    if trig is None or trig["kind"] not in SUMMED:
        return "exponentially stable"
    return ("stable (without noise the state is square-summable from the start, sum |xi|^2 <= V(xi_0) / margin, "
            "so it tends to zero)")


def slow_fault(certs, cores, overlap: float, T: float, rate: float | None = None) -> dict:
    """Exponential stability for an effectiveness that moves slowly across the pieces (dwell time).

    ``certs[k]`` proves piece ``I_k = [a_k - overlap, b_k + overlap]`` (clipped to the range) of the
    tiling ``cores[k] = [a_k, b_k]``, with Lyapunov functions ``V_k`` (per mode) that decrease by at least
    the factor ``lam_k`` per tick without noise (``info["decay_per_tick"]``). Let the piece in use change
    only when rho leaves it (hysteresis): while rho stays in ``I_k`` keep ``k``, else take the piece
    whose core holds rho. A path with ``|rho(t+T) - rho(t)| <= nu T`` and ``nu T <= overlap`` then
    changes piece at most once per ``2 overlap / (nu T)`` ticks, always to a neighbour. With ``V_l <=
    mu_kl V_k`` (a generalised eigenvalue per mode) and each ``V_k`` rescaled so that both directions of
    an edge cost ``mu = sqrt(mu_kl mu_lk)``, ``V`` grows at most by ``mu`` at a change and falls by
    ``lam = max lam_k`` per tick, so every path whose changes are at least ``D`` ticks apart, with
    ``mu lam^D < 1``, is exponentially stable (Morse, IEEE TAC 41(10), 1996; Hespanha & Morse, CDC 1999,
    dwell time; Zhai, Hu, Yasuda & Michel, Int. J. Systems Science 32(8), 2001, discrete time). Returns
    the least such ``D`` [ticks] and the largest rate ``nu_max = 2 overlap / (D T)`` [1/s]; for a given
    ``rate`` [1/s] also whether it is covered and a bound on the mean square of the output there
    (unscaled ``V_k``, summed over time: the pieces' noise terms, plus ``(mu_kl - 1) E V`` at each change
    at most once per ``D_r = 2 overlap / (rate T)`` ticks, with ``E V <= w / ((1 - lam) (1 - mu_max
    lam^D_r))`` from ``E V' <= lam E V + w``, ``w`` the most noise one tick adds).
    """
    import scipy.linalg as sla

    if len(certs) != len(cores) or len(certs) < 2:
        raise ValueError("slow_fault needs two or more pieces and one core per piece")
    lams = [c.info.get("decay_per_tick") for c in certs]
    if any(v is None for v in lams):
        raise ValueError("slow_fault: a piece has no noise-free decay (the relative trigger is not covered)")
    lam = max(lams)
    width = min(b - a for a, b in cores)
    if not (0.0 < overlap <= 0.5 * width):
        raise ValueError(f"overlap = {overlap!r} (dimensionless rho) must be in (0, {0.5 * width:g}], half a piece")

    def mu(k, l):
        Pk, Pl = certs[k].lyapunov_matrices, certs[l].lyapunov_matrices
        return max(float(sla.eigh(0.5 * (Pl[m] + Pl[m].T), 0.5 * (Pk[m] + Pk[m].T), eigvals_only=True)[-1])
                   for m in Pk)

    edges = []
    for k in range(len(certs) - 1):
        up, down = mu(k, k + 1), mu(k + 1, k)
        edges.append({"pieces": [k, k + 1], "rho": cores[k][1], "mu_up": up, "mu_down": down,
                      "mu_scaled": math.sqrt(up * down)})
    mu_eff = max(e["mu_scaled"] for e in edges)
    out = {"overlap": overlap, "decay_per_tick": lam, "decay_per_piece": lams, "edges": edges,
           "mu": mu_eff, "tick_s": T}
    if lam >= 1.0:
        out.update(min_dwell_ticks=None, max_rate_per_s=0.0, proven=False,
                   claim="no decrease without noise in some piece: no dwell time is proven")
        return out
    D = math.floor(math.log(mu_eff) / -math.log(lam)) + 1 if mu_eff > 1.0 else 1
    nu = 2.0 * overlap / (D * T)
    out.update(min_dwell_ticks=D, min_dwell_s=D * T, max_rate_per_s=min(nu, overlap / T), proven=True,
               claim=(f"every rho path in the range with |d rho/dt| <= {min(nu, overlap / T):.4g} 1/s "
                      f"(piece changes at least {D} ticks = {D * T:.4g} s apart, hysteresis {overlap:g}) is "
                      f"exponentially stable for every FIFO delay pattern"))
    if rate is not None:
        rate = float(rate)
        if not (rate > 0.0):
            raise ValueError(f"rate = {rate!r} [1/s] must be > 0")
        Dr = math.floor(2.0 * overlap / (rate * T))
        out["rate"] = {"rate_per_s": rate, "covered": rate <= out["max_rate_per_s"], "dwell_ticks": Dr}
        mu_dir = max(max(e["mu_up"], e["mu_down"]) for e in edges)
        if rate <= overlap / T and mu_dir * lam ** Dr < 1.0:
            tq = np.array([c.info["noise_per_phase"] for c in certs])     # pieces x phases
            g = max(c.info["sensor_noise_term"] for c in certs)
            cbar = (tq.max(axis=0).sum() + g) / tq.shape[1]              # per tick, over a sample period
            w = float(tq.max()) + g                                      # the most one tick can add
            vmax = w / ((1.0 - lam) * (1.0 - mu_dir * lam ** Dr))
            per_tick = cbar + (mu_dir - 1.0) * vmax / Dr
            c0 = certs[0]
            ms = c0.info["cost_unit"] * per_tick / T + c0.info["noise_int"] / T
            out["rate"].update(ms_bound=ms, rms_bound=math.sqrt(ms), ratio=math.sqrt(ms) / c0.passive_rms)
    return out


def path_bound(cert: dict, rho, ticks_per_sample: int) -> dict:
    """A guaranteed mean square along one given effectiveness path, from a slow-fault certificate.

    ``cert``: :meth:`ReceiverCertificate.to_dict` of :func:`certify_receiver_pieces` with ``overlap > 0``
    (plain data: the saved JSON will do); ``rho``: rho per controller tick [dimensionless], the steps
    at most the overlap; ``ticks_per_sample``: ``N``. The pieces are taken with the hysteresis of
    :func:`slow_fault`. With ``V`` in units of the passive cost per tick, piece ``k`` adds at most
    ``N cbar_k`` of noise per sample period (``cbar_k`` from its own bound) and at most ``(N - 1)^2 cbar_k``
    more over a segment that does not end on a period, ``E V`` at a segment's end is at most
    ``lam_k^L E V_start + N cbar_k (1 / (1 - lam_k^N) + 1)``, a change ``k -> l`` costs at most
    ``(mu_kl - 1)^+ E V`` and starts the next segment at ``mu_kl E V``. Summed from ``xi_0 = 0`` over the
    path: ``E sum cost <= sum noise + sum changes``, for every FIFO delay pattern (periodic transmission).
    Returns the bound (``ms_bound``, ``rms_bound``, ``ratio`` to passive), the number of piece changes and
    the horizon [s]. Raises ``ValueError`` if a step exceeds the overlap or jumps past a neighbour.
    """
    sf = cert.get("slow_fault")
    if not sf:
        raise ValueError("path_bound needs a certify_receiver_pieces certificate with overlap > 0 (key slow_fault)")
    N = int(ticks_per_sample)
    if N < 1:
        raise ValueError(f"ticks_per_sample = {ticks_per_sample!r} must be an integer >= 1")
    rho = np.asarray(rho, float)
    if rho.ndim != 1 or rho.size < 2 or not np.all(np.isfinite(rho)):
        raise ValueError("rho: a 1-d array of at least two finite values, one per controller tick")
    eta, T = float(sf["overlap"]), float(sf["tick_s"])
    lo, hi = cert["rho_range"]
    ranges = [tuple(p["rho_range"]) for p in cert["pieces"]]
    cores = _piece_cores(float(lo), float(hi), len(ranges))
    if rho.min() < lo - 1e-12 or rho.max() > hi + 1e-12:
        raise ValueError(f"rho leaves the certified range [{lo:g}, {hi:g}] ({rho.min():g} .. {rho.max():g})")
    lam = [float(v) for v in sf["decay_per_piece"]]
    mu = {}
    for e in sf["edges"]:
        k, l = e["pieces"]
        mu[(k, l)], mu[(l, k)] = float(e["mu_up"]), float(e["mu_down"])
    cu, nint, pas = float(cert["cost_unit"]), float(cert["noise_int"]), float(cert["passive_rms"])
    cbar = [max(((p["ratio"] * pas) ** 2 - nint / T) * T / cu, 0.0) for p in cert["pieces"]]

    def core_of(r):
        return next(k for k, (a, b) in enumerate(cores) if a - 1e-12 <= r <= b + 1e-12)

    def inside(k, r):
        return ranges[k][0] - 1e-12 <= r <= ranges[k][1] + 1e-12

    k, L, v0, noise, jumps, changes = core_of(rho[0]), 1, 0.0, 0.0, 0.0, 0
    for n in range(1, rho.size):
        if inside(k, rho[n - 1]) and inside(k, rho[n]):
            L += 1
            continue
        l = core_of(rho[n])
        if (k, l) not in mu or not inside(l, rho[n - 1]):
            raise ValueError(f"rho moves from {rho[n - 1]:g} to {rho[n]:g} at tick {n}: more than the overlap "
                             f"{eta:g} in one tick, or past a neighbouring piece; outside the slow-fault claim")
        noise += (L + (N - 1) ** 2) * cbar[k]
        v_end = lam[k] ** L * v0 + N * cbar[k] * (1.0 / (1.0 - lam[k] ** N) + 1.0)
        jumps += max(mu[(k, l)] - 1.0, 0.0) * v_end
        v0, k, L, changes = mu[(k, l)] * v_end, l, 1, changes + 1
    noise += (L + (N - 1) ** 2) * cbar[k]
    ms = cu * (noise + jumps) / (rho.size * T) + nint / T
    return {"ms_bound": ms, "rms_bound": math.sqrt(ms), "ratio": math.sqrt(ms) / pas, "changes": changes,
            "horizon_s": rho.size * T, "output": cert.get("output"),
            "claim": (f"along this rho path ({changes} piece changes in {rho.size * T:g} s), for every FIFO delay "
                      f"pattern and periodic transmission: the mean square of {cert.get('output')} from rest is at "
                      f"most {ms:.6g} ({math.sqrt(ms) / pas:.4f} x passive RMS)")}


def _piece_cores(lo: float, hi: float, pieces: int) -> list[tuple[float, float]]:
    """``pieces`` equal pieces of ``[lo, hi]``, edges rounded (0.3, not 0.30000000000000004)."""
    edges = np.round(np.linspace(lo, hi, int(pieces) + 1), 12)
    edges[0], edges[-1] = lo, hi
    return [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:])]


def certify_receiver_pieces(ctrl, problem, output: str = "wk", rho_range=(0.2, 1.0), pieces: int = 4,
                            overlap: float = 0.0, rate: float | None = None, couple: float | None = None,
                            decay=1.0, margin=1e-5, **kwargs) -> ReceiverCertificate:
    """Prove a bound for every *constant* effectiveness in ``rho_range``, one LMI per piece.

    ``rho_range`` [dimensionless] is cut into ``pieces`` equal intervals ``[a_i, b_i]``, and
    :func:`certify_receiver` (``kwargs``: ``margin``, ``lyapunov``, ``solver``, ``coordinates``, ``trigger``,
    ``epsilon``, ``rho_model``, ``rho_lyapunov``, ``rho_grid``) proves
    each one with its own Lyapunov matrices. A constant rho lies in some piece, whose certificate
    covers every rho path in ``[a_i, b_i]`` (a constant one included): so every constant rho in the
    range, and every path that stays inside one piece, is exponentially stable for every FIFO delay
    pattern, with the RMS of ``output`` at most the largest of the pieces' bounds. A path that crosses
    from one piece to another is not covered (the pieces share no Lyapunov function). One piece is
    :func:`certify_receiver` itself. The pieces' own certificates are in ``info["pieces"]``. Raises what
    :func:`certify_receiver` raises for the first piece that fails, naming the piece.

    ``overlap`` [dimensionless rho] > 0 widens each piece by that much on both sides (inside the range)
    and adds :func:`slow_fault` (``info["slow_fault"]``): the largest rate of change of rho [1/s] for
    which a path that crosses pieces is still proven exponentially stable, and with ``rate`` [1/s] a
    mean-square bound at that rate. Periodic transmission only (no ``silence``). ``couple`` (a factor
    >= 1) solves the pieces in order, each held within that factor of the previous one's Lyapunov
    matrices (``near`` of :func:`certify_receiver`), and ``decay`` asks each piece for a decrease per
    tick (a number, or several tried in order until one solves: Clarabel may fail at one and solve the
    next): both shorten the dwell time :func:`slow_fault` proves. Both only steer the solver: a piece
    whose coupled solve fails is solved uncoupled, and :func:`slow_fault` measures the decrease and the
    ratios the pieces got. ``margin`` (the decrease asked per tick, :func:`certify_receiver`) may be a
    sequence too, tried in order for a piece whose solve or re-check fails (a larger decrease leaves the
    re-check more room for the solver's round-off, at a slightly higher bound; ``info["margin_asked"]``).
    """
    from ..design.errors import DesignError

    if isinstance(pieces, bool) or not isinstance(pieces, (int, np.integer)) or not (1 <= pieces <= 64):
        raise ValueError(f"pieces = {pieces!r} must be an integer in [1, 64] (equal pieces of rho_range)")
    lo, hi = (float(v) for v in rho_range)
    if not (0.0 < lo <= hi):
        raise ValueError(f"rho_range = {rho_range!r} (dimensionless) must satisfy 0 < rho_min <= rho_max")
    cores = _piece_cores(lo, hi, pieces)
    if isinstance(overlap, bool) or not isinstance(overlap, (int, float)) or not (0.0 <= overlap <= 0.5 * (hi - lo) / pieces):
        raise ValueError(f"overlap = {overlap!r} (dimensionless rho) must be in [0, {0.5 * (hi - lo) / pieces:g}], "
                         f"at most half a piece")
    if overlap > 0 and (pieces < 2 or (ctrl.silence is not None and kwargs.get("epsilon") != 0)):
        raise ValueError("overlap > 0 needs pieces >= 2 and periodic transmission (silence = None): the slow-fault "
                         "analysis has no decrease for the relative trigger")
    if overlap > 0 and kwargs.get("rho_model", "path") != "path":
        raise ValueError("overlap > 0 needs rho_model = 'path': the slow-fault analysis joins pieces whose proofs "
                         "cover every rho path inside them")
    if couple is not None and not (isinstance(couple, (int, float)) and not isinstance(couple, bool) and couple >= 1.0):
        raise ValueError(f"couple = {couple!r} (the factor between neighbouring pieces' Lyapunov matrices) must be >= 1")
    if couple is not None and kwargs.get("lyapunov") == "path":
        raise ValueError("couple needs lyapunov = 'phase' or 'mode': the path-dependent matrices belong to "
                         "transitions, not to modes")
    decays = tuple(decay) if isinstance(decay, (tuple, list)) else (decay,)
    if not decays:
        raise ValueError("decay: give a number in (0, 1] or a non-empty sequence of them")
    margins = tuple(margin) if isinstance(margin, (tuple, list)) else (margin,)
    if not margins:
        raise ValueError("margin: give a number in (0, 0.1) or a non-empty sequence of them")
    certs = []
    for a, b in cores:
        ra, rb = round(max(lo, a - overlap), 12), round(min(hi, b + overlap), 12)
        near = (certs[-1].lyapunov_matrices, float(couple)) if couple is not None and certs else None
        attempts = [(mg, d, nr) for mg in margins for d in decays
                    for nr in ((near, None) if near is not None else (None,))]
        for i, (mg, d, nr) in enumerate(attempts):
            try:
                certs.append(certify_receiver(ctrl, problem, output, rho_range=(ra, rb), near=nr, decay=d,
                                              margin=mg, **kwargs))
            except DesignError as err:
                if i + 1 == len(attempts):
                    raise type(err)(f"piece rho in [{ra:g}, {rb:g}] of {pieces}: {err}") from err
                continue
            certs[-1].info.update(coupled=nr is not None, decay_asked=d, margin_asked=mg)
            break
    worst = max(certs, key=lambda c: c.ratio)
    if pieces == 1:
        return worst
    trig_info = worst.info.get("trigger")
    paths = (f" (and every rho path inside one of {pieces} equal pieces)"
             if worst.info.get("rho_model", "path") == "path" else "")
    claim = (f"for every FIFO delay pattern in [{problem.delay_min:g}, {problem.delay_max:g}] s, every "
             f"constant rho in [{lo:g}, {hi:g}]{paths}, "
             f"and {_trigger_words(trig_info)}: {_stability_words(trig_info)}, and the RMS of {output} is at "
             f"most {worst.rms_bound:.6g} ({worst.ratio:.4f} x passive)")
    slow = slow_fault(certs, cores, float(overlap), ctrl.T, rate) if overlap > 0 else None
    if slow is not None and slow["proven"]:
        claim += f"; and {slow['claim']} (not the RMS bound: that is for one piece at a time)"
    statuses = sorted({c.status for c in certs})
    return ReceiverCertificate(
        proven=all(c.proven for c in certs), output=output, ms_bound=worst.ms_bound,
        rms_bound=worst.rms_bound, passive_rms=worst.passive_rms, ratio=worst.ratio, claim=claim, modes=worst.modes,
        transitions=worst.transitions, lmis=sum(c.lmis for c in certs),
        min_margin=min(c.min_margin for c in certs), solve_s=sum(c.solve_s for c in certs),
        status="/".join(statuses),
        info={**{k: v for k, v in worst.info.items() if k != "rho_range"}, "rho_range": [lo, hi],
              "fault": "constant" if slow is None else "constant, or slow (slow_fault)",
              "pieces": [dict(rho_range=c.info["rho_range"], ratio=c.ratio, status=c.status, solve_s=c.solve_s,
                              decay_per_tick=c.info["decay_per_tick"], decay_asked=c.info["decay_asked"],
                              margin_asked=c.info["margin_asked"], coupled=c.info["coupled"])
                         for c in certs],
              **({"slow_fault": slow} if slow is not None else {})},
        pieces=certs)
