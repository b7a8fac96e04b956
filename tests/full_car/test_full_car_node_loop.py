"""The full car in the Python tick loop (netsus.sim.node_loop.run_full_car_node_loop), which carries the
time-stamped receivers: against the compiled kernel (a DOFC node in the Python loop) and against the
quarter car's loop (a receiver on the decoupled car)."""
from pathlib import Path

import numpy as np
import pytest

from netsus.control import load_controller
from netsus.control.examples import demo_skyhook
from netsus.estimation import FrozenEstimate
from netsus.estimation.loop import _CompensatedNode
from netsus.faults import paper_fault
from netsus.network import ConstantDelay, IntegralTrigger, Network, PeriodicTrigger, UniformDelay
from netsus.road import Bump, ISO8608Road
from netsus.scenario import load_scenario
from netsus.scenario.run import run_scenario
from netsus.sim import simulate
from netsus.sim.full_car import simulate_full_car
from netsus.sim.node_loop import run_full_car_node_loop
from netsus.vehicle import quarter_car
from netsus.vehicle.full_car import full_car

ROOT = Path(__file__).resolve().parents[2]
FAST = ROOT / "examples" / "sound" / "fast_receiver_design.json"


@pytest.fixture(scope="module")
def receiver():
    return load_controller(FAST)


@pytest.mark.parametrize("integrator", ["rk3", "rk4"])
def test_dofc_nodes_reproduce_the_compiled_kernel(integrator):
    """Random per-corner delays, the integral trigger and a fault: the Python loop with the DOFC as a node
    (the frozen estimate 1, as the quarter car's node loop) gives the compiled kernel's run."""
    veh = full_car()
    road = ISO8608Road("B", speed=20.0, duration=4.0, seed=3)
    net = Network(0.02, UniformDelay(0.01, 0.05), seed=2)
    trig = IntegralTrigger(epsilon=0.1 ** 0.5, max_interval=1.0)
    ctrl = demo_skyhook()
    kw = dict(network=net, trigger=trig, fault=paper_fault(), integrator=integrator)
    rc = simulate_full_car(veh, road, 4.0, controller=ctrl, **kw)
    nodes = [_CompensatedNode(ctrl, FrozenEstimate(1.0), 1 / 400, 8, np.zeros(1600)) for _ in range(4)]
    rp = run_full_car_node_loop(veh, road, 4.0, nodes, **kw)
    assert 0.3 < rc.transmission_rate < 1.0           # the trigger acts
    assert not np.array_equal(rc.delay[0], rc.delay[1])  # each corner its own delays
    for k in ("x", "corner_acceleration", "suspension_deflection", "tyre_load", "force", "tick_control",
              "heave_acceleration", "pitch_acceleration", "roll_acceleration"):
        a, b = getattr(rc, k), getattr(rp, k)
        assert a.shape == b.shape, k
        assert np.max(np.abs(a - b)) <= 1e-9 * np.max(np.abs(a)), k
    assert np.array_equal(rc.sent, rp.sent)
    np.testing.assert_array_equal(rc.delay, rp.delay)
    np.testing.assert_allclose(rc.arrival_time, rp.arrival_time, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rc.applied_time, rp.applied_time, rtol=0, atol=1e-12)


def test_receiver_on_the_decoupled_car_is_the_quarter_car_loop(receiver):
    """With I_yy = M a b, I_xx = M (t/2)^2, a symmetric car, the same road on both tracks and the same
    (constant-delay) network at every corner, a front corner is a quarter car of mass M b / (2 L): the
    receiver's full-car run (Runge-Kutta) matches its quarter-car run (exact steps) to the integrator's
    accuracy."""
    fc = full_car("goka650_buggy_decoupled", tyre_liftoff=False, bump_stops=False)
    a, L = fc.cg_to_front_axle, fc.wheelbase
    qc = quarter_car(sprung_mass=fc.sprung_mass * (L - a) / (2 * L), unsprung_mass=fc.unsprung_mass_front,
                     suspension_stiffness=fc.suspension_stiffness_front,
                     suspension_damping=fc.suspension_damping_front,
                     tyre_stiffness=fc.tyre_stiffness_front, tyre_damping=fc.tyre_damping_front)
    road = Bump(height=0.01, length=3.0, speed=10.0, start=0.2)
    net = Network(0.005, ConstantDelay(0.006))
    kw = dict(controller=receiver, network=net, trigger=PeriodicTrigger(), fault=0.8, controller_rate=400.0)
    rf = simulate_full_car(fc, road, 2.0, **kw)
    rq = simulate(qc, road, 2.0, **kw)
    assert rf.info["implementation"] == "netsus.sim.node_loop"
    scale = np.max(np.abs(rq.tick_control))
    assert scale > 20.0                                # the receiver pushes
    assert np.max(np.abs(rf.tick_control[0] - rq.tick_control)) < 1e-4 * scale
    assert np.max(np.abs(rf.suspension_deflection[:, 0] - rq.suspension_deflection)) < 1e-5 * np.max(
        np.abs(rq.suspension_deflection))
    assert np.max(np.abs(rf.corner_acceleration[:, 0] - rq.sprung_acceleration)) < 1e-4 * np.max(
        np.abs(rq.sprung_acceleration))
    np.testing.assert_allclose(rf.tick_control[1], rf.tick_control[0], rtol=0, atol=1e-9 * scale)  # left = right
    # the full car's per-corner metrics are the quarter car's (its own summary) at that corner
    mf, mq = rf.metrics(settle=0.1), rq.metrics(settle=0.1)
    for kf, kq in (("corner_wk_rms_FL_m_s2", "wk_rms_m_s2"), ("rms_deflection_FL_m", "rms_deflection_m"),
                   ("dtl_ratio_rms_FL", "dtl_ratio_rms"), ("max_deflection_FL_m", "max_deflection_m")):
        assert mf[kf] == pytest.approx(mq[kq], rel=1e-4), kf


def test_receiver_scenario_on_the_full_car(receiver, tmp_path):
    """A scenario file with the full car and the receiver runs through the scenario runner; the integral
    trigger sends fewer samples and the silence rule fires."""
    text = f"""
[scenario]
name = "receiver, full car"
duration = "3 s"
seed = 2
settle = "0.5 s"
[vehicle]
model = "full_car"
parameter_set = "goka650_buggy"
[road]
kind = "iso8608"
class = "B"
speed = "20 m/s"
[network]
sample_period = "5 ms"
tau_min = "2 ms"
tau_max = "10 ms"
seed = 4
[runtime]
controller_rate = "400 Hz"
[output]
timeseries = false
packets = false
[[cases]]
name = "Passive"
controller = "passive"
[[cases]]
name = "receiver, IET"
controller = {{ file = "{FAST.as_posix()}" }}
trigger = {{ kind = "integral", epsilon2 = 0.1, max_interval = "1 s" }}
"""
    f = tmp_path / "s.toml"
    f.write_text(text)
    results, metrics, _ = run_scenario(load_scenario(f), out=tmp_path / "out")
    r = results["receiver, IET"]
    assert 0.2 < r.transmission_rate < 0.9
    assert np.max(np.abs(r.tick_control)) > 10.0
    assert (tmp_path / "out").is_dir()
    assert set(metrics) == {"Passive", "receiver, IET"}


def test_receiver_bad_input(receiver):
    veh = full_car()
    road = ISO8608Road("B", speed=20.0, duration=2.0, seed=1)
    net = Network(0.005, UniformDelay(0.002, 0.01))
    with pytest.raises(ValueError, match="every active corner must carry one"):
        simulate_full_car(veh, road, 0.5, controller=[receiver, demo_skyhook(), None, None], network=net)
    with pytest.raises(ValueError, match="does not match the receiver's own rate"):
        simulate_full_car(veh, road, 0.5, controller=receiver, network=net, controller_rate=800.0)
    with pytest.raises(ValueError, match="sample period"):
        simulate_full_car(veh, road, 0.5, controller=receiver, network=Network(0.02, UniformDelay(0.01, 0.05)))
    with pytest.raises(ValueError, match="delay_reading"):
        simulate_full_car(veh, road, 0.5, controller=receiver, network=net, delay_reading="subinterval")
    with pytest.raises(ValueError, match="four controller nodes"):
        run_full_car_node_loop(veh, road, 0.5, [receiver.node()], network=net)
    with pytest.raises(ValueError, match="DOFControllers"):
        simulate_full_car(veh, road, 0.5, controller="skyhook", network=net)
