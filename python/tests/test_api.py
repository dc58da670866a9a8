"""The package's API against the command line: scenarios round-trip, `set` is validated like `--set`, and a run's
summary and trajectory are those `shipland run` writes."""

import csv
import json
import tomllib

import numpy as np
import pytest

import shipland
from conftest import ROOT


def test_presets_files_and_toml_text_round_trip():
    s = shipland.Scenario.preset("paper")
    # the TOML text reads back as the same scenario (its canonical text is a fixed point)
    again = shipland.Scenario.from_toml(s.to_toml())
    assert again == s and again.to_toml() == s.to_toml()
    # the preset is the committed file
    assert shipland.Scenario.from_file(ROOT / "scenarios" / "paper.toml") == s
    assert set(shipland.PRESETS) >= {"paper", "paper-multirotor", "sea-state-5", "sea-state-6"}


def test_set_changes_a_value_and_is_validated_like_the_command_line():
    s = shipland.Scenario.preset("paper")
    s.set("wind.gusts[1].peak_mps", [0.0, 10.0, -3.0]).set("simulation.seed", 5)
    assert tomllib.loads(s.to_toml())["wind"]["gusts"][1]["peak_mps"] == [0.0, 10.0, -3.0]
    assert s.seed == 5
    before = s.to_toml()
    with pytest.raises(shipland.ScenarioError) as e:
        s.set("wind.gusts[1].peak_mps", [1.0, 2.0])
    # the message names the key path and what is allowed
    assert "wind.gusts[1].peak_mps" in str(e.value) and "length 3" in str(e.value)
    with pytest.raises(shipland.ScenarioError, match="unknown field `gustz`"):
        s.set("wind.gustz", 3)
    with pytest.raises(shipland.ScenarioError, match="physics_rate_hz"):
        s.set("simulation.physics_rate_hz", -5.0)
    # a refused change leaves the scenario as it was
    assert s.to_toml() == before
    # ScenarioError is a ValueError, so generic handlers catch it
    assert issubclass(shipland.ScenarioError, ValueError)


def test_bad_input_raises_scenario_errors_naming_what_is_allowed(tmp_path):
    with pytest.raises(shipland.ScenarioError, match="the built-in presets are paper"):
        shipland.Scenario.preset("papr")
    with pytest.raises(shipland.ScenarioError, match="cannot read scenario file"):
        shipland.Scenario.from_file(tmp_path / "missing.toml")
    with pytest.raises(shipland.ScenarioError):
        shipland.Scenario.from_toml("name = 3")
    with pytest.raises(ValueError, match="built-in controllers are smc-dob, smc, pid"):
        shipland.run("paper", controller="lqr")


def test_a_run_gives_the_command_lines_summary_and_trajectory(cli, tmp_path):
    cli("run", "--preset", "paper", "--controller", "smc-dob", "--out", tmp_path / "cli", "--quiet")
    expected = json.loads((tmp_path / "cli" / "summary.json").read_text())
    r = shipland.run(shipland.Scenario.preset("paper"), controller="smc-dob")
    # the same core and the same JSON: equal, not close
    assert r.summary == expected
    assert r.outcome == "landed"
    with open(tmp_path / "cli" / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    assert list(r.trajectory) == header
    for i, name in enumerate(header):
        col = r.trajectory[name]
        assert isinstance(col, np.ndarray) and col.dtype == np.float64 and len(col) == len(values)
        # the CSV rounds to six decimals: the arrays hold the values it rounded (half a unit of 1e-6)
        assert np.max(np.abs(col - values[:, i])) <= 5.000001e-7, name
    df = r.trajectory.to_pandas()
    assert list(df.columns) == header and len(df) == len(values)


def test_seed_replaces_the_scenarios_seed():
    r = shipland.run("paper", seed=5)
    assert r.summary["seed"] == 5


def test_stepping_gives_the_same_landing_as_run():
    sim = shipland.Sim("paper", controller="smc-dob")
    st = sim.state()
    assert st["t_s"] == 0.0 and not sim.done
    # the landing starts on its reference, at the glide slope's start (the paper's [-1500, -250, 112] m)
    np.testing.assert_array_equal(st["position_m"], st["ref_position_m"])
    steps = 0
    while not sim.step(997):  # an odd chunk, so chunks straddle control and log ticks
        steps += 997
    assert sim.done and sim.state()["touched_down"]
    stepped = sim.result()
    assert stepped.summary == shipland.run("paper", controller="smc-dob").summary
    with pytest.raises(RuntimeError, match="result\\(\\) has been taken"):
        sim.step()
