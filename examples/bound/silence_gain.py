"""Does the silence gain keep the paper receiver's trigger proof above passive at the paper's eps^2 = 0.1?

python examples/bound/silence_gain.py M [M ...] [--eps2 E] [--problem TOML] [--receiver JSON] [--no-proof]

For each M: the shipped receiver (default examples/sound/paper_receiver_design.json) with its silence gain
rebuilt with the pseudo-measurement's error-variance term times M (netsus.control.timestamped, step 1b:
K_silence = P Cy' / (Cy P Cy' + R + M eps^2 E[y^2] / 3); M = 1 the shipped gain, a large M ignores unsent
samples), simulated 120 s on ISO B at 20 m/s behind the paper's integral trigger (eps^2 = E, default the paper's
0.1, h_M = 1 s), road seeds 11 and 12, delay seed 4, rho = 1 (Wk improvement over passive [%], transmission rate),
then proven behind the dynamic trigger at epsilon sqrt(E) (netsus.control.trigger_certificate, i.i.d. uniform
delays, rho = 1; covers the integral trigger). One JSON line per M.
"""
import argparse
import dataclasses
import json
import time

import numpy as np

from netsus.control.timestamped import simulate_timestamped
from netsus.control.trigger_certificate import certify_receiver_trigger
from netsus.design.sound_receiver import load_receiver
from netsus.network import IntegralTrigger, Network, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("m", nargs="+", type=float, help="the factor on the error-variance term (1: the shipped gain)")
ap.add_argument("--eps2", type=float, default=0.1, help="the trigger's eps^2 (default 0.1)")
ap.add_argument("--problem", default="examples/sound/paper_problem_receiver.toml")
ap.add_argument("--receiver", default="examples/sound/paper_receiver_design.json")
ap.add_argument("--no-proof", action="store_true", help="simulate only")
a = ap.parse_args()
if any(not (m > 0) for m in a.m):
    ap.error(f"M = {a.m}: every factor must be > 0")
if not (0.0 < a.eps2 < 1.0):
    ap.error(f"--eps2 = {a.eps2:g} (the trigger's eps^2, dimensionless) must be in (0, 1)")
bp, ctrl, _ = load_receiver(a.problem, a.receiver)
if getattr(ctrl, "K_silence", None) is None:
    ap.error(f"{a.receiver}: the receiver has no silence gain")
PC = ctrl.P_prior @ ctrl.Cy
i = int(np.argmax(np.abs(PC)))
full = PC[i] / ctrl.K_silence[i]                    # Cy P Cy' + R + eps^2 E[y^2] / 3 of the shipped gain
base = float(ctrl.Cy @ PC) + ctrl.R
if not np.allclose(PC / full, ctrl.K_silence):
    raise SystemExit("silence_gain.py: the receiver's K_silence is not of the form P Cy' / (...); not rebuilt")
veh = bp.vehicle()
for m in a.m:
    rx = dataclasses.replace(ctrl, K_silence=PC / (base + m * (full - base)))
    out = {"m": m, "eps2": a.eps2, "gain_over_shipped": float(rx.K_silence[i] / ctrl.K_silence[i])}
    for seed in (11, 12):
        road = ISO8608Road("B", speed=20.0, duration=120.0, seed=seed)
        trig = IntegralTrigger(epsilon=a.eps2 ** 0.5, max_interval=1.0)
        p = simulate(veh, road, 120.0, network=Network(bp.sample_period, UniformDelay(bp.delay_min, bp.delay_max),
                                                       seed=4), trigger=trig).metrics(settle=2.0)
        r = simulate_timestamped(rx, veh, road, 120.0, trigger=trig, fault=1.0,
                                 network=Network(bp.sample_period, UniformDelay(bp.delay_min, bp.delay_max),
                                                 seed=4)).result
        out[f"road_seed_{seed}"] = {"wk_improvement_pct": 100 * (1 - r.metrics(settle=2.0)["wk_rms_m_s2"] /
                                                                 p["wk_rms_m_s2"]),
                                    "transmission_rate": r.transmission_rate}
    if not a.no_proof:
        t0 = time.perf_counter()
        c = certify_receiver_trigger(rx, bp, epsilon=a.eps2 ** 0.5, rho_range=(1.0, 1.0), trigger="dynamic")
        out["proof"] = {"ratio": c.ratio, "status": c.status, "seconds": time.perf_counter() - t0}
    print(json.dumps(out), flush=True)
