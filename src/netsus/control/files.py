"""Read any controller file netsus writes: a DOFC (eq. 8) or a time-stamped receiver.

A controller file is either the controller's own JSON (``DOFController.save``,
``TimeStampedLQG.save``) or a design certificate holding it under ``"controller"``
(``netsus design --out``). A receiver's JSON carries ``"kind": "timestamped_lqg"``;
a DOFC's has no ``kind``.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

from .controller import DOFController
from .timestamped import KIND, TimeStampedLQG

__all__ = ["load_controller", "controller_from_dict", "is_receiver"]


def is_receiver(controller) -> bool:
    """True for a :class:`TimeStampedLQG` (runs in the node loop, has no DOFC matrices)."""
    return isinstance(controller, TimeStampedLQG)


def controller_from_dict(d: dict):
    """A :class:`DOFController` or a :class:`TimeStampedLQG` from its plain data (or a certificate's)."""
    if not isinstance(d, dict):
        raise ValueError(f"a controller must be a JSON object; got {type(d).__name__}")
    if "controller" in d and "vertices" not in d and "kind" not in d:
        d = d["controller"]
    if d.get("kind") == KIND:
        return TimeStampedLQG.from_dict(d)
    return DOFController.from_dict(d)


def load_controller(path: str | os.PathLike):
    """Read a controller or certificate file (module docstring); a missing or bad file is a ``ValueError``."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"controller file {str(p)!r} does not exist")
    try:
        d = json.loads(p.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"controller file {str(p)!r} is not valid JSON: {exc}") from None
    return controller_from_dict(d)
