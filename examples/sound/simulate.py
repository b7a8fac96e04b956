"""Simulate a sound controller against passive (ISO B, 20 m/s, 120 s, random delays, integral trigger).

python examples/sound/simulate.py PROBLEM.toml CONTROLLER.json
Prints Wk RMS improvement, max travel, min tyre load, transmission rate for rho(t) = 0.6 + 0.3 sin(0.2 t),
rho = 1, rho = 0.2, rho = 0.2 with a perfect estimate (u = K y / rho), and an eps sweep of the integral and
relative triggers.
"""
import json
import sys

import numpy as np

from netsus.control import ControllerMatrices, DOFController
from netsus.design import load_problem
from netsus.faults import Sinusoid
from netsus.network import IntegralTrigger, Network, RelativeTrigger, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

p = load_problem(sys.argv[1])
ctrl = DOFController.load(sys.argv[2])
net = p.network
road = ISO8608Road(road_class="B", speed=20.0, duration=120.0, seed=11)
network = Network(sample_period=net.sensor_period, delay=UniformDelay(net.delay_min, net.delay_max), seed=4)


def run(controller, fault, trigger):
    r = simulate(p.plant, road, 120.0, controller=controller, network=network, trigger=trigger, fault=fault)
    m = r.metrics(settle=2.0)
    wk = [v for k, v in m.items() if "wk" in k.lower() and "rms" in k.lower()][0]
    return {"wk": wk, "travel_max_mm": 1e3 * float(np.max(np.abs(r.x[:, 0]))),
            "min_tyre_N": float(np.min(r.tyre_load)), "rate": r.transmission_rate}


iet = IntegralTrigger()
pas = run(None, 1.0, iet)
out = {"passive": pas}
for name, fault in (("rho(t)=0.6+0.3sin(0.2t)", Sinusoid(0.6, 0.3, 0.2)), ("rho=1", 1.0), ("rho=0.2", 0.2)):
    r = run(ctrl, fault, iet)
    r["wk_improvement_pct"] = 100 * (1 - r["wk"] / pas["wk"])
    out[name] = r
m = ctrl.at(1.0)
est = DOFController((ControllerMatrices(A=m.A, B=m.B, C=m.C / 0.2),), (1.0,), name="u = K y / rho_hat, rho_hat = 0.2")
r = run(est, 0.2, iet)
r["wk_improvement_pct"] = 100 * (1 - r["wk"] / pas["wk"])
out["rho=0.2, perfect estimate"] = r
sweep = {}
for kind, cls in (("integral", IntegralTrigger), ("relative", RelativeTrigger)):
    for e2 in (0.01, 0.03, 0.1, 0.3, 0.6):
        r = run(ctrl, 1.0, cls(epsilon=e2 ** 0.5))
        sweep[f"{kind} eps2={e2:g}"] = {"wk_improvement_pct": 100 * (1 - r["wk"] / pas["wk"]), "rate": r["rate"]}
out["trigger_sweep_rho1"] = sweep
print(json.dumps(out, indent=1))
