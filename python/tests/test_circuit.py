"""gridrl.Circuit gives `gridrl solve --csv`'s numbers to the last printed digit."""

import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

import gridrl
from conftest import shared_path

RAD_TO_DEG = 57.29577951308232  # the constant cmd_solve.cc prints angles with

# The feeders of ../shared/feeders (and Iowa 240) that load; the C++ feeder tests use the same.
SHARED_FEEDERS = [
    "feeders/13Bus/IEEE13Nodeckt.dss",
    "feeders/123Bus/IEEE123Master.dss",
    "feeders/34Bus/Run_IEEE34Mod1.dss",
    "feeders/34Bus/Run_IEEE34Mod2.dss",
    "feeders/37Bus/ieee37.dss",
    "feeders/8500-Node/Run_8500Node.dss",
    "feeders/8500-Node/Run_8500Node_Unbal.dss",
    "feeders/LVTestCase/Master.dss",
    "data/iowa240/opendss/Master.dss",
]


def cli_csv(cli, *args):
    out = subprocess.run([cli, "solve", "--csv", *args], check=True, capture_output=True,
                         text=True).stdout
    lines = out.strip().splitlines()
    assert lines[0] == "bus.node,Vmag_volts,Vpu,angle_deg"
    return lines[1:]


def python_csv(circuit):
    """The CSV rows cmd_solve.cc prints, formatted from the module's arrays."""
    v = circuit.voltages
    pu = circuit.voltages_pu
    rows = []
    for name, vk, pk in zip(circuit.node_names, v, pu):
        rows.append("%s,%.6f,%.9f,%.6f" % (name, abs(vk), pk, math.atan2(vk.imag, vk.real)
                                           * RAD_TO_DEG))
    return rows


def assert_same_rows(expected, got):
    assert len(got) == len(expected)
    bad = [(e, g) for e, g in zip(expected, got) if e != g]
    assert not bad, f"{len(bad)} of {len(expected)} rows differ, first: {bad[0]}"


def test_builtin_matches_cli(gridrl_cli):
    c = gridrl.Circuit.builtin(seed=1)
    s = c.solve()
    assert s.converged and s.iterations > 0
    assert_same_rows(cli_csv(gridrl_cli, "--builtin"), python_csv(c))


def test_builtin_other_seed_and_tolerance(gridrl_cli):
    c = gridrl.Circuit.builtin(seed=3)
    assert c.solve(tolerance=1e-10).converged
    assert_same_rows(cli_csv(gridrl_cli, "--builtin", "--seed", "3", "--tolerance", "1e-10"),
                     python_csv(c))


@pytest.mark.parametrize("script", SHARED_FEEDERS)
def test_shared_feeder_matches_cli(gridrl_cli, script):
    path = shared_path(script)
    c = gridrl.Circuit.from_dss(path)
    assert c.solve().converged
    assert_same_rows(cli_csv(gridrl_cli, path), python_csv(c))


def test_arrays_and_names():
    c = gridrl.Circuit.builtin()
    c.solve()
    v = c.voltages
    assert v.dtype == np.complex128 and v.shape == (len(c.node_names),)
    pu = c.voltages_pu
    assert pu.dtype == np.float64 and pu.shape == v.shape
    assert 0.9 < np.median(pu) < 1.1
    assert c.voltages is not c.voltages  # each call a fresh copy: the caller may keep it
    src = c.source_power_kva
    assert isinstance(src, complex) and src.real > 0
    assert c.load_power_kva.real < src.real  # losses are positive
    assert all(r.tap_pu > 0 for r in c.regulators)


def test_set_load_moves_the_voltages():
    c = gridrl.Circuit.builtin()
    name = c.loads[0]
    c.set_load(name, kw=2.0, kvar=0.5)
    c.solve()
    before = c.source_power_kva
    c.set_load(name, kw=12.0)  # kvar stays 0.5 (a house: more would collapse its voltage)
    assert c.solve().converged
    delta = c.source_power_kva - before
    assert 9.9 < delta.real < 11  # 10 kW more, a little more lost on the way
    assert abs(delta.imag) < 1


def test_set_loads_vectorized_equals_one_by_one():
    a, b = gridrl.Circuit.builtin(), gridrl.Circuit.builtin()
    a.solve()
    b.solve()
    n = len(a.loads)
    kw = np.linspace(1.0, 20.0, n)
    kvar = np.linspace(0.5, 5.0, n)
    a.set_loads(kw, kvar)
    for name, p, q in zip(b.loads, kw, kvar):
        b.set_load(name, kw=p, kvar=q)
    a.solve()
    b.solve()
    assert np.array_equal(a.voltages, b.voltages)


def test_load_powers_follow_set_loads():
    c = gridrl.Circuit.builtin()
    kw, kvar = c.load_powers
    assert kw.shape == kvar.shape == (len(c.loads),) and kw.sum() > 0
    c.set_loads(2 * kw)
    kw2, kvar2 = c.load_powers
    assert np.array_equal(kw2, 2 * kw) and np.array_equal(kvar2, kvar)


def test_set_loads_kw_only_keeps_kvar():
    a, b = gridrl.Circuit.builtin(), gridrl.Circuit.builtin()
    a.solve()
    b.solve()
    kw = np.full(len(a.loads), 3.0)
    a.set_loads(kw)
    for name in b.loads:
        b.set_load(name, kw=3.0)
    a.solve()
    b.solve()
    assert np.array_equal(a.voltages, b.voltages)


def test_bad_input_raises():
    with pytest.raises(gridrl.Error, match="nope.dss"):
        gridrl.Circuit.from_dss("/nonexistent/nope.dss")
    c = gridrl.Circuit.builtin()
    c.solve()
    with pytest.raises(gridrl.Error, match="no load named 'no_such_load'"):
        c.set_load("no_such_load", kw=1.0)
    with pytest.raises(ValueError, match="shape"):
        c.set_loads(np.zeros(len(c.loads) + 1))
    with pytest.raises(TypeError, match="floating dtype"):
        c.set_loads(np.zeros(len(c.loads), dtype=np.int64))
    bad = np.zeros(len(c.loads))
    bad[3] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        c.set_loads(bad)
    with pytest.raises(ValueError, match="finite"):
        c.set_load(c.loads[0], kw=float("inf"))


def test_script_error_carries_file_and_line(tmp_path):
    script = tmp_path / "bad.dss"
    script.write_text("New Circuit.x basekv=12.47\nNew Line.l1 bus1=sourcebus bus2=b length=oops\n")
    with pytest.raises(gridrl.Error) as info:
        gridrl.Circuit.from_dss(str(script))
    assert f"{script}:2" in str(info.value)
    assert isinstance(info.value, RuntimeError)


def test_voltages_before_solve_say_so(tmp_path):
    script = tmp_path / "unsolved.dss"
    script.write_text("New Circuit.x basekv=12.47\n")
    c = gridrl.Circuit.from_dss(str(script))
    with pytest.raises(gridrl.Error, match="not solved yet"):
        c.voltages


def test_command_matches_cli_dash_c(gridrl_cli):
    path = shared_path("feeders/13Bus/IEEE13Nodeckt.dss")
    taps = "Transformer.reg1.taps=[1 1.05]"
    c = gridrl.Circuit.from_dss(path)
    c.command(taps)
    assert c.solve(tolerance=1e-10).converged
    assert_same_rows(cli_csv(gridrl_cli, path, "--tolerance", "1e-10", "-c", taps),
                     python_csv(c))
    with pytest.raises(gridrl.Error, match="command"):
        c.command("New Frobnicator.x")


def test_set_load_is_an_opendss_kw_kvar_edit(gridrl_cli):
    """set_load(kw=, kvar=) then the script's own kW-only edit: the pf the edit uses is the
    one kW and kvar set, as in OpenDSS (and `gridrl solve -c`)."""
    path = shared_path("feeders/13Bus/IEEE13Nodeckt.dss")
    c = gridrl.Circuit.from_dss(path)
    c.set_load("671", kw=900.0, kvar=-436.0)
    c.command("Load.671.kW=600")
    assert c.solve(tolerance=1e-10).converged
    expected = cli_csv(gridrl_cli, path, "--tolerance", "1e-10", "-c", "Load.671.kW=900 kvar=-436",
                       "-c", "Load.671.kW=600")
    assert_same_rows(expected, python_csv(c))


def test_solve_series_gives_every_step_as_the_cli_series(gridrl_cli, tmp_path):
    """A regulator in time mode: every step's voltages equal gridrl solve --csv-series's."""
    script = str(Path(__file__).resolve().parents[2] / "tests/dss_cases/timed_regulator.dss")
    mode = "Set mode=daily stepsize=1s number=45 controlmode=time"
    out = tmp_path / "series.csv"
    subprocess.run([gridrl_cli, "solve", script, "-c", mode, "-c", "Solve", "--csv-series",
                    str(out)], check=True, capture_output=True)
    c = gridrl.Circuit.from_dss(script)
    with pytest.raises(gridrl.Error, match="snapshot mode"):
        c.solve_series()
    c.command(mode)
    s = c.solve_series()
    assert s["voltages_pu"].shape == (45, len(c.node_names))
    assert list(s["hour"]) == [0] * 45 and list(s["sec"]) == [float(k) for k in range(1, 46)]
    assert s["regcontrols"] == ["reg"] and s["taps"].shape == (45, 1)
    taps = s["taps"][:, 0]
    assert taps[24] == 0 and taps[25] == 1, "the first tap 15 s after the load step at 11 s"
    assert s["tap_operations"] == [int(taps[-1])] and taps[-1] >= 5
    lines = out.read_text().splitlines()
    assert lines[0] == "step,hour,sec," + ",".join(c.node_names)
    for k, line in enumerate(lines[1:]):
        cells = line.split(",")
        assert cells[3:] == ["%.9f" % v for v in s["voltages_pu"][k]], f"step {k + 1}"
