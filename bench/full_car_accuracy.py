"""Accuracy of the full car's integrators against a finer grid (no asserts; prints a table).

Closed loop (demo skyhook in every corner, periodic trigger, 30 ms constant delay), 8 s, on an
ISO 8608 class B and D road at 20 m/s and an 80 mm bump at 10 m/s: RK4 and RK3 at the default
4 sub-steps per tick against RK4 at 32 sub-steps; max error over the states (each relative to its
peak) at the tick instants, and of the heave acceleration relative to its peak.
Run: ``.venv/bin/python bench/full_car_accuracy.py`` (about 10 s).
"""
import numpy as np
from netsus.road import ISO8608Road, Bump
from netsus.sim.full_car import simulate_full_car
from netsus.vehicle.full_car import full_car
from netsus.control.examples import demo_skyhook
from netsus.network import PeriodicTrigger, Network, ConstantDelay
fc = full_car()
kw = dict(controller=demo_skyhook(), network=Network(0.02, ConstantDelay(0.03)), trigger=PeriodicTrigger())
for rname, road in (("isoB", ISO8608Road("B", speed=20.0, duration=20.0, seed=1)), ("isoD", ISO8608Road("D", speed=20.0, duration=20.0, seed=1)), ("bump8cm", Bump(height=0.08, length=1.0, speed=10.0, start=1.0))):
    ref = simulate_full_car(fc, road, 8.0, substeps=32, integrator="rk4", **kw)
    for integ in ("rk4", "rk3"):
        r = simulate_full_car(fc, road, 8.0, substeps=4, integrator=integ, **kw)
        a = r.x[::4]; b = ref.x[::32]
        sc = np.max(np.abs(b), axis=0); keep = sc > 1e-9
        err = (np.max(np.abs(a - b), axis=0)[keep] / sc[keep]).max()
        acc = np.max(np.abs(r.heave_acceleration[::4] - ref.heave_acceleration[::32])) / np.max(np.abs(ref.heave_acceleration))
        print(rname, integ, "state %.2e heave acc %.2e" % (err, acc), "min tyre load %.1f vs %.1f" % (r.tyre_load.min(), ref.tyre_load.min()))
