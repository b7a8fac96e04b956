"""``netsus bound`` command line and the sweep chart."""
import json
import os

import numpy as np
import pytest

from netsus.bound import BoundProblem, bound_sweep, load_problem, plot_bound_sweep
from netsus.cli import main

PAPER = """
[vehicle]
parameter_set = "viadero2022"
[network]
sample_period = 0.02
delay = 0.03
controller_rate = 400
[road]
class = "B"
speed = 20
[budget]
travel = 1.0
tyre_load = 1.0
"""


def test_cli_json(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text(PAPER)
    assert main(["bound", str(p), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("passive", "bound", "improvement_pct"):
        assert key in out
    assert set(out["improvement_pct"]) == {"rms", "wk"}
    for k in ("rms", "wk"):
        assert out["improvement_pct"][k] == pytest.approx(
            100 * (1 - out["bound"][k] / out["passive"][k]))
    assert out["settings"]["delay_min_used"] == pytest.approx(0.03)
    assert out["bound"]["travel_rms"] <= out["passive"]["travel_rms"] * (1 + 1e-6)
    assert out["random_delay"] is None     # a constant delay (tests/bound/test_bound_ages.py: an interval)


def test_design_problem_aliases(tmp_path):
    # another engineer's design problem: [network] h, tau_m, tau_M and sections we do not know
    p = tmp_path / "problem.toml"
    p.write_text("[network]\nh = 0.02\ntau_m = 0.01\ntau_M = 0.05\n[trigger]\nkind = 'integral'\n"
                 "[faults]\nrho_min = 0.2\n")
    prob = load_problem(p)
    assert (prob.sample_period, prob.delay_min, prob.delay_max) == (0.02, 0.01, 0.05)
    assert prob.road_class == "B" and prob.speed == 20.0


@pytest.mark.parametrize("text,match", [
    ("[network]\ndelay = -0.01\n", "network.delay"),
    ("[network]\ndelay = [0.05, 0.01]\n", "empty"),
    ("[network]\nh = 0.02\nsample_period = 0.02\n", "both"),
    ("[budget]\ntravle = 2\n", "unknown key"),
    ("[budget]\ntravel = 0\n", "budget.travel"),
    ("[budget]\nwe = -1\n", "budget.we"),
    ("[road]\nclass = 'Q'\n", "ISO 8608"),
    ("[network]\nsample_period = 0.001\n", "shorter than the controller period"),
    ("[bound]\ninformation = 'psychic'\n", "information"),
])
def test_bad_input_one_line_error(tmp_path, capsys, text, match):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(ValueError, match=match):
        load_problem(p)
    assert main(["bound", str(p)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("netsus bound: error:") and "\n" not in err


def test_missing_file_and_bad_toml(tmp_path, capsys):
    assert main(["bound", str(tmp_path / "nope.toml")]) == 2
    p = tmp_path / "x.toml"
    p.write_text("[network\n")
    assert main(["bound", str(p)]) == 2


def test_sweep_and_chart(tmp_path):
    prob = BoundProblem()
    df = bound_sweep(prob, sample_periods=np.array([0.005, 0.02]), delays=np.array([0.0, 0.02]))
    assert len(df) == 4
    for col in ("sample_period_used", "delay_used", "wk", "rms", "improvement_wk_pct",
                "improvement_rms_pct", "travel_rms", "tyre_rms", "force_rms"):
        assert col in df.columns
    # comfort degrades with the age of the information
    g = df.set_index(["sample_period", "delay"])["improvement_wk_pct"]
    assert g[(0.005, 0.0)] > g[(0.005, 0.02)] and g[(0.005, 0.0)] > g[(0.02, 0.0)]
    out = tmp_path / "chart.png"
    plot_bound_sweep(df, out)
    assert out.stat().st_size > 1000
    assert sorted(os.listdir(tmp_path)) == ["chart.png"]  # no temporary files left


def test_cli_sweep_plot_csv(tmp_path, capsys):
    p = tmp_path / "p.toml"
    p.write_text(PAPER + "[sweep]\nsample_periods = [0.01]\ndelays = [0.0, 0.01]\n")
    png, csv = tmp_path / "s.png", tmp_path / "s.csv"
    assert main(["bound", str(p), "--plot", str(png), "--csv", str(csv)]) == 0
    assert png.is_file() and csv.read_text().count("\n") == 3
    assert "improvement" in capsys.readouterr().out
