"""The examples in python/examples run to the end (shortened), as a user would start them."""

import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "python" / "examples"


def run_example(name, *args):
    result = subprocess.run([sys.executable, str(EXAMPLES / name), *args], env=os.environ,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_powerflow_example_runs():
    out = run_example("powerflow.py")
    assert "iterations" in out


def test_local_rule_example_runs():
    out = run_example("local_rule.py", "--episodes", "1")
    assert "voltvar-integral" in out


def test_ppo_example_trains_and_evaluates():
    pytest.importorskip("torch", reason="python3-torch is not installed (scripts/setup installs it)")
    out = run_example("ppo.py", "--iterations", "2", "--steps", "20", "--episodes", "1")
    assert "iteration   2" in out
    # The three controllers are judged on the same test days.
    for name in ("none", "voltvar-integral", "ppo"):
        assert f"test days  {name}" in out


def test_sb3_example_trains_and_evaluates():
    pytest.importorskip("stable_baselines3",
                        reason="stable-baselines3 is not installed (scripts/setup)")
    out = run_example("sb3_ppo.py", "--timesteps", "256", "--n-steps", "128", "--episodes", "1")
    assert "trained 256 steps" in out
    for name in ("none", "voltvar-integral", "sb3-ppo"):
        assert f"test days  {name}" in out
