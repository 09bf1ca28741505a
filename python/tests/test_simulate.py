"""gridrl.simulate gives `gridrl simulate --json`'s dict, for baselines and Python policies."""

import json
import subprocess

import numpy as np
import pytest

import gridrl


def cli_simulate(cli, *args):
    out = subprocess.run([cli, "simulate", "--json", *args], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def without_timing(d):
    d = dict(d)
    d.pop("wall_s")  # the only field that is a measurement
    return d


@pytest.mark.parametrize("controller", ["none", "voltvar-integral"])
def test_simulate_matches_cli(gridrl_cli, controller):
    expected = cli_simulate(gridrl_cli, "--controller", controller, "--start", "172:6",
                            "--days", "0.5", "--step", "30min", "--agents", "8",
                            "--measurement-noise", "0.002", "--outage", "0.1")
    got = gridrl.simulate({"agents": "8"}, controller, start_day=172, start_hour=6, days=0.5,
                          step_s=1800, measurement_noise=0.002, outage=0.1)
    assert without_timing(got) == without_timing(expected)
    assert got["figures"]["steps"] == 24


def test_a_python_policy_runs_over_a_day():
    calls = []

    def hold_still(obs):
        calls.append(obs.shape)
        return np.zeros_like(obs)

    r = gridrl.simulate({"agents": "4"}, hold_still, start_day=172, days=1, control_steps=3)
    assert r["figures"]["steps"] == 24
    assert len(calls) == 24 * 3 and calls[0] == (1, 4, 2)
    assert np.isfinite(r["figures"]["v_max_pu"])


def test_bad_options_raise():
    with pytest.raises(ValueError):
        gridrl.simulate({}, "none", start_day=0)
    with pytest.raises(gridrl.Error):
        gridrl.simulate({}, "none", days=0.3, step_s=3600)  # not a whole number of steps
    with pytest.raises(gridrl.Error):
        gridrl.simulate({}, "none", regulators="sometimes")
