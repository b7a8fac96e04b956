"""Shared fixtures of the receiver-certificate tests."""
from __future__ import annotations

import dataclasses

import pytest


@pytest.fixture(scope="module")
def short():
    """A fast-network receiver for delays of 2-5 ms (at most one sample in flight: a small chain), and its
    bound problem: ``(ctrl, problem)``."""
    from netsus.control.timestamped import TimeStampedLQG
    from netsus.design import load_problem
    from netsus.design.sound_receiver import bound_problem

    bp = dataclasses.replace(bound_problem(load_problem("examples/sound/fast_problem_receiver.toml")), delay_max=0.005)
    ctrl = TimeStampedLQG.from_bound(bp, gain="stationary", filter_effectiveness=0.7, force_scale=800.0,
                                     force_noise=14.0, silence=0.316)
    return ctrl, bp
