"""Scenario files: validation before any work, saved results, exact repeatability."""
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from netsus.scenario import load_scenario, run_scenario, scenario_from_dict
from netsus.scenario.units import parse_quantity

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "quarter_car" / "bump_demo.toml"


def base():
    return {"scenario": {"duration": 1.0, "seed": 2},
            "road": {"kind": "bump", "height": 0.05},
            "network": {"sample_period": "20 ms", "tau_min": "10 ms", "tau_max": "50 ms"},
            "cases": [{"name": "P", "controller": "passive"},
                      {"name": "D", "controller": "demo", "trigger": {"kind": "integral", "epsilon2": 0.1}}]}


def test_units():
    assert parse_quantity("x", "20 ms", "time") == pytest.approx(0.02)
    assert parse_quantity("x", "45 km/h", "speed") == pytest.approx(12.5)
    with pytest.raises(ValueError, match="not a unit of time"):
        parse_quantity("network.sample_period", "20 mm", "time")


@pytest.mark.parametrize("mutate,match", [
    (lambda d: d["scenario"].update(durration=3), "unknown field scenario.durration .*did you mean 'duration'"),
    (lambda d: d["network"].update(sample_period="20 mm"), "network.sample_period"),
    (lambda d: d["road"].update(kind="cobbles"), "road.kind"),
    (lambda d: d["road"].update(hieght=0.1), "unknown field road"),
    (lambda d: d["cases"][1].update(controller={"file": "missing.json"}), "controller file .* not found"),
    (lambda d: d["cases"][1].update(trigger={"kind": "integral", "epsilon2": 0.1, "max_interval": "5 ms"}), "h_M"),
    (lambda d: d["network"].update(tau_min=0.06), "tau_min"),
    (lambda d: d.update(cases=[]), "at least one"),
    (lambda d: d["cases"].append({"name": "P"}), "used twice"),
])
def test_mistakes_fail_on_load(mutate, match, tmp_path):
    d = base()
    mutate(d)
    with pytest.raises(ValueError, match=match):
        scenario_from_dict(d, base=tmp_path)


def test_example_runs_saves_and_repeats(tmp_path):
    sc = load_scenario(EXAMPLE)
    _, m1, _ = run_scenario(sc, out=tmp_path / "a")
    _, m2, _ = run_scenario(load_scenario(EXAMPLE), out=tmp_path / "b")
    assert m1 == m2  # same seeds, identical metrics
    man = json.loads((tmp_path / "a" / "manifest.json").read_text())
    assert man["seed"] == 1 and man["scenario"]["road"]["kind"] == "bump"
    ts = pd.read_parquet(tmp_path / "a" / "timeseries" / "passive.parquet")
    assert {"t", "sprung_acceleration", "tyre_load", "suspension_deflection"} <= set(ts.columns)
    pk = pd.read_parquet(tmp_path / "a" / "packets" / "iet_demo.parquet")
    assert pk["sent"].mean() == pytest.approx(m1["IET demo"]["transmission_rate"])
    csv = pd.read_csv(tmp_path / "a" / "metrics.csv", index_col=0)
    assert np.isclose(csv.loc["Passive", "rms_acceleration_m_s2"], m1["Passive"]["rms_acceleration_m_s2"])
    assert not list((tmp_path / "a").rglob(".*.tmp"))


def test_cli_simulate_json_and_error(tmp_path, capsys):
    from netsus.cli import main

    assert main(["simulate", str(EXAMPLE), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["metrics"]) == {"Passive", "TET demo", "IET demo"}
    bad = tmp_path / "bad.toml"
    bad.write_text('[scenario]\nduration = 1\n[road]\nkind = "bump"\n[network]\nsample_period = "20 mm"\n'
                   '[[cases]]\nname = "P"\n')
    assert main(["simulate", str(bad)]) == 2
    assert "network.sample_period" in capsys.readouterr().err


def test_simulate_case_is_the_direct_simulation(tmp_path):
    from netsus.control.examples import demo_skyhook
    from netsus.scenario import simulate_case
    from netsus.sim import simulate

    sc = scenario_from_dict(base(), base=tmp_path)
    ctrl = demo_skyhook()
    case = sc.cases[1]
    direct = simulate(sc.vehicle(), sc.road, sc.duration, controller=ctrl, network=sc.network,
                      trigger=case.trigger, fault=sc.fault, label="D", **sc.runtime)
    by_index = simulate_case(sc, 1, ctrl)
    by_case = simulate_case(sc, case, ctrl, vehicle=sc.vehicle())
    for r in (by_index, by_case):
        assert r.label == "D"
        np.testing.assert_array_equal(r.sprung_acceleration, direct.sprung_acceleration)
        np.testing.assert_array_equal(r.sent, direct.sent)
    results, _, _ = run_scenario(sc)
    np.testing.assert_array_equal(results["D"].sprung_acceleration, direct.sprung_acceleration)


@pytest.mark.parametrize("tracks,extra", [("identical", {}), ("independent", {}), ("coherent", {"coherence": 0.3}),
                                          ("one_side", {"side": "right"})])
def test_full_car_tracks(tracks, extra, tmp_path):
    from netsus.road.tracks import TrackPair

    d = base()
    d["vehicle"] = {"model": "full_car"}
    d["road"] = {"kind": "iso8608", "class": "B", "speed": 20.0, "tracks": tracks, **extra}
    sc = scenario_from_dict(d, base=tmp_path)
    assert isinstance(sc.road, TrackPair)
    z = sc.road.elevations(np.linspace(0, 1, 11))
    if tracks == "identical":
        assert np.array_equal(z[:, 0], z[:, 1])
    elif tracks == "one_side":
        assert np.all(z[:, 0] == 0) and np.any(z[:, 1] != 0)
    else:
        assert not np.array_equal(z[:, 0], z[:, 1])
    _, m, _ = run_scenario(sc)
    assert set(m) == {"P", "D"}


def test_tracks_mistakes(tmp_path):
    d = base()
    d["road"] = {"kind": "bump", "tracks": "identical"}
    with pytest.raises(ValueError, match="full_car"):
        scenario_from_dict(d, base=tmp_path)
    d["vehicle"] = {"model": "full_car"}
    d["road"] = {"kind": "bump", "tracks": "independent"}
    with pytest.raises(ValueError, match="iso8608"):
        scenario_from_dict(d, base=tmp_path)
    d["road"] = {"kind": "iso8608", "tracks": "coherent", "coherence": 2.0}
    with pytest.raises(ValueError, match="coherence"):
        scenario_from_dict(d, base=tmp_path)
