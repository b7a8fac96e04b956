"""Where the receivers move the body's acceleration: ISO 2631 weightings and frequency bands, against passive.

python examples/full_vehicle/weighting_bands.py fast|paper [--full-car] [--we]

The network's shipped receiver (examples/sound/NET_receiver_design.json) with every sample sent, ISO B at
20 m/s, 120 s, road seed 11, delay seed 4, rho = 1, figures after 2 s. Quarter car (Table I): the sprung
acceleration's Wk, We, Wd and unweighted RMS over passive, and its RMS in frequency bands over passive
(Welch PSD, 16 s segments). With --full-car: the same bands for the heave and the pitch acceleration at the
centre of gravity of the full car (examples/full_vehicle/receiver_NET.toml, its cases "Passive" and
"receiver, periodic": one receiver per corner). With --we: the network's receiver designed with a We
budget instead (examples/sound/NET_receiver_we_design.json; full-car case "We-budget receiver, periodic").
Prints JSON.
"""
import argparse
import json

import numpy as np

from netsus.bound import load_problem
from netsus.control import load_controller
from netsus.control.timestamped import simulate_timestamped
from netsus.metrics.basic import psd
from netsus.metrics.comfort import weighted_rms
from netsus.network import Network, PeriodicTrigger, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

BANDS = [(0.2, 0.7), (0.7, 1.0), (1.0, 1.5), (1.5, 2.5), (2.5, 4.0), (4.0, 8.0), (8.0, 16.0), (16.0, 40.0)]
SETTLE = 2.0

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("network", choices=["fast", "paper"])
ap.add_argument("--full-car", action="store_true")
ap.add_argument("--we", action="store_true", help="the receiver designed with a We budget")
a = ap.parse_args()
design_file = f"examples/sound/{a.network}_receiver{'_we' if a.we else ''}_design.json"
rx_case = "We-budget receiver, periodic" if a.we else "receiver, periodic"


def after_settle(t, x):
    t, x = np.asarray(t), np.asarray(x)
    return x[t >= SETTLE], 1.0 / (t[1] - t[0])


def band_ratios(x_ctrl, x_pas, fs):
    """RMS in each band [Hz], controlled over passive (Welch PSD, 16 s segments)."""
    f, pp = psd(x_pas, fs, nperseg=int(16 * fs))
    _, pc = psd(x_ctrl, fs, nperseg=int(16 * fs))
    out = {}
    for lo, hi in BANDS:
        k = (f >= lo) & (f < hi)
        out[f"{lo:g}-{hi:g} Hz"] = round(float(np.sqrt(pc[k].sum() / pp[k].sum())), 4)
    return out


bp = load_problem(f"examples/bound/{a.network}_network.toml")
ctrl = load_controller(design_file)
road = ISO8608Road(road_class="B", speed=20.0, duration=120.0, seed=11)
net = Network(sample_period=bp.sample_period, delay=UniformDelay(bp.delay_min, bp.delay_max), seed=4)
veh = bp.vehicle()
pas = simulate(veh, road, 120.0, network=net, trigger=PeriodicTrigger())
rx = simulate_timestamped(ctrl, veh, road, 120.0, network=net, trigger=PeriodicTrigger(), fault=1.0).result
ap_, fs = after_settle(pas.t, pas.sprung_acceleration)
ar, _ = after_settle(rx.t, rx.sprung_acceleration)
out = {"network": a.network, "receiver": design_file,
       "quarter_car": {"weighted_rms_ratio": {w or "unweighted": round(weighted_rms(ar, fs, w) / weighted_rms(ap_, fs, w), 4)
                                              for w in ("Wk", "We", "Wd", None)},
                       "band_rms_ratio": band_ratios(ar, ap_, fs)}}
if a.full_car:
    from netsus.scenario import load_scenario, resolve_controller, simulate_case

    sc = load_scenario(f"examples/full_vehicle/receiver_{a.network}.toml")
    names = [c.name for c in sc.cases]
    res = {}
    for name in ("Passive", rx_case):
        case = sc.cases[names.index(name)]
        res[name] = simulate_case(sc, case, resolve_controller(case.controller)[0])
    full = {}
    for sig in ("heave_acceleration", "pitch_acceleration"):
        xp, fsf = after_settle(res["Passive"].t, getattr(res["Passive"], sig))
        xr, _ = after_settle(res[rx_case].t, getattr(res[rx_case], sig))
        full[sig] = {"band_rms_ratio": band_ratios(xr, xp, fsf)}
    out["full_car"] = full
print(json.dumps(out, indent=1))
