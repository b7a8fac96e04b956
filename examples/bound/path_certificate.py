"""Mean-square stability proof and exact RMS along a periodic effectiveness path (random delays).

python examples/bound/path_certificate.py PROBLEM.toml CONTROLLER.json [--offset 0.6] [--amplitude 0.3]
                                          [--omega 0.2] [--out FILE.json]

PROBLEM.toml a design problem (examples/sound/*.toml), CONTROLLER.json a designed controller or certificate
(netsus design --out): a time-stamped receiver (route "receiver") or a fixed DOFC (one vertex). Along
rho(t) = OFFSET + AMPLITUDE sin(OMEGA t) (default the paper's 0.6 + 0.3 sin(0.2 t)), with delays independent
per packet and uniform on the problem's interval (FIFO, every sample sent), proves mean-square exponential
stability (the second-moment map over the path's period shrinks; netsus.control.jump_moments.periodic_path_moments)
and gives the long-run Wk, travel and tyre-load RMS against passive, with a proven error bound. Prints JSON.
"""
import argparse
import json
import sys

from netsus._io import atomic_write_json
from netsus.control import is_receiver, load_controller
from netsus.control.random_delay import held_loop_path_certificate, receiver_path_certificate
from netsus.design import DesignError, load_problem
from netsus.design.sound_receiver import bound_problem
from netsus.faults.effectiveness import Sinusoid

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("problem")
ap.add_argument("controller")
ap.add_argument("--offset", type=float, default=0.6)
ap.add_argument("--amplitude", type=float, default=0.3)
ap.add_argument("--omega", type=float, default=0.2, help="rad/s")
ap.add_argument("--out", default=None)
a = ap.parse_args()
try:
    p = load_problem(a.problem)
    ctrl = load_controller(a.controller)
    fault = Sinusoid(a.offset, a.amplitude, a.omega)
    if is_receiver(ctrl):
        out = receiver_path_certificate(ctrl, bound_problem(p), fault)
    else:
        if len(ctrl.vertices) != 1:
            raise ValueError(f"{a.controller}: a rho-scheduled DOFC needs rho online; give a fixed controller")
        out = held_loop_path_certificate(p, ctrl.vertices[0], fault)
except (ValueError, DesignError) as err:
    sys.exit(f"path_certificate.py: {err}")
out["controller"] = a.controller
if a.out:
    atomic_write_json(a.out, out, strict=True)
print(json.dumps(out, indent=1))
