"""The fast network's regularised receiver (docs/bound.md section 13) under an event trigger (integral, relative or dynamic).

python examples/bound/receiver_trigger.py [r|d]EPS:H_M:SILENCE:TRAVEL_BUDGET[:LAM:THETA] [...] [--road-seed N]
                                          [--network-seed N] [--filter-effectiveness RHO_F] [--force-scale F0]
                                          [--force-noise FE] [--exact]
    # e.g. 0.316:1:0.316:1 0.15:1:0.15:1 r0.2:1:0.2:1 d0.316:1:0.316:1:0.9:10 (EPS 0: periodic transmission;
    # SILENCE 0: unsent samples unused; a leading r: the traditional relative trigger with that epsilon and h_M
    # instead; a leading d: the dynamic trigger with that epsilon, h_M, lambda LAM and theta THETA, default 0.9
    # and 10; theta >= 1, any lam, is what netsus.control.trigger_certificate's dynamic proof covers)

For each setting: the integral trigger of Section II-C with epsilon EPS and h_M [s], the receiver
(rho_f 0.7, force scale 800 N, force noise 14 N unless given; design travel budget TRAVEL_BUDGET) using unsent samples
as y_ref +- SILENCE |y_ref|, simulated 120 s on ISO B at 20 m/s (road seed 11, delay seed 4 unless given;
delays uniform on 2-10 ms) at rho = 1 against passive under the same trigger: Wk improvement [%], its share of the
12.76 % random-delay limit, RMS travel and tyre load over passive, transmission rate. One JSON line each.
With --exact also the same receiver's exact figures for i.i.d. uniform delays with every sample sent
(netsus.control.random_delay.receiver_mean_squares): share of the limit and RMS travel over passive.
"""
import argparse
import dataclasses
import json

import numpy as np

from netsus.bound import bound, load_problem
from netsus.control.random_delay import receiver_mean_squares
from netsus.control.timestamped import TimeStampedLQG, simulate_timestamped
from netsus.network import DynamicTrigger, IntegralTrigger, Network, PeriodicTrigger, RelativeTrigger, UniformDelay
from netsus.road import ISO8608Road
from netsus.sim import simulate

ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
ap.add_argument("settings", nargs="+", metavar="[r|d]EPS:H_M:SILENCE:TRAVEL_BUDGET[:LAM:THETA]")
ap.add_argument("--road-seed", type=int, default=11)
ap.add_argument("--network-seed", type=int, default=4)
ap.add_argument("--filter-effectiveness", type=float, default=0.7, help="rho_f (default 0.7)")
ap.add_argument("--force-scale", type=float, default=800.0, help="F0 [N] (default 800; 0: no extra force weight)")
ap.add_argument("--force-noise", type=float, default=14.0, help="f_e [N] (default 14)")
ap.add_argument("--exact", action="store_true", help="also the exact every-sample-sent figures (i.i.d. delays)")
a = ap.parse_args()
bp = load_problem("examples/bound/fast_network.toml")
road = ISO8608Road(road_class="B", speed=20.0, duration=120.0, seed=a.road_seed)
net = Network(sample_period=bp.sample_period, delay=UniformDelay(bp.delay_min, bp.delay_max), seed=a.network_seed)
veh = bp.vehicle()


def met(r):
    """Wk-weighted RMS [m/s^2], RMS travel [m], RMS tyre load [N], transmission rate of a run."""
    m = r.metrics(settle=2.0)
    wk = [v for k, v in m.items() if "wk" in k.lower() and "rms" in k.lower()][0]
    return wk, float(np.std(r.x[:, 0])), float(np.std(r.tyre_load)), r.transmission_rate


limit = bound(bp).to_dict()["random_delay"]["improvement_pct"]["wk"] / 100.0
for spec in a.settings:
    kind = spec[0] if spec[:1] in ("r", "d") else ""
    try:
        nums = [float(x) for x in spec[len(kind):].split(":")]
        if len(nums) not in ((4, 6) if kind == "d" else (4,)):
            raise ValueError
    except ValueError:
        raise SystemExit(f"receiver_trigger.py: {spec!r} is not EPS:H_M:SILENCE:TRAVEL_BUDGET (four numbers; with "
                         f"the prefix d optionally :LAM:THETA)")
    eps, hm, sil, bt = nums[:4]
    lam, theta = nums[4:] if len(nums) == 6 else (0.9, 10.0)
    try:
        if eps <= 0:
            trig = PeriodicTrigger()
        elif kind == "r":
            trig = RelativeTrigger(epsilon=eps, max_interval=hm)
        elif kind == "d":
            trig = DynamicTrigger(epsilon=eps, lam=lam, theta=theta, max_interval=hm)
        else:
            trig = IntegralTrigger(epsilon=eps, max_interval=hm)
        d = dataclasses.replace(bp, budget_travel=bt)
        c = TimeStampedLQG.from_bound(d, gain="stationary", filter_effectiveness=a.filter_effectiveness,
                                      force_scale=a.force_scale if a.force_scale > 0 else None,
                                      force_noise=a.force_noise, silence=sil if sil > 0 else None)
    except ValueError as err:                       # bad input: the library's message, without a traceback
        raise SystemExit(f"receiver_trigger.py: {spec!r}: {err}")
    pw, pt, pf, _ = met(simulate(veh, road, 120.0, network=net, trigger=trig))
    aw, at, af, rate = met(simulate_timestamped(c, veh, road, 120.0, network=net, trigger=trig, fault=1.0).result)
    extra = dict(lam=lam, theta=theta) if kind == "d" else {}
    if a.exact:
        ex = receiver_mean_squares(c, d, 1.0)["ratio"]
        extra.update(exact_share=round((1 - ex["wk"]) / limit, 4), exact_travel=round(ex["travel"], 4))
    print(json.dumps(dict(trigger=type(trig).__name__, eps=eps, hM=hm, **extra, silence=sil, bt=bt, wk_pct=round(100 * (1 - aw / pw), 3),
                          share=round((1 - aw / pw) / limit, 4), travel=round(at / pt, 4), tyre=round(af / pf, 4), rate=round(rate, 3))), flush=True)
