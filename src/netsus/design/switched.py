"""Switched-system certificate of the implemented 400 Hz networked loop (method "sound").

The loop that runs (``netsus.sim.simulate``; ``docs/design-sound.md``) is, at the controller
tick ``T`` (400 Hz), *exactly* a discrete-time linear system whose only uncertainty is
(a) **which sensor sample the hold carries** at each tick and (b) the actuator
effectiveness rho. Everything the network, the trigger and the receiver do -- delays in
``[tau_m, tau_M]``, any trigger decision (periodic, relative, integral, dynamic), FIFO or
drop-stale ordering, packet loss -- only changes *which* past sample is held.

State at the start of tick n (phase ``k = n mod N``, ``h = N T``)::

    xi = [x (plant, 4 or 4 + 8 with the Wk filter); x_c (controller); uf_prev (force of tick n-1);
          b_0 .. b_{K-1} (the last K samples, b_0 the newest)]

Per tick (the simulator's order of events, ``netsus.sim.kernel``):

1. if ``k == 0`` the buffer shifts and ``b_0 <- C1 x + D1 uf_prev`` (the left-limit sample
   ``y(lh^-)``: the force of the previous tick is in it);
2. the hold carries ``b_j`` for one ``j`` whose age ``a = j N + k`` (ticks) lies in
   ``[d_m, A_max]``, ``d_m = ceil(tau_m / T)``;
3. ``u = Cc x_c + Dc y~``, ``uf = rho u``; plant and controller advance one exact ZOH
   step (``netsus.sim.quarter_car.discretise_plant`` in ``S`` sub-steps with ``w = zr'``
   constant on each sub-step, as the simulator does; ``netsus.control.discretise_zoh``).

**Why "keep" is "hold an older sample".** Modelling the hold as a state ``y_hold`` with a
"keep" mode ``y_hold+ = y_hold`` gives that mode an eigenvalue 1, so no strict Lyapunov
inequality holds for any controller (and holding one value forever really does give a
non-decaying loop). The held value is always *some* past sample; what bounds its age is
how many consecutive samples can go undelivered. With at most ``M`` consecutive samples
undelivered (not sent, lost, or overtaken), the sample ``l* = floor((n - d_M)/N)`` or a
later one has been delivered by tick n (FIFO cannot push an arrival past
``l h + tau_M``; drop-stale only drops a sample when a newer one has arrived), so the
held age is at most ``A_max = (M + 1) N + d_M - 1`` ticks, ``d_M = ceil(tau_M / T)``, and at
least ``d_m``. Hence ``K = floor(A_max / N) + 1`` buffered samples, and every real
sequence is one of the mode sequences above.

**Age graph** (``lyapunov="age"``, the default). Let ``l_n`` be the index of the sample held at
tick n and ``a_n = n - N l_n`` its age in ticks. Since ``N l_n = 0 (mod N)``, the phase is
``k = n mod N = a_n mod N`` and the held slot is ``j = floor(n/N) - l_n = a_n div N``: the age
alone fixes the mode ``(k, j)``. The hold replaces its sample only by one with a larger index
(``netsus.sim.kernel._deliver``: ``if lk > held_idx``; FIFO arrivals come in index order,
drop-stale discards an older one), so ``l_{n+1} = l_n + j'`` with ``j' >= 0`` and

    a_{n+1} = a_n + 1            (the same sample; possible only if a_n + 1 <= A_max)
    a_{n+1} = a_n + 1 - j' N     (a sample j' >= 1 periods newer; needs a_{n+1} >= d_m)

with every age in ``[d_m, A_max]`` (above; ``a_n = A_max`` forces ``j' >= 1``). The buffer
shift at ``k = 0`` is consistent with this: ``a_{n+1} = a_n + 1 (mod N)`` is the phase
advancing. Start-up: before the first delivery the hold carries 0, which is the content of
any slot holding a not-yet-taken sample (index < 0; the buffer starts at 0). Take the
virtual ages ``a_n = A_max - ((A_max - n) mod N)``: ``a_n >= A_max - N + 1 = M N + d_M > n``
(the first delivery happens at a tick ``n_1 <= M N + d_M``), so the slot ``a_n div N`` holds
such a zero sample; successive virtual ages are edges (``+1``, or ``+1 - N`` from ``A_max``),
and the step to the first delivered sample ``l >= 0`` (age ``n_1 - N l <= n_1 <= a_{n_1 - 1}``,
``>= d_m``, and ``= a_{n_1 - 1} + 1 (mod N)``) is a ``j' >= 1`` edge. (A sample overtaken under
drop-stale does not break the bound: a newer one has arrived before it.) So every run of the loop, from rest, follows a walk on this graph
(``age_graph``; a random walk: ``random_age_walk``) -- tested against the simulator's hold in
``tests/design/test_switched.py``. The phase model instead lets the hold take any allowed
slot at every tick, also going back to older samples (non-monotone indices).

**Certificate.** Lyapunov matrices indexed by the held age, ``V_n = xi_n' P_{a_n} xi_n``
(a switched Lyapunov function: Daafouz, Riedinger & Iung, IEEE TAC 47(11), 2002, there for
arbitrary switching with one LMI per ordered pair of modes; here one LMI per *admissible*
transition, i.e. per edge of the switching graph, as in the path/graph-dependent Lyapunov
functions of Lee & Dullerud, Automatica 42(2), 2006, and Essick, Lee & Dullerud, IEEE TAC
2014; the networked-control view of delays as switching among a finite set of modes is that of
Hetel, Daafouz & Iung, IEEE TAC 51(10), 2006, and Kruszewski et al., IEEE TCST 20(4), 2012).
For every edge ``a -> a'`` and both rho vertices, with ``(A, L_x)`` the matrices of mode
``(a mod N, a div N)``, the LMI below with ``P_k := P_a`` and ``P_{k+1} := P_{a'}``. Summing along
the walk gives the same conclusions as below. ``lyapunov="phase"``: periodic matrices
``P_0 .. P_{N-1}`` (``P_N = P_0``) and the LMI for every phase k, every slot j allowed at k and
both rho vertices (arbitrary switching of the slot). Setting ``P_a = P_{a mod N}`` in the age
LMIs gives exactly phase LMIs (every edge has ``a' = a + 1 (mod N)``), so "age" is feasible
whenever "phase" is, at the same gamma, and never gives a larger gamma (up to solver
accuracy). Per LMI::

    [[P_k,        0,          A' P_{k+1},   L_x'],
     [0,          g T_s I,    B_w' P_{k+1}, L_w'],
     [P_{k+1} A,  P_{k+1} B_w, P_{k+1},     0   ],
     [L_x,        L_w,        0,            I   ]]  > 0,        g = gamma^2

(``T_s = T / S`` per sub-step input). By Schur complements this is
``[A B_w]' P_{k+1} [A B_w] - diag(P_k, g T_s I) + [L_x L_w]'[L_x L_w] < 0``, i.e.
``V_{k+1}(xi+) - V_k(xi) + int_tick z'z dt < gamma^2 int_tick w^2 dt`` with
``V_k = xi' P_k xi`` (``V_{a'}``, ``V_a`` for "age"). ``int_tick z'z dt = |L_x xi + L_w w|^2`` *exactly* (Van Loan,
IEEE TAC 23(3), 1978: the gramian of ``expm([[A, B, B1], [0, 0, 0]] t)`` weighted by
``[C_z, D_z, 0]``), so the continuous-time output between ticks is included.

**Why two rho vertices suffice for any rho(t).** ``A`` and ``L_x`` depend on rho only
through ``uf = rho u``: they are affine in rho, and the Schur form is affine in
``(A, L_x)`` for fixed ``P``: the matrix at any ``rho in [rho_min, rho_max]`` is the convex
combination of the two vertex matrices, hence positive definite. The per-tick inequality
involves only that tick's rho (held over the tick, as in the simulator) and the common
``P_k``, ``P_{k+1}``; so it holds for every sequence rho_n, i.e. for arbitrary time-varying
rho(t) piecewise constant on ticks. (A quadratic-in-rho form, such as the non-Schur
``A' P A``, would not allow this.)

**Rate-bounded rho** (``rho_rate = d``, a number). The common ``P_a`` above must hold for rho switching
between its extremes every tick, which is a strong claim: a controller can be stable at every constant rho
and unstable when rho alternates at 400 Hz (docs/design-sound.md). For faults that develop no faster than
``|rho_{n+1} - rho_n| <= d`` (``d = 0``: an unknown constant fault) the Lyapunov matrices may depend on
rho, ``V_n = xi' P_{a_n}(rho_n) xi``, and each edge gets a slack matrix ``G`` (de Oliveira, Bernussou &
Geromel, Syst. Control Lett. 37(4), 1999; parameter-dependent Lyapunov functions for rate-bounded parameters as
in Daafouz & Bernussou, Syst. Control Lett. 43(5), 2001)::

    [[P_a(rho),  0,        A(rho)' G',  Lx(rho)'],
     [0,         g T_s I,  B_w' G',     L_w'    ],
     [G A(rho),  G B_w,    G + G' - P_a'(rho+), 0],
     [Lx(rho),   L_w,      0,           I       ]]  > 0

(``_edge_matrix``: it implies the Schur form above with ``P_k = P_a(rho)``, ``P_{k+1} = P_a'(rho+)``).
``P_a(rho)`` is continuous and piecewise affine: the variables are its values at the knots of ``rho_pieces``
equal pieces of ``[rho_min, rho_max]`` (:func:`rho_knots`; one piece: affine, ``P_a + rho P1_a``). On each part
``{rho in piece i, rho+ in piece j, |rho+ - rho| <= d}`` (:func:`rho_regions`, a convex polygon) every block is
affine in ``(rho, rho+)`` jointly (``G``, one per edge and piece ``i``, is constant there), so by concavity of the
smallest eigenvalue the LMI holds on the part if it holds at its vertices; the parts cover every pair a tick can
see. ``P_a(rho) > 0`` everywhere if it holds at the knots. For a constant fault (``d = 0``) with several pieces the
pieces are certified independently instead (no continuity needed: rho never leaves its piece), and the
certificate is the union, gamma the largest. Summing along the walk then proves the same statement
as below for every rho sequence inside the rate bound (and nothing for faster changes: an abrupt jump of rho is
outside the claim). With ``P_a(rho)`` constant and ``G = P_a'`` it is the arbitrary-switching LMI, so a rate
bound never gives a larger gamma, nor does refining the pieces (2 -> 4, say) (up to solver accuracy).

**What it proves.** Summing the inequality from ``xi_0 = 0``: ``||z||_2 <= gamma ||w||_2`` for
every road velocity ``w`` piecewise constant on the sub-steps ``T / S`` (what the simulator
feeds), every delay pattern in ``[tau_m, tau_M]``, every trigger, FIFO or drop-stale
receiver and every loss pattern that leave at most ``M`` consecutive samples undelivered
(for an event trigger: set its maximum interval ``h_M <= (M + 1) h``), and every rho(t) in
``[rho_min, rho_max]``; with ``w = 0``, exponential stability (``V`` decreases by a factor
``< 1`` each tick, ``P_k`` bounded above and below). **Not covered:** road velocity varying
inside a sub-step (continuous ``w``; the sampled gain tends to the continuous one as ``S``
grows), more than ``M`` consecutive undelivered samples (an event trigger with a longer
``h_M``: validated by simulation only), clock drift between sensor and controller, and
anything not in the linear 400 Hz model (the model *is* the implemented system).

Numerics (``design/method-notes.md``): diagonal state balancing, force in kN, the output
normalised by the passive level, ``P_k <= p_max I``, strictness margin, every LMI re-checked
in numpy at the returned point (``_sdp.recheck``); Clarabel.
"""
from __future__ import annotations

import math
import time
import dataclasses
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..control import ControllerMatrices, DOFController, discretise_zoh
from ..sim.quarter_car import discretise_plant
from ._sdp import LmiCheck, raise_on_failures, recheck, solve_problem
from .errors import InfeasibleError

__all__ = ["SwitchedModel", "switched_model", "SwitchedCertificate", "certify_switched", "passive_sampled_gain",
           "constant_delay_modes", "run_modes", "output_energy_factor", "tick_energy_rows", "age_graph", "age_slots",
           "admissible_ages",
           "random_age_walk", "periodic_sequence_gain", "held_ages", "LYAPUNOV_KINDS"]


def _psd_sqrt_rows(M: np.ndarray, rtol: float = 1e-13) -> np.ndarray:
    """``L`` with ``L' L = M`` (M symmetric PSD), rows of the non-negligible eigen-directions."""
    Ms = 0.5 * (M + M.T)
    ev, V = np.linalg.eigh(Ms)
    keep = ev > rtol * max(1.0, float(np.max(np.abs(ev))))
    return (V[:, keep] * np.sqrt(ev[keep])).T


def output_energy_factor(A, B, B1, Cz, Dz, dt: float, Dw=None) -> np.ndarray:
    """``L0`` with ``int_0^dt z'z = |L0 [x; uf; w]|^2`` for ``z = Cz x + Dz uf + Dw w``, uf and w held.

    Van Loan (1978): with ``F = [[A, B, B1], [0, 0, 0]]`` and ``H = [Cz, Dz, Dw]`` (``Dw`` 0 unless given),
    ``M0 = int_0^dt e^{F' t} H' H e^{F t} dt`` is the (2,2) block product of
    ``expm([[-F', H'H], [0, F]] dt)``.
    """
    n, m = A.shape[0], 2
    F = np.zeros((n + m, n + m))
    F[:n, :n], F[:n, n], F[:n, n + 1] = A, np.ravel(B), np.ravel(B1)
    rz = np.atleast_2d(Cz).shape[0]
    Dw = np.zeros((rz, 1)) if Dw is None else np.asarray(Dw, float).reshape(rz, 1)
    H = np.hstack([np.atleast_2d(Cz), np.atleast_2d(Dz).reshape(-1, 1), Dw])
    Q = H.T @ H
    k = n + m
    E = scipy.linalg.expm(np.block([[-F.T, Q], [np.zeros((k, k)), F]]) * dt)
    M0 = E[k:, k:].T @ E[:k, k:]
    return _psd_sqrt_rows(M0)


def tick_energy_rows(A, B, B1, Cz, Dz, dt: float, S: int, Dw=None, with_step: bool = False):
    """``L`` with ``int_tick z'z dt = |L [x; uf; w_1 .. w_S]|^2`` over one tick of ``S`` sub-steps of ``dt``
    (``uf`` held over the tick, ``w_s`` over sub-step ``s``), ``z = Cz x + Dz uf + Dw w``: the sub-steps'
    :func:`output_energy_factor` composed with the exact ZOH steps (``discretise_plant``). With
    ``with_step`` also the tick map ``(Phi, Gu, Gw)``: ``x+ = Phi x + Gu uf + Gw w``."""
    npl = A.shape[0]
    Phs, Gus, Gws = discretise_plant(A, B, B1, dt)
    L0 = output_energy_factor(A, B, B1, Cz, Dz, dt, Dw)      # rows x (npl + 2)
    # compose the S sub-steps: x_s = Fx[s] x + Fu[s] uf + Fw[s] w
    Fx, Fu, Fw = np.eye(npl), np.zeros(npl), np.zeros((npl, S))
    rows = []
    for s in range(S):
        Ls = np.zeros((L0.shape[0], npl + 1 + S))
        Ls[:, :npl] = L0[:, :npl] @ Fx
        Ls[:, npl] = L0[:, :npl] @ Fu + L0[:, npl]
        Ls[:, npl + 1:] = L0[:, :npl] @ Fw
        Ls[:, npl + 1 + s] += L0[:, npl + 1]
        rows.append(Ls)
        Fx, Fu, Fw = Phs @ Fx, Phs @ Fu + Gus, Phs @ Fw
        Fw[:, s] += Gws
    L = _psd_sqrt_rows(sum(R.T @ R for R in rows))
    return (L, (Fx, Fu, Fw)) if with_step else L


@dataclass(frozen=True)
class SwitchedModel:
    """The tick-rate switched model (see the module docstring).

    ``modes[k]`` lists ``(j, A0, A1, L0x, L1x)`` for phase k and held buffer slot j:
    ``xi+ = (A0 + rho A1) xi + Bw w``, ``int z'z = |(L0x + rho L1x) xi + Lw w|^2``.
    ``ages[k]`` the held ages (ticks) of the modes. ``w`` has ``S`` entries (one per sub-step).
    """

    T: float
    N: int
    S: int
    d_min: int
    d_max: int
    age_max: int
    K: int
    n_plant: int
    n_ctrl: int
    modes: tuple
    Bw: np.ndarray
    Lw: np.ndarray
    rho_min: float
    rho_max: float
    max_missed: int
    output: str
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        return self.Bw.shape[0]

    def mode_matrices(self, k: int, j: int, rho: float):
        """``(A, Lx)`` of phase k, held slot j, at rho."""
        for (jj, A0, A1, L0, L1) in self.modes[k]:
            if jj == j:
                return A0 + rho * A1, L0 + rho * L1
        raise ValueError(f"slot {j} cannot be held at phase {k} (allowed ages {self.d_min}..{self.age_max} ticks)")


def _plant_for_output(problem, output: str):
    """Continuous plant (A, B, B1, C1, D1, Cz, Dz) for the certified output.

    ``"paper"``: z = [zs''; x1] (C2, D2 of eq. 2). ``"wk"``: the plant with the ISO 2631-1 Wk
    filter on zs'' (``sound_objective.wk_filter``), z = a_wk.
    """
    q = problem.plant
    if output == "paper":
        return q.A, q.B, q.B1, q.C1, q.D1, q.C2, q.D2
    if output == "wk":
        from .sound_objective import wk_augmented_plant

        A, B, B1, C1, Cz = wk_augmented_plant(q)
        return A, B, B1, C1, q.D1, Cz, np.zeros((1, 1))
    raise ValueError(f"output = {output!r} is not known; allowed: 'paper', 'wk'")


def switched_model(problem, controller: ControllerMatrices | None, *, max_missed: int = 0, substeps: int = 4,
                   output: str = "paper") -> SwitchedModel:
    """Build the switched model of ``problem`` with a fixed controller (None: passive, u = 0).

    max_missed : M, the most consecutive sensor samples that may go undelivered (0: every sample is
        delivered, e.g. periodic transmission without loss; any delay pattern in [tau_m, tau_M])
    substeps : S, road-velocity pieces per tick (the simulator's default is 4)
    output : "paper" (z = [zs''; x1]) or "wk" (Wk-weighted zs'')
    """
    M = int(max_missed)
    if M < 0:
        raise ValueError(f"max_missed = {max_missed} must be >= 0 (consecutive undelivered samples)")
    S = int(substeps)
    if S < 1:
        raise ValueError(f"substeps = {substeps} must be >= 1")
    net = problem.network
    T, N = net.controller_period, net.ticks_per_sample
    dm = int(math.ceil(net.delay_min / T - 1e-9))
    dM = int(math.ceil(net.delay_max / T - 1e-9))
    amax = (M + 1) * N + dM - 1
    K = amax // N + 1
    A, B, B1, C1, D1, Cz, Dz = _plant_for_output(problem, output)
    npl = A.shape[0]
    if controller is None:
        controller = ControllerMatrices(A=np.zeros((0, 0)), B=np.zeros((0, 1)), C=np.zeros((1, 0)))
    nc = controller.order
    Ad, Bd, _ = discretise_zoh(controller, T) if nc else (np.zeros((0, 0)), np.zeros((0, 1)), None)
    if controller.has_delay_term:
        raise ValueError("the switched certificate takes controllers without the delayed-state term B_delay")
    dt = T / S
    Lfull, (Phi, Gu, Gw) = tick_energy_rows(A, B, B1, Cz, Dz, dt, S, with_step=True)
    n = npl + nc + 1 + K
    ix, ic, iu, ib = slice(0, npl), slice(npl, npl + nc), npl + nc, npl + nc + 1
    I = np.eye(n)
    modes = []
    for k in range(N):
        Sh = I.copy()                                          # buffer after step 1
        if k == 0:
            Sh[ib:, :] = 0.0
            Sh[ib, ix] = C1[0]
            Sh[ib, iu] = D1[0, 0]
            for i in range(1, K):
                Sh[ib + i, ib + i - 1] = 1.0
        lst = []
        for j in range(K):
            age = j * N + k
            if not (dm <= age <= amax):
                continue
            yt = Sh[ib + j]                                    # held value as a row of xi
            U = (controller.C @ I[ic] if nc else np.zeros((1, n))) + controller.D[0, 0] * yt[None, :]
            A0 = np.zeros((n, n)); A1 = np.zeros((n, n))
            A0[ix] = Phi @ I[ix]
            A1[ix] = np.outer(Gu, U[0])
            if nc:
                A0[ic] = Ad @ I[ic] + np.outer(Bd[:, 0], yt)
            A1[iu] = U[0]
            A0[ib:] = Sh[ib:]
            L0x = Lfull[:, :npl] @ I[ix]
            L1x = np.outer(Lfull[:, npl], U[0])
            lst.append((j, A0, A1, L0x, L1x))
        modes.append(tuple(lst))
    Bw = np.zeros((n, S)); Bw[ix] = Gw
    Lw = Lfull[:, npl + 1:]
    f = problem.faults
    return SwitchedModel(T=T, N=N, S=S, d_min=dm, d_max=dM, age_max=amax, K=K, n_plant=npl, n_ctrl=nc,
                         modes=tuple(modes), Bw=Bw, Lw=Lw, rho_min=f.effectiveness_min, rho_max=f.effectiveness_max,
                         max_missed=M, output=output,
                         info={"ages": [[j * N + k for (j, *_r) in modes[k]] for k in range(N)]})


def constant_delay_modes(model: SwitchedModel, delay_ticks: int, n_ticks: int) -> np.ndarray:
    """Held slot per tick for periodic transmission and a constant delay (every sample delivered)."""
    d = int(delay_ticks)
    out = np.empty(n_ticks, dtype=int)
    for n in range(n_ticks):
        l_new = (n - d) // model.N                 # newest sample delivered by tick n
        out[n] = (n // model.N) - l_new            # its buffer slot at this phase
    return out


def run_modes(model: SwitchedModel, slots, rhos, w: np.ndarray, xi0=None):
    """Run the switched model along a mode sequence; returns ``(xi (n_ticks+1, n), energy per tick)``.

    ``slots[n]`` held buffer slot at tick n; ``rhos[n]`` effectiveness; ``w`` (n_ticks, S).
    """
    n_t = len(slots)
    xi = np.zeros(model.n) if xi0 is None else np.asarray(xi0, float).copy()
    X = np.empty((n_t + 1, model.n)); X[0] = xi
    E = np.empty(n_t)
    for n in range(n_t):
        A, Lx = model.mode_matrices(n % model.N, int(slots[n]), float(rhos[n]))
        e = Lx @ xi + model.Lw @ w[n]
        E[n] = float(e @ e)
        xi = A @ xi + model.Bw @ w[n]
        X[n + 1] = xi
    return X, E


@dataclass(frozen=True)
class SwitchedCertificate:
    """Result of :func:`certify_switched`."""

    certified: bool
    gamma: float | None
    status: str
    margins: dict
    model: SwitchedModel
    solve_seconds: float
    n_lmis: int
    lmi_size: int
    n_variables: int
    P: tuple | None = None
    message: str = ""
    lyapunov: str = "phase"
    P_keys: tuple | None = None
    n_solves: int | None = None
    rho_rate: float | None = None
    P_knots: tuple | None = None
    rho_knots: tuple | None = None
    pieces: tuple | None = None

    def lyapunov_matrix(self, index: int, rho: float | None = None) -> np.ndarray:
        """``P`` of the ``index``-th key (``P_keys``) at effectiveness ``rho`` (SI coordinates): the common matrix,
        or, with a rate bound, the piecewise-linear interpolation of the knot matrices at ``rho_knots``, or, for a
        constant fault certified in independent pieces, that of the piece holding ``rho``."""
        if self.pieces is not None:                       # independent constant-fault pieces
            for c in self.pieces:
                if c.model.rho_min - 1e-12 <= rho <= c.model.rho_max + 1e-12:
                    return c.lyapunov_matrix(index, rho)
            raise ValueError(f"rho = {rho} is outside the certified interval [{self.rho_knots[0]:g}, "
                             f"{self.rho_knots[-1]:g}]")
        if self.P_knots is None:
            return self.P[index]
        kn = self.rho_knots
        if len(kn) > 1 and not (kn[0] - 1e-12 <= rho <= kn[-1] + 1e-12):
            raise ValueError(f"rho = {rho} is outside the certified interval [{kn[0]:g}, {kn[-1]:g}]")
        piece = min(max(int(np.searchsorted(kn, rho, side="right")) - 1, 0), max(len(kn) - 2, 0))
        return sum(c * self.P_knots[index][q] for q, c in _knot_weights(kn, piece, rho))

    def rho_claim(self) -> str:
        """The class of effectiveness sequences the proof covers."""
        m = self.model
        box = f"[{m.rho_min:g}, {m.rho_max:g}]"
        if self.rho_rate is None:
            return f"every time-varying rho(t) in {box} (held over ticks, switching arbitrarily)"
        if self.rho_rate == 0:
            return f"every constant (unknown) rho in {box}"
        return (f"every rho(t) in {box} held over ticks with |rho_(n+1) - rho_n| <= {self.rho_rate:g} per tick "
                f"(|d rho/dt| <= {self.rho_rate / m.T:g} 1/s)")

    def coverage(self) -> dict:
        m = self.model
        return {
            "proven_statement": ("exponential stability and ||z||_2 <= gamma ||w||_2 (zero initial state) of the 400 Hz loop for "
                       f"every delay pattern in [tau_m, tau_M] (held sample age {m.d_min}..{m.age_max} ticks), every "
                       f"trigger (periodic, relative, integral, dynamic) and loss pattern with at most {m.max_missed} "
                       "consecutive undelivered samples, FIFO or drop-stale receiver, and " + self.rho_claim()),
            "input_class": f"road velocity w = zr' piecewise constant on T/{m.S} = {m.T / m.S * 1e3:g} ms (as the simulator)",
            "output": {"paper": "z = [zs''; x1] (C2, D2 of eq. 2), continuous time between ticks (Van Loan)",
                       "wk": "ISO 2631-1 Wk-weighted zs'' (continuous time between ticks)"}[m.output],
            "not_covered": [
                "road velocity varying inside a sub-step (continuous w)",
                f"more than {m.max_missed} consecutive undelivered samples (an event trigger needs h_M <= "
                f"{(m.max_missed + 1)} h to be covered; longer gaps are validated by simulation only)",
                "sensor/controller clock drift; non-linear plant effects (the linear 400 Hz model is the implemented system)",
            ] + ([] if self.rho_rate is None else
                 ["rho changing faster than the rate bound (an abrupt fault, a jump of rho, is NOT covered unless the "
                  "rate bound allows it; rho_rate = None covers every switching sequence)"]),
        }

    def to_dict(self) -> dict:
        m = self.model
        return {"kind": "switched tick-rate LMI (netsus.design.switched)", "certified": self.certified,
                "gamma": self.gamma, "status": self.status, "message": self.message,
                "max_missed": m.max_missed, "held_age_ticks": [m.d_min, m.age_max], "buffer_samples": m.K,
                "substeps": m.S, "output": m.output, "n_lmis": self.n_lmis, "lmi_size": self.lmi_size,
                "n_variables": self.n_variables, "solve_seconds": self.solve_seconds, "lyapunov": self.lyapunov,
                "n_solves": self.n_solves, "rho_rate_per_tick": self.rho_rate,
                "rho_pieces": None if self.rho_knots is None else max(len(self.rho_knots) - 1, 1),
                "min_margin": (min(self.margins.values()) if self.margins else None), **self.coverage()}


def _balance(model: SwitchedModel, rho: float) -> np.ndarray:
    """Diagonal similarity (powers of 2) balancing the mean of |A| over the modes (and |Bw|)."""
    acc = np.zeros((model.n, model.n))
    for lst in model.modes:
        for (_j, A0, A1, _l0, _l1) in lst:
            acc += np.abs(A0 + rho * A1)
    acc += np.abs(model.Bw).sum(axis=1, keepdims=True) @ np.ones((1, model.n)) / model.n
    acc[np.diag_indices(model.n)] += 1e-12
    _, (sca, _) = scipy.linalg.matrix_balance(acc, permute=False, separate=True)
    return np.diag(sca)


LYAPUNOV_KINDS = ("age", "phase")


def age_graph(model: SwitchedModel) -> tuple[tuple[int, ...], tuple[tuple[int, int], ...]]:
    """Held ages and the allowed age transitions ``a -> a'`` (module docstring, "Age graph").

    Ages ``d_m .. A_max`` (every integer: ``a = j N + k``, phase ``k = a mod N``, slot ``j = a div N``);
    ``a -> a + 1`` (the same sample, only if ``a + 1 <= A_max``) and ``a -> a + 1 - j N``, ``j >= 1`` (a
    sample ``j`` sensor periods newer), as long as the new age is ``>= d_m``.
    """
    N = model.N
    ages = tuple(range(model.d_min, model.age_max + 1))
    trans = []
    for a in ages:
        for j in range(0, (a + 1 - model.d_min) // N + 1):
            b = a + 1 - j * N
            if model.d_min <= b <= model.age_max:
                trans.append((a, b))
    return ages, tuple(trans)


def held_ages(model: SwitchedModel, applied_tick, n_ticks: int) -> np.ndarray:
    """Held age per tick of a simulator run (``SimResult.applied_time / T``), with the virtual start-up ages.

    Tick n holds the newest delivered sample ``l_n = max{l : applied_l <= n}``, age ``n - N l_n``;
    before the first delivery, ``A_max - ((A_max - n) mod N)`` (module docstring, "Age graph").
    """
    app = np.asarray(applied_tick, dtype=float)
    out = np.empty(n_ticks, dtype=int)
    held = -1
    order = sorted((int(round(t)), l) for l, t in enumerate(app) if np.isfinite(t) and t >= 0)
    i = 0
    for n in range(n_ticks):
        while i < len(order) and order[i][0] <= n:
            held = max(held, order[i][1])
            i += 1
        out[n] = n - model.N * held if held >= 0 else model.age_max - ((model.age_max - n) % model.N)
    return out


def age_slots(model: SwitchedModel, ages, n0: int = 0) -> np.ndarray:
    """Held buffer slots ``j = a div N`` of an age sequence starting at tick ``n0``; checks the phases."""
    ages = np.asarray(ages, dtype=int)
    n = n0 + np.arange(len(ages))
    if np.any(ages % model.N != n % model.N):
        raise ValueError("age sequence inconsistent with the tick phase (a mod N must equal n mod N)")
    return ages // model.N


def admissible_ages(model: SwitchedModel, ages) -> bool:
    """True when every step of ``ages`` is an edge of :func:`age_graph` (FIFO / drop-stale, at most M missed)."""
    _, trans = age_graph(model)
    edges = set(trans)
    a = [int(x) for x in ages]
    return all(model.d_min <= x <= model.age_max for x in a) and all((x, y) in edges for x, y in zip(a[:-1], a[1:]))


def random_age_walk(model: SwitchedModel, n_ticks: int, rng, start: int | None = None, p_new: float = 0.5) -> np.ndarray:
    """A random walk on :func:`age_graph` (an admissible held-age sequence, phase of tick 0 = start mod N)."""
    ages, trans = age_graph(model)
    succ = {a: [b for (x, b) in trans if x == a] for a in ages}
    a = int(start if start is not None else rng.choice([x for x in ages if x % model.N == 0]))
    out = np.empty(n_ticks, dtype=int)
    for i in range(n_ticks):
        out[i] = a
        nxt = succ[a]
        same = [b for b in nxt if b == a + 1]
        newer = [b for b in nxt if b != a + 1]
        if same and (not newer or rng.random() > p_new):
            a = same[0]
        else:
            a = int(rng.choice(newer))
    return out


def periodic_sequence_gain(model: SwitchedModel, slots, rhos, n0: int = 0, n_freq: int = 600) -> tuple[float, float]:
    """Exact L2 gain (and the monodromy spectral radius) of the switched model repeating one mode cycle.

    ``slots[i]``, ``rhos[i]`` (i = 0..L-1) the held slot and rho at tick ``n0 + i``; ``L`` a multiple of N so
    the cycle repeats with the same phases. The L-periodic system is lifted to an LTI system
    (``xi_L = Phi xi_0 + Gam W``, ``E = Hx xi_0 + Hw W``) whose H-infinity norm, from the per-sub-step road
    velocity (energy ``T_s |W|^2``) to the exact output energy, is evaluated on a frequency grid refined around
    its peak: a lower bound, converging to the exact value, on the worst-case gain over all admissible mode
    sequences (independent of the LMI; ``inf`` when the cycle is unstable).
    """
    L = len(slots)
    if L % model.N:
        raise ValueError("the cycle length must be a multiple of N (ticks per sensor sample)")
    n, S = model.n, model.S
    nl = model.Lw.shape[0]
    Phi = np.eye(n)
    Gam = np.zeros((n, L * S))
    Hx = np.zeros((L * nl, n))
    Hw = np.zeros((L * nl, L * S))
    for i in range(L):
        A, Lx = model.mode_matrices((n0 + i) % model.N, int(slots[i]), float(rhos[i]))
        Hx[i * nl:(i + 1) * nl] = Lx @ Phi
        Hw[i * nl:(i + 1) * nl] = Lx @ Gam
        Hw[i * nl:(i + 1) * nl, i * S:(i + 1) * S] += model.Lw
        Phi = A @ Phi
        Gam = A @ Gam
        Gam[:, i * S:(i + 1) * S] += model.Bw
    radius = float(np.max(np.abs(np.linalg.eigvals(Phi))))
    if radius >= 1.0:
        return float("inf"), radius
    Ih = np.eye(n)

    def sig(th):
        G = Hw + Hx @ np.linalg.solve(np.exp(1j * th) * Ih - Phi, Gam)
        return float(np.linalg.svd(G, compute_uv=False)[0])

    ths = np.concatenate([[0.0], np.logspace(-5, np.log10(np.pi), n_freq)])
    vals = np.array([sig(t) for t in ths])
    i = int(np.argmax(vals))
    lo, hi = ths[max(i - 1, 0)], ths[min(i + 1, len(ths) - 1)]
    best = max(float(np.max(vals)), max(sig(t) for t in np.linspace(lo, hi, 200)))
    return best / math.sqrt(model.T / S), radius


def _solve_clean(prob, solver: str, verbose: bool):
    """Solve a feasibility/margin problem; Clarabel without presolve and with a small static regularisation.

    With Clarabel's defaults the margin problem of the age LMI often stops "optimal" far from its optimum
    (measured: t* = -6.7e-6 where the phase solution embedded in the same LMIs gives +4.1e-5); these settings
    gave the expected ordering (age <= phase) in every case tried. Only the optimality of gamma depends on
    it: every returned point is re-checked in numpy.
    """
    import cvxpy as cp

    if solver.upper() != "CLARABEL":
        return solve_problem(prob, solver, max_iters=500, verbose=verbose, tolerance=1e-8)
    t0 = time.perf_counter()
    try:
        prob.solve(solver=solver, verbose=verbose, max_iter=500, max_threads=1, tol_feas=1e-8, tol_gap_abs=1e-8,
                   tol_gap_rel=1e-8, presolve_enable=False, static_regularization_constant=1e-10)
    except cp.error.SolverError:
        return "solver_error", time.perf_counter() - t0
    return str(prob.status), time.perf_counter() - t0


def _check_rate(rho_rate) -> float:
    r = float(rho_rate)
    if not (r >= 0.0 and math.isfinite(r)):
        raise ValueError(f"rho_rate = {rho_rate} must be a finite number >= 0 (effectiveness change per tick, 1/tick)")
    return r


def _clip_band(box, d: float) -> tuple[tuple[float, float], ...]:
    """Vertices of ``box = (a, b, c, e)`` (rho in [a, b], rho+ in [c, e]) cut by the band ``|rho+ - rho| <= d``
    (Sutherland-Hodgman clipping of the rectangle by two half-planes); empty if they meet in less than a segment."""
    a, b, c, e = box
    if d == 0.0:
        s0, s1 = max(a, c), min(b, e)
        return ((s0, s0), (s1, s1)) if s1 > s0 else ()
    poly = [(a, c), (b, c), (b, e), (a, e)]
    for sgn in (1.0, -1.0):                               # keep sgn (rho+ - rho) <= d
        f = [sgn * (y - x) - d for (x, y) in poly]
        out = []
        for k in range(len(poly)):
            p0, p1, f0, f1 = poly[k], poly[(k + 1) % len(poly)], f[k], f[(k + 1) % len(poly)]
            if f0 <= 0.0:
                out.append(p0)
            if (f0 < 0.0 < f1) or (f1 < 0.0 < f0):
                t = f0 / (f0 - f1)
                out.append((p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])))
        poly = out
        if not poly:
            return ()
    pts = []
    for q in poly:
        if all(abs(q[0] - r[0]) > 1e-15 or abs(q[1] - r[1]) > 1e-15 for r in pts):
            pts.append(q)
    return tuple(pts) if len(pts) >= 2 else ()


def rho_knots(rho_min: float, rho_max: float, pieces: int = 1) -> tuple[float, ...]:
    """The knots of the piecewise-affine ``P_a(rho)``: ``pieces`` equal pieces of ``[rho_min, rho_max]``."""
    k = int(pieces)
    if k < 1:
        raise ValueError(f"rho_pieces = {pieces} must be an integer >= 1")
    lo, hi = float(rho_min), float(rho_max)
    return (lo,) if hi == lo else tuple(float(x) for x in np.linspace(lo, hi, k + 1))


def rho_regions(rho_min: float, rho_max: float, rho_rate: float, pieces: int = 1):
    """``((i, j, vertices), ...)``: the pairs ``(rho_n, rho_{n+1})`` with ``|rho_{n+1} - rho_n| <= rho_rate``, split
    by the pieces ``i`` of ``rho_n`` and ``j`` of ``rho_{n+1}`` (:func:`rho_knots`); each part is a convex polygon on
    which the edge LMI is affine, so its vertices suffice. A single point interval gives ``((0, 0, ((r, r),)),)``."""
    d = _check_rate(rho_rate)
    kn = rho_knots(rho_min, rho_max, pieces)
    if len(kn) == 1:
        return ((0, 0, ((kn[0], kn[0]),)),)
    out = []
    for i in range(len(kn) - 1):
        for j in range(len(kn) - 1):
            v = _clip_band((kn[i], kn[i + 1], kn[j], kn[j + 1]), d)
            if v:
                out.append((i, j, v))
    return tuple(out)


def rho_vertices(rho_min: float, rho_max: float, rho_rate: float | None) -> tuple[tuple[float, float], ...]:
    """Vertices ``(rho_n, rho_{n+1})`` of the effectiveness pairs one tick may see (one piece).

    ``rho_rate`` None: arbitrary switching (only ``rho_n`` matters then: the two ends, see
    :func:`certify_switched`). Otherwise the polygon ``{rho, rho+ in [rho_min, rho_max], |rho+ - rho| <= rho_rate}``
    (the square cut by a band): ``(rho_min, rho_min), (rho_min, rho_min + d), (rho_max - d, rho_max),
    (rho_max, rho_max), (rho_max, rho_max - d), (rho_min + d, rho_min)`` with ``d = min(rho_rate, rho_max - rho_min)``;
    ``rho_rate = 0`` (a constant fault) leaves the diagonal's two ends.
    """
    lo, hi = float(rho_min), float(rho_max)
    if rho_rate is None:
        return tuple((r, r) for r in sorted({lo, hi}))
    return rho_regions(lo, hi, rho_rate, 1)[0][2]


@dataclass(frozen=True)
class _Block:
    """One LMI: edge ``kl -> kr`` at the vertex ``(rho, rho_next)`` (scaled ``A``, ``Lx``); ``slack`` names its G;
    ``wl``, ``wr``: the knot weights ``((q, c), ...)`` of ``P_kl(rho)`` and ``P_kr(rho_next)`` (None: no rho
    dependence)."""

    label: str
    kl: object
    kr: object
    A: np.ndarray
    Lx: np.ndarray
    rho: float
    rho_next: float
    slack: object = None
    wl: tuple | None = None
    wr: tuple | None = None


def _knot_weights(knots, piece: int, rho: float) -> tuple:
    """``P(rho) = sum c_q P_q`` on piece ``piece`` (linear interpolation between its two knots)."""
    if len(knots) == 1:
        return ((0, 1.0),)
    a, b = knots[piece], knots[piece + 1]
    w = min(max((rho - a) / (b - a), 0.0), 1.0)
    return ((piece, 1.0 - w), (piece + 1, w))


def _lmi_blocks(mdl: SwitchedModel, lyapunov: str, Di, Dg, sc, rho_rate: float | None = None, rho_pieces: int = 1):
    """Lyapunov-matrix keys and one :class:`_Block` per LMI (edge x rho vertex, or edge x region x vertex)."""
    if lyapunov == "phase":
        keys = tuple(range(mdl.N))
        edges = [(f"phase {k}, slot {j}", k, (k + 1) % mdl.N, (k, j), m)
                 for k in range(mdl.N) for m in mdl.modes[k] for j in (m[0],)]
    elif lyapunov == "age":
        keys, trans = age_graph(mdl)
        edges = [(f"age {a} -> {b}", a, b, (a, b), next(m for m in mdl.modes[a % mdl.N] if m[0] == a // mdl.N))
                 for (a, b) in trans]
    else:
        raise ValueError(f"lyapunov = {lyapunov!r} is not known; allowed: {', '.join(LYAPUNOV_KINDS)}")
    out = []
    if rho_rate is None:
        for (lab, kl, kr, edge, (_j, A0, A1, L0, L1)) in edges:
            for (r, _rn) in rho_vertices(mdl.rho_min, mdl.rho_max, None):
                out.append(_Block(f"{lab}, rho {r:g}", kl, kr, Di @ (A0 + r * A1) @ Dg, sc * (L0 + r * L1) @ Dg, r, r))
        return keys, out
    knots = rho_knots(mdl.rho_min, mdl.rho_max, rho_pieces)
    regions = rho_regions(mdl.rho_min, mdl.rho_max, rho_rate, rho_pieces)
    for (lab, kl, kr, edge, (_j, A0, A1, L0, L1)) in edges:
        for (i, j, verts) in regions:
            for (r, rn) in verts:
                out.append(_Block(f"{lab}, rho {r:g} -> {rn:g}" + (f" (pieces {i}, {j})" if len(knots) > 2 else ""),
                                  kl, kr, Di @ (A0 + r * A1) @ Dg, sc * (L0 + r * L1) @ Dg, r, rn,
                                  slack=(edge, i), wl=_knot_weights(knots, i, r), wr=_knot_weights(knots, j, rn)))
    return keys, out


def _lyap(V: dict, key, weights=None):
    """``P_key`` (no rho dependence) or ``sum c_q P_key,q`` over the knot weights."""
    if weights is None:
        return V[("P", key)]
    return sum(c * V[("P", key, q)] for q, c in weights)


def _knot_list(knots):
    """Weights selecting each knot matrix (positivity and the bound are imposed at the knots; the interpolation
    between two positive definite knot matrices is positive definite); ``(None,)`` without rho dependence."""
    return tuple(((q, 1.0),) for q in range(len(knots))) if knots else (None,)


def _edge_matrix(bmat, V: dict, b: _Block, gam, Bw, Lw):
    """The LMI matrix of one block (module docstring), in cvxpy (``bmat = cp.bmat``) or numpy (``np.block``).

    Without a slack (arbitrary rho): ``[[P_k, 0, A' P+, Lx'], [0, g I, Bw' P+, Lw'], [P+ A, P+ Bw, P+, 0],
    [Lx, Lw, 0, I]]``. With the slack G of the edge (rate-bounded rho, de Oliveira, Bernussou & Geromel,
    Syst. Control Lett. 37(4), 1999): ``P+ A -> G A``, ``P+ Bw -> G Bw`` and the (3,3) block ``G + G' - P+``,
    with ``P_k = P_k(rho)``, ``P+ = P_{k'}(rho_next)``. Since ``(G - P+) P+^{-1} (G - P+)' >= 0``, i.e.
    ``G P+^{-1} G' >= G + G' - P+``, the matrix with the (3,3) block ``G P+^{-1} G'`` is positive definite too
    (and ``G`` is non-singular); the congruence ``diag(I, I, G^{-1}, I)`` turns it into the slack-free form with
    ``P+^{-1}`` in that block, whose Schur complement is ``[A Bw]' P+ [A Bw] - diag(P_k, g I) + [Lx Lw]'[Lx Lw] < 0``.
    ``G = P+`` recovers the slack-free form exactly.
    """
    n, S, nl = b.A.shape[0], Bw.shape[1], Lw.shape[0]
    Pk = _lyap(V, b.kl, b.wl)
    Pn = _lyap(V, b.kr, b.wr)
    if b.slack is None:
        GA, GB, C = Pn @ b.A, Pn @ Bw, Pn
    else:
        G = V[("G", b.slack)]
        GA, GB, C = G @ b.A, G @ Bw, G + G.T - Pn
    Z = np.zeros
    return bmat([[Pk, Z((n, S)), GA.T, b.Lx.T],
                 [Z((S, n)), gam * np.eye(S), GB.T, Lw.T],
                 [GA, GB, C, Z((n, nl))],
                 [b.Lx, Lw, Z((nl, n)), np.eye(nl)]])


def certify_switched(problem, controller, *, max_missed: int = 0, substeps: int = 4, output: str = "paper",
                     lyapunov: str = "age", gamma_ref: float | None = None, margin: float = 1e-7,
                     p_max: float = 1e6, backoff: float = 1e-3, solver: str = "CLARABEL",
                     raise_on_fail: bool = False, model: SwitchedModel | None = None, tolerance: float = 1e-8,
                     verbose: bool = False, g_max: float = 1e4, bisect_rtol: float = 0.02,
                     try_direct: bool = True, rho_rate: float | None = None,
                     rho_pieces: int = 1) -> SwitchedCertificate:
    """Minimise gamma^2 subject to the switched LMIs; re-check in numpy.

    ``controller``: a fixed ``DOFController`` / ``ControllerMatrices`` or None (passive).
    ``lyapunov``: ``"age"`` (default; one ``P_a`` per held age, one LMI per edge ``a -> a'`` of the age
    graph: the switched Lyapunov function of Daafouz, Riedinger & Iung, IEEE TAC 47(11), 2002, on the
    constrained switching graph, Lee & Dullerud, Automatica 42(2), 2006; Essick, Lee & Dullerud, IEEE TAC
    59(6), 2014) or ``"phase"`` (``P_k``, k = n mod N, and arbitrary switching among the held slots allowed at
    each phase; the special case ``P_a = P_{a mod N}`` of ``"age"``, so never a lower gamma).
    ``gamma_ref`` normalises the output (default: the continuous passive H-infinity level).
    ``rho_rate``: None (default) proves the claim for every rho sequence, switching arbitrarily every tick
    (common ``P_a`` for all rho). A number ``d >= 0`` proves it for every sequence with
    ``|rho_{n+1} - rho_n| <= d`` per tick (``d = 0``: an unknown constant fault), with rho-dependent
    ``P_a(rho)``, affine on each of ``rho_pieces`` equal pieces of the interval and continuous (the knot matrices
    are the variables), and one slack ``G`` per edge and piece (module docstring, "Rate-bounded rho"); for
    ``d = 0`` and several pieces, each piece is certified on its own and the union is returned (``pieces``).
    Returns a :class:`SwitchedCertificate` (``certified=False`` with the reason if infeasible,
    unless ``raise_on_fail``).
    """
    import cvxpy as cp

    if isinstance(controller, DOFController):
        if controller.scheduled:
            raise ValueError("certify_switched takes a fixed (unscheduled) controller")
        controller = controller.at(1.0)
    mdl = model or switched_model(problem, controller, max_missed=max_missed, substeps=substeps, output=output)
    if gamma_ref is None:
        gamma_ref = passive_continuous_gain(problem, output)
    if rho_rate is None and int(rho_pieces) != 1:
        raise ValueError(f"rho_pieces = {rho_pieces} needs a rate bound (rho_rate); without one P_a is common to all rho")
    if rho_rate is not None and _check_rate(rho_rate) == 0.0 and int(rho_pieces) > 1 and mdl.rho_max > mdl.rho_min:
        # a constant fault: the Lyapunov functions of different rho need not be related, so the pieces are
        # certified independently (each a constant-fault certificate on its sub-interval; together they cover
        # every constant rho in the interval, gamma = the largest)
        kn = rho_knots(mdl.rho_min, mdl.rho_max, rho_pieces)
        subs = []
        for lo, hi in zip(kn[:-1], kn[1:]):
            sub = certify_switched(problem, controller, max_missed=max_missed, substeps=substeps, output=output,
                                   lyapunov=lyapunov, gamma_ref=gamma_ref, margin=margin, p_max=p_max,
                                   backoff=backoff, solver=solver, raise_on_fail=False,
                                   model=dataclasses.replace(mdl, rho_min=lo, rho_max=hi), tolerance=tolerance,
                                   verbose=verbose, g_max=g_max, bisect_rtol=bisect_rtol, try_direct=try_direct,
                                   rho_rate=0.0, rho_pieces=1)
            subs.append(sub)
            if not sub.certified:
                break
        ok = all(c.certified for c in subs) and len(subs) == len(kn) - 1
        parts = "; ".join(f"[{c.model.rho_min:g}, {c.model.rho_max:g}]: " +
                          (f"gamma {c.gamma:.6g}" if c.certified else c.message) for c in subs)
        secs = sum(c.solve_seconds for c in subs)
        common = dict(model=mdl, solve_seconds=secs, n_lmis=sum(c.n_lmis for c in subs), lmi_size=subs[0].lmi_size,
                      n_variables=sum(c.n_variables for c in subs), lyapunov=lyapunov, rho_rate=0.0,
                      n_solves=sum(c.n_solves or 0 for c in subs))
        if not ok:
            msg = f"constant fault, {len(kn) - 1} independent pieces: not certified ({parts})"
            if raise_on_fail:
                raise InfeasibleError(msg)
            return SwitchedCertificate(False, None, subs[-1].status, {}, message=msg, **common)
        margins = {f"[{c.model.rho_min:g}, {c.model.rho_max:g}] {k}": v for c in subs for k, v in c.margins.items()}
        return SwitchedCertificate(True, max(c.gamma for c in subs), "certified", margins, P=subs[-1].P,
                                   P_keys=subs[0].P_keys, rho_knots=kn, pieces=tuple(subs),
                                   message=f"certified ({lyapunov}, constant fault, {len(kn) - 1} independent pieces: "
                                           f"{parts})", **common)
    Dg = _balance(mdl, mdl.rho_max)
    Di = np.linalg.inv(Dg)
    # force in kN: the state uf_prev is balanced with the rest by Dg; the output is normalised by gamma_ref
    n, S = mdl.n, mdl.S
    Ts = mdl.T / S
    sc = 1.0 / (gamma_ref * math.sqrt(Ts))      # per-sub-step energy / Ts: the (2,2) block is g I
    Bw = Di @ mdl.Bw
    Lw = sc * mdl.Lw
    nl = Lw.shape[0]
    keys, blocks = _lmi_blocks(mdl, lyapunov, Di, Dg, sc, rho_rate, rho_pieces)
    param = rho_rate is not None
    knots = rho_knots(mdl.rho_min, mdl.rho_max, rho_pieces) if param else ()
    V = {}
    for key in keys:
        if param:
            for q in range(len(knots)):
                V[("P", key, q)] = cp.Variable((n, n), symmetric=True)
        else:
            V[("P", key)] = cp.Variable((n, n), symmetric=True)
    if param:
        for b in blocks:
            if ("G", b.slack) not in V:
                V[("G", b.slack)] = cp.Variable((n, n))
    g = cp.Variable(nonneg=True)
    gpar = cp.Parameter(nonneg=True)
    t = cp.Variable()
    size = 2 * n + S + nl
    lmi_g, lmi_t = [], []
    for b in blocks:
        for gam, store, tt in ((g, lmi_g, margin), (gpar, lmi_t, t)):
            Mx = _edge_matrix(cp.bmat, V, b, gam, Bw, Lw)
            store.append(0.5 * (Mx + Mx.T) >> tt * np.eye(size))
    pbound = [_lyap(V, key, wq) << p_max * np.eye(n) for key in keys for wq in _knot_list(knots)]
    nvar = sum(int(np.prod(x.shape)) if not x.is_symmetric() else n * (n + 1) // 2 for x in V.values()) + 1
    what = {"phase": "periodic (phase-dependent) Lyapunov function for arbitrary switching of the held slot",
            "age": "held-age-dependent Lyapunov function on the age graph"}[lyapunov]
    t0 = time.perf_counter()
    # stage 1: minimise gamma^2 (the optimum sits where P grows without bound, so Clarabel stalls at a
    # relative gap ~1e-4: a loose tolerance, the point is not used)
    status = "not_run"
    for tol in ((tolerance, 1e-4) if try_direct else ()):
        status, _ = solve_problem(cp.Problem(cp.Minimize(g), lmi_g + pbound), solver, max_iters=500,
                                  verbose=verbose, tolerance=tol)
        if status in ("optimal", "optimal_inaccurate") and g.value is not None:
            break
    ok1 = status in ("optimal", "optimal_inaccurate") and g.value is not None
    if "infeasible" in status:
        secs = time.perf_counter() - t0
        msg = f"switched LMI ({lyapunov}): {status} (M = {mdl.max_missed}, {len(blocks)} LMIs of size {size}): " \
              f"no {what} for this controller over all modes and rho vertices"
        if raise_on_fail:
            raise InfeasibleError(msg)
        return SwitchedCertificate(False, None, status, {}, mdl, secs, len(blocks), size, nvar, message=msg,
                                   lyapunov=lyapunov, rho_rate=rho_rate)
    # stage 2: gamma^2 fixed slightly above, maximise the smallest eigenvalue (a central, well-conditioned
    # point) and re-check that point in numpy. If stage 1 failed numerically (it often stalls near the
    # optimum, where P grows), bisect gamma^2 on this well-conditioned feasibility problem instead.
    prob_t = cp.Problem(cp.Maximize(t), lmi_t + pbound + [t <= 1.0])

    def feasible(gval):
        gpar.value = gval
        st2, _ = _solve_clean(prob_t, solver, verbose)
        if st2 not in ("optimal", "optimal_inaccurate"):       # e.g. a numerical failure: the default settings
            st2, _ = solve_problem(prob_t, solver, max_iters=500, verbose=verbose, tolerance=1e-8)
        tv = None if t.value is None or st2 not in ("optimal", "optimal_inaccurate") else float(t.value)
        ok = tv is not None and tv > margin
        Pg = {key: (0.5 * (x.value + x.value.T) if key[0] != "G" else np.array(x.value)) for key, x in V.items()} \
            if ok else None
        if ok:
            found.append((gval, Pg))
        return ok, Pg, st2, tv

    found = []  # every (g, P) the solver called feasible: re-checked from the smallest g up

    # search on g for the root of t*(g) = margin. t*(g) (the optimal value of the stage-2 problem) is concave
    # and non-decreasing in g (the constraints are jointly linear in (P, t, g)), so an Illinois regula falsi on
    # the bracket converges fast; any solve that fails counts as "not feasible" (never as a certificate).
    Pv, msg, gb, n_solves = None, "", None, 0
    g0 = float(g.value) * (1.0 + backoff) + 1e-9 if ok1 else 1.0
    ok, Pc, st2, tv = feasible(g0); n_solves += 1
    if ok:
        hi, fhi, Ph = g0, tv, Pc
        lo, flo = None, None
        while lo is None and hi > 1e-6:
            x = hi / (1.0 + 4.0 * bisect_rtol) if ok1 else hi / 4.0
            okx, Px, st2, tx = feasible(x); n_solves += 1
            if okx:
                hi, fhi, Ph = x, tx, Px
            else:
                lo, flo = x, tx
        lo = lo if lo is not None else 1e-6
    else:
        lo, flo = g0, tv
        hi, fhi, Ph = g0, None, None
        while Ph is None and hi < g_max:
            hi = min(4.0 * hi, g_max)
            okh, Px, st2, tx = feasible(hi); n_solves += 1
            if okh:
                fhi, Ph = tx, Px
            else:
                lo, flo = hi, tx
        if Ph is None:
            msg = f"infeasible up to gamma = {math.sqrt(g_max) * gamma_ref:.4g} (status {st2})"
            status = "infeasible"
    if Ph is not None:
        side, wl, wh = 0, 1.0, 1.0
        for _ in range(40):
            if hi / lo <= 1.0 + bisect_rtol:
                break
            if flo is None or fhi is None:
                x = math.sqrt(lo * hi)
            else:
                fl, fh = wl * (flo - margin), wh * (fhi - margin)
                x = hi - fh * (hi - lo) / (fh - fl) if fh > fl else math.sqrt(lo * hi)
            x = min(max(x, lo * (1.0 + 0.25 * bisect_rtol)), hi / (1.0 + 0.25 * bisect_rtol))
            okx, Px, _st, tx = feasible(x); n_solves += 1
            if okx:
                hi, fhi, Ph = x, tx, Px
                wl, wh = (0.5 * wl if side == 1 else 1.0), 1.0
                side = 1
            else:
                lo, flo = x, tx
                wh, wl = (0.5 * wh if side == -1 else 1.0), 1.0
                side = -1
        Pv, gb = Ph, hi
    secs = time.perf_counter() - t0
    if Pv is None:
        msg = f"switched LMI ({lyapunov}): not certified ({msg}; M = {mdl.max_missed}, {len(blocks)} LMIs of size {size})"
        if raise_on_fail:
            raise InfeasibleError(msg)
        return SwitchedCertificate(False, None, status if status == "infeasible" else "not_certified", {}, mdl, secs,
                                   len(blocks), size, nvar, message=msg, lyapunov=lyapunov, n_solves=n_solves, rho_rate=rho_rate)
    def checks_at(gv, Pg):
        checks = [LmiCheck(b.label, _edge_matrix(np.block, Pg, b, gv, Bw, Lw), "pos") for b in blocks]
        for key in keys:
            for wq in _knot_list(knots):
                checks.append(LmiCheck(f"P_{key}" + (f"(rho={knots[wq[0][0]]:g})" if wq else "") + " > 0",
                                       _lyap(Pg, key, wq), "pos"))
        return checks

    # the search ends at the smallest feasible g; if that point fails the numpy re-check (the solver's
    # "feasible" within its tolerance), the next larger feasible point may pass: each is a certificate
    # on its own, so the first that passes is returned (a failed point is never used)
    first_fail, passed = None, False
    candidates = sorted(found, key=lambda item: item[0])
    g_top = candidates[-1][0]
    for extra in range(4):
        for gv, Pg in candidates:
            margins, failures = recheck(checks_at(gv, Pg))
            if not failures:
                gb, Pv, passed = gv, Pg, True
                break
            if first_fail is None:
                first_fail = (math.sqrt(gv) * gamma_ref, failures)
        # every point so far failed: a larger gamma leaves the stage-2 problem more room (a larger
        # smallest eigenvalue), so try up to three more, 4x apart, below g_max
        if passed or extra == 3 or g_top >= g_max:
            break
        g_top = min(4.0 * g_top, g_max)
        okx, Px, _st, _tx = feasible(g_top); n_solves += 1
        candidates = [(g_top, Px)] if okx else []
    secs = time.perf_counter() - t0
    if not passed:
        gamma_f, failures = first_fail if first_fail is not None else (math.sqrt(gb) * gamma_ref, [])
        msg = f"switched LMI ({lyapunov}): numpy re-check failed at every feasible point ({len(found)}; the " \
              f"tightest at gamma = {gamma_f:.6g}: " + ", ".join(f"{a} by {b:.3g}" for a, b in failures[:4]) + ")"
        if raise_on_fail:
            raise_on_failures(failures, "switched LMI")
        return SwitchedCertificate(False, None, "recheck_failed", {}, mdl, secs, len(blocks), size, nvar,
                                   message=msg, lyapunov=lyapunov, n_solves=n_solves, rho_rate=rho_rate)
    gamma = math.sqrt(gb) * gamma_ref
    note = "" if first_fail is None else \
        f"; the tighter point at gamma = {first_fail[0]:.6g} failed the numpy re-check and is not used"
    # V = xi' P xi in the original (SI) coordinates; with a rate bound P_a(rho) interpolates the knot matrices
    if param:
        Pk = tuple(tuple(Di.T @ Pv[("P", key, q)] @ Di for q in range(len(knots))) for key in keys)
        Pout = tuple(x[0] for x in Pk)
    else:
        Pk, Pout = None, tuple(Di.T @ Pv[("P", key)] @ Di for key in keys)
    return SwitchedCertificate(True, gamma, "certified", margins, mdl, secs, len(blocks), size, nvar, P=Pout,
                               P_knots=Pk, rho_knots=knots or None, rho_rate=rho_rate,
                               message=f"certified ({lyapunov}), gamma = {gamma:.6g} (stage-1 solver status {status})"
                                       + note,
                               lyapunov=lyapunov, P_keys=tuple(keys), n_solves=n_solves)


def passive_continuous_gain(problem, output: str = "paper") -> float:
    """H-infinity norm of the passive continuous plant from w = zr' to z (``norms.hinf_norm``)."""
    from .norms import hinf_norm

    A, B, B1, C1, D1, Cz, Dz = _plant_for_output(problem, output)
    return hinf_norm(A, B1, Cz)[0]


def passive_sampled_gain(problem, substeps: int = 4, output: str = "paper", n_freq: int = 4000) -> float:
    """Exact L2 gain of the passive plant for w piecewise constant on T/S (independent of the LMI).

    The passive plant sampled at ``dt = T/S`` with the Van Loan output factor
    ``int z'z = |L0 [x; w]|^2`` per step is the discrete system ``x+ = Phi x + Gw w``,
    ``e = L0x x + L0w w``; its gain is ``max_theta sigma_max(G(e^{j theta})) / sqrt(dt)``,
    evaluated on a dense frequency grid refined around the peak (a lower bound that converges).
    """
    A, B, B1, C1, D1, Cz, Dz = _plant_for_output(problem, output)
    dt = problem.network.controller_period / int(substeps)
    Phi, _Gu, Gw = discretise_plant(A, B, B1, dt)
    L0 = output_energy_factor(A, B, B1, Cz, Dz, dt)
    Lx, Lw = L0[:, :A.shape[0]], L0[:, A.shape[0] + 1:]
    n = A.shape[0]

    def sig(th):
        G = Lx @ np.linalg.solve(np.exp(1j * th) * np.eye(n) - Phi, Gw[:, None]) + Lw
        return float(np.linalg.svd(G, compute_uv=False)[0])

    ths = np.concatenate([[0.0], np.logspace(-6, np.log10(np.pi), n_freq)])
    vals = np.array([sig(t) for t in ths])
    i = int(np.argmax(vals))
    lo, hi = ths[max(i - 1, 0)], ths[min(i + 1, len(ths) - 1)]
    for t in np.linspace(lo, hi, 400):
        vals = np.append(vals, sig(t))
    return float(np.max(vals)) / math.sqrt(dt)
