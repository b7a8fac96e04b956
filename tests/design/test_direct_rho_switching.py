"""The direct-tuned K200 controller is not certified because it is unstable when rho switches every
tick (docs/design-sound-direct.md): checked here in the simulator, independently of the switched
model the diagnosis used; its certified back-off (alpha 0.9) stays stable under the same pattern,
as its certificate claims (every rho(t) in [0.2, 1] held over ticks, every delay pattern)."""
from pathlib import Path

import numpy as np
import pytest

from netsus.control import DOFController
from netsus.design import load_problem
from netsus.faults import Constant, Custom
from netsus.network import ConstantDelay, Network, PeriodicTrigger
from netsus.road import Bump
from netsus.sim import simulate

ROOT = Path(__file__).resolve().parents[2]
TC = 0.0025
# rho = 1 on odd controller ticks, 0.2 on even ones: with h = 2 ticks and a 3-tick delay the held
# sample's age alternates 3, 4, so rho = 1 at age 3 and 0.2 at age 4 (the walk "3, 4" of the diagnosis)
ALTERNATING = Custom(lambda t: np.where(np.floor(t / TC + 1e-9).astype(int) % 2 == 1, 1.0, 0.2),
                     label="1 / 0.2 every tick")


def _late_over_early(ctrl_file, fault):
    p = load_problem(ROOT / "examples/sound/fast_problem.toml")
    r = simulate(p.plant, Bump(height=0.02, length=1.0, speed=10.0, start=0.1), 10.0,
                 controller=DOFController.load(ROOT / ctrl_file),
                 network=Network(sample_period=0.005, delay=ConstantDelay(0.0075), seed=1),
                 trigger=PeriodicTrigger(), fault=fault)
    x = np.abs(r.x[:, 0])
    n = x.size
    return x[-n // 10:].max() / x[: n // 10].max()


def test_k200_diverges_when_rho_switches_every_tick_and_not_at_constant_rho():
    assert _late_over_early("examples/sound/fast_direct_controller_k200.json", ALTERNATING) > 1e3
    for rho in (1.0, 0.6, 0.2):
        assert _late_over_early("examples/sound/fast_direct_controller_k200.json", Constant(rho)) < 1e-6


@pytest.mark.parametrize("ctrl", ["examples/sound/fast_direct_certified_a090.json",
                                  "examples/sound/fast_direct_certified_blend092.json"])
def test_certified_back_off_is_stable_under_the_same_switching(ctrl):
    assert _late_over_early(ctrl, ALTERNATING) < 1e-6
