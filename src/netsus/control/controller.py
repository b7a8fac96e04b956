"""Dynamic output-feedback controller (DOFC), eq. (8), (20) and (42) of the paper.

Continuous-time form (names are netsus's; the paper's symbols in brackets)::

    x_c'(t) = A x_c(t) + B_delay x_c(t - eta(t)) + B y~(t)     [A_f, B_f, C_f]
    u(t)    = C x_c(t) + D y~(t)                                 [D_f, D = 0]

``y~`` is the held, delayed, event-triggered measurement (eq. 9).
``B_delay`` is the paper's extra delayed controller-state term; the standard
DOFC has ``B_delay = 0``. ``D`` (feed-through) is zero in the paper and kept
for generality.

A controller is either fixed (one vertex) or scheduled on the actuator
effectiveness rho: with two vertices rho_1, rho_2 the matrices are
``sum_j a_j(rho) M_j`` with ``a_1 = (rho - rho_2)/(rho_1 - rho_2)``,
``a_2 = 1 - a_1`` (eq. 20 and 42). Outside the vertex interval the weights
are clipped to [0, 1] (the controller saturates at the nearest vertex).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._io import atomic_write_json
from .._linalg import expm_cached

__all__ = ["ControllerMatrices", "DOFController", "discretise_zoh"]


def _mat(name: str, a, shape=None) -> np.ndarray:
    arr = np.atleast_2d(np.asarray(a, dtype=float))
    if shape is not None and arr.shape != shape:
        raise ValueError(f"controller matrix {name} has shape {arr.shape}; expected {shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"controller matrix {name} has non-finite entries")
    return arr


@dataclass(frozen=True)
class ControllerMatrices:
    """One vertex of the DOFC (eq. 8). Shapes: A (n,n), B (n,ny), C (nu,n), D (nu,ny), B_delay (n,n)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray | None = None
    B_delay: np.ndarray | None = None

    def __post_init__(self) -> None:
        A = _mat("A", self.A)
        n = A.shape[0]
        if A.shape != (n, n):
            raise ValueError(f"controller matrix A must be square; got shape {A.shape}")
        B = _mat("B", self.B)
        if B.shape[0] != n:
            raise ValueError(f"controller matrix B has {B.shape[0]} rows; expected {n} (the order of A)")
        C = _mat("C", self.C)
        if C.shape[1] != n:
            raise ValueError(f"controller matrix C has {C.shape[1]} columns; expected {n}")
        D = np.zeros((C.shape[0], B.shape[1])) if self.D is None else _mat("D", self.D, (C.shape[0], B.shape[1]))
        Bd = np.zeros((n, n)) if self.B_delay is None else _mat("B_delay", self.B_delay, (n, n))
        for k, val in (("A", A), ("B", B), ("C", C), ("D", D), ("B_delay", Bd)):
            val.setflags(write=False)
            object.__setattr__(self, k, val)

    @property
    def order(self) -> int:
        return self.A.shape[0]

    @property
    def has_delay_term(self) -> bool:
        return bool(np.any(self.B_delay != 0.0))

    def to_dict(self) -> dict:
        return {k: getattr(self, k).tolist() for k in ("A", "B", "C", "D", "B_delay")}


@dataclass(frozen=True)
class DOFController:
    """A fixed or rho-scheduled DOFC.

    Parameters
    ----------
    vertices : one ControllerMatrices (fixed) or two (scheduled on rho)
    rho_vertices : the effectiveness values of the vertices (dimensionless), same length
    name : label
    info : free-form provenance (method, certificate file, assumptions)
    """

    vertices: tuple[ControllerMatrices, ...]
    rho_vertices: tuple[float, ...] = (1.0,)
    name: str = "controller"
    info: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        verts = tuple(self.vertices)
        rhos = tuple(float(r) for r in self.rho_vertices)
        if len(verts) not in (1, 2) or len(rhos) != len(verts):
            raise ValueError(f"a DOFController takes 1 or 2 vertices with as many rho values; got {len(verts)} and {len(rhos)}")
        if len(verts) == 2:
            if rhos[0] == rhos[1]:
                raise ValueError(f"the two rho_vertices must differ; got {rhos}")
            shapes = [tuple(getattr(m, k).shape for k in ("A", "B", "C")) for m in verts]
            if shapes[0] != shapes[1]:
                raise ValueError(f"controller vertices have different shapes: {shapes}")
        object.__setattr__(self, "vertices", verts)
        object.__setattr__(self, "rho_vertices", rhos)

    @property
    def order(self) -> int:
        return self.vertices[0].order

    @property
    def scheduled(self) -> bool:
        return len(self.vertices) == 2

    @property
    def has_delay_term(self) -> bool:
        return any(m.has_delay_term for m in self.vertices)

    def weights(self, rho: float) -> tuple[float, ...]:
        """Vertex weights a_j(rho) of eq. (20), clipped to [0, 1]."""
        if not self.scheduled:
            return (1.0,)
        r1, r2 = self.rho_vertices
        a1 = min(1.0, max(0.0, (rho - r2) / (r1 - r2)))
        return (a1, 1.0 - a1)

    def at(self, rho: float = 1.0) -> ControllerMatrices:
        """The controller matrices at effectiveness rho (eq. 42)."""
        if not self.scheduled:
            return self.vertices[0]
        a = self.weights(rho)
        return ControllerMatrices(**{k: sum(w * getattr(m, k) for w, m in zip(a, self.vertices))
                                     for k in ("A", "B", "C", "D", "B_delay")})

    def to_statespace(self, rho: float = 1.0):
        """``control.StateSpace`` of the controller at rho (B_delay must be zero)."""
        import control

        m = self.at(rho)
        if m.has_delay_term:
            raise ValueError("a controller with a delayed-state term B_delay has no finite state-space form")
        return control.ss(m.A, m.B, m.C, m.D, name=self.name)

    @classmethod
    def from_statespace(cls, sys, name: str = "controller") -> "DOFController":
        """Fixed controller from a continuous ``control.StateSpace``."""
        if getattr(sys, "dt", 0) not in (0, None):
            raise ValueError(f"the controller must be continuous-time (dt = 0); got dt = {sys.dt}")
        return cls((ControllerMatrices(sys.A, sys.B, sys.C, sys.D),), (1.0,), name=name)

    # -- JSON ------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"name": self.name, "rho_vertices": list(self.rho_vertices),
                "vertices": [m.to_dict() for m in self.vertices], "info": self.info}

    @classmethod
    def from_dict(cls, d: dict) -> "DOFController":
        try:
            verts = tuple(ControllerMatrices(**{k: m[k] for k in ("A", "B", "C") },
                                             D=m.get("D"), B_delay=m.get("B_delay")) for m in d["vertices"])
        except KeyError as exc:
            raise ValueError(f"controller file: missing field {exc}") from None
        return cls(verts, tuple(d.get("rho_vertices", [1.0] * len(verts))),
                   name=d.get("name", "controller"), info=dict(d.get("info", {})))

    def save(self, path: str | os.PathLike) -> Path:
        """Write JSON atomically (temporary file, then rename)."""
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def load(cls, path: str | os.PathLike) -> "DOFController":
        """Read a DOFC or certificate file (:func:`netsus.control.load_controller`); a receiver's file is a
        ``ValueError``."""
        from .files import load_controller

        c = load_controller(path)
        if not isinstance(c, cls):
            raise ValueError(f"controller file {str(path)!r} holds a {type(c).__name__}, not a DOFController "
                             f"(netsus.control.load_controller reads either)")
        return c


# JSON written atomically (temporary file, then rename); the name other modules import.
write_json_atomic = atomic_write_json


def discretise_zoh(m: ControllerMatrices, period: float):
    """Exact zero-order-hold discretisation of the controller at ``period`` [s].

    With ``y~`` and ``x_c(t - eta)`` held over the tick (they change only at
    ticks), ``x_c[k+1] = Ad x_c[k] + Bd y~[k] + Bdd x_c(t_k - eta_k)`` is exact
    (Franklin, Powell, Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
    sec. 4.3.3: the block matrix exponential ``expm([[A, B], [0, 0]] T)``).
    Forward Euler is never used: it destabilises the fast controller modes
    (see ``paper-audit.md``).

    Returns ``(Ad, Bd, Bdd)``.
    """
    n, ny = m.order, m.B.shape[1]
    M = np.zeros((2 * n + ny, 2 * n + ny))
    M[:n, :n] = m.A
    M[:n, n:n + ny] = m.B
    M[:n, n + ny:] = m.B_delay
    E = expm_cached(M, period)
    return E[:n, :n].copy(), E[:n, n:n + ny].copy(), E[:n, n + ny:].copy()
