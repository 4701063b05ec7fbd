"""The command line: JSON contracts, exit codes, and clean rejection of bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from rotor_core.cli import main


def run_cli(*args):
    proc = subprocess.run([sys.executable, "-m", "rotor_core", *args], capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


def test_modes_json_contract():
    rc, out, err = run_cli("modes", "--json")
    assert rc == 0, err
    d = json.loads(out)
    for key in ("frequencies_hz", "damping_ratios", "whirl", "stable"):
        assert key in d
    f = d["frequencies_hz"]
    assert f == sorted(f) and len(f) == len(d["damping_ratios"]) == len(d["whirl"])
    assert d["paper_first_natural_hz"] == 85.0 and 40 < d["first_natural_hz"] < 100
    assert d["closed_clearance"]["stable"] is False


def test_modes_shaft_only_free_free_has_rigid_modes(capsys):
    assert main(["modes", "--shaft-only", "--end-stiffness", "0", "--speed-rpm", "0", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    f = np.array(d["frequencies_hz"])
    assert np.allclose(f[:4], 0.0) and f[4] > 100
    assert len(f) == 4 * 21  # one entry per whirl-pair member: as many as DOFs
    assert (
        main(["modes", "--shaft-only", "--end-stiffness", "1e15", "--speed-rpm", "0", "--elements", "40", "--json"])
        == 0
    )
    f = json.loads(capsys.readouterr().out)["frequencies_hz"]
    assert f[0] == pytest.approx(230.67, rel=1e-3)  # pinned-pinned Timoshenko first mode


def test_simulate_json_contract_and_out_file(tmp_path):
    path = tmp_path / "run.npz"
    rc, out, err = run_cli(
        "simulate",
        "--ring",
        "viscous",
        "--f-base",
        "100",
        "--amplitude",
        "2e-4",
        "--duration",
        "0.5",
        "--json",
        "--out",
        str(path),
    )
    assert rc == 0, err
    d = json.loads(out)
    for key in (
        "f_rot_hz",
        "f_vc_hz",
        "b_n",
        "node",
        "pp_x_m",
        "pp_y_m",
        "peaks_x",
        "peaks_y",
        "settled",
        "diverged",
        "diverged_at_s",
        "n_steps",
        "dt_s",
        "solver_wall_s",
    ):
        assert key in d
    assert d["f_vc_hz"] == pytest.approx(224.0) and d["b_n"] == 3.2 and d["node"] == 10
    assert d["diverged"] is False and d["settled"] is True
    top = max(d["peaks_y"], key=lambda pk: pk["amplitude_m"])
    assert top["freq_hz"] == pytest.approx(100.0, abs=1.0)
    table = {(row["direction"], round(row["freq_hz"])): row for row in d["combination_table"]}
    assert table[("y", 100)]["relation"] == "f_base" and table[("y", 100)]["m"] == 1
    assert table[("x", 124)]["relation"] == "f_vc - f_base"
    assert set(d["combination_table"][0]) == {"freq_hz", "amplitude_m", "direction", "relation", "m", "n", "k"}
    with np.load(path) as z:
        assert z["values"].shape[1] == len(z["dof_names"]) == 92
        assert "params_json" in z


def test_statics_json_carries_the_weight_through_the_balls(capsys):
    """The rotor's weight (shaft + inner rings) goes through the loaded balls, half per bearing, and the whole
    weight through the support springs; the shaft ends sit centred on their outer rings."""
    from rotor_core import RotorParams

    assert main(["statics", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    p = RotorParams.preset("paper")
    rotor = (
        p.density_kg_m3 * np.pi * (p.outer_radius_m**2 - p.inner_radius_m**2) * p.length_m + 2 * p.inner_ring_mass_kg
    ) * p.gravity_m_s2
    for loads in d["ball_loads_n"]:
        assert len(loads) == p.n_balls and sum(1 for f in loads if f > 0) == 1  # one ball at 270 deg
        assert sum(loads) == pytest.approx(rotor / 2, rel=1e-8)
    total = rotor + 2 * (p.outer_ring_mass_kg + p.support_mass_kg) * p.gravity_m_s2
    assert -p.support_stiffness_y * sum(d["support_y_m"]) == pytest.approx(total, rel=1e-8)
    assert all(abs(dx) < 1e-12 for dx, _ in d["bearing_relative_m"])
    assert len(d["shaft_y_m"]) == p.n_elements + 1 and d["b_n"] == 3.2


def test_set_reaches_any_parameter_and_simulate_reports_the_bearing_nodes(capsys):
    assert (
        main(
            [
                "simulate",
                "--ring",
                "viscous",
                "--f-base",
                "100",
                "--amplitude",
                "2e-4",
                "--duration",
                "0.3",
                "--set",
                "rayleigh_xi1=0.03",
                "--set",
                "rayleigh_xi2=0.03",
                "--set",
                "b_n=none",
                "--json",
            ]
        )
        == 0
    )
    d = json.loads(capsys.readouterr().out)
    assert d["b_n"] == pytest.approx(d["b_n_geometric"]) and d["b_n"] < 3.1  # b_n=none: from the geometry
    assert [b["node"] for b in d["bearings"]] == [0, 20]
    for b in d["bearings"]:
        assert b["pp_y_m"] > 0 and b["peaks_y"]
    # the model is symmetric about midspan and so is the response at the two bearings
    assert d["bearings"][0]["pp_y_m"] == pytest.approx(d["bearings"][1]["pp_y_m"], rel=1e-6)


def test_simulate_divergence_exits_3_with_json():
    rc, out, err = run_cli("simulate", "--f-base", "80", "--amplitude", "2e-4", "--duration", "0.5", "--json")
    assert rc == 3
    d = json.loads(out)
    assert d["diverged"] is True and 0 < d["diverged_at_s"] < 3
    assert "backward" in d["divergence_reason"]


def test_campbell_json_has_crossings_and_verdicts(capsys):
    assert main(["campbell", "--points", "11", "--modes", "4", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    rows = d["rows"]  # the study engine's Campbell result, as the dashboard gets it
    assert d["kind"] == "campbell" and np.array([r["frequencies_hz"] for r in rows]).shape == (11, 4)
    one_x = [c for c in d["meta"]["crossings"] if c["line"] == "1X"]
    # each 1X critical speed is where a mode frequency equals the rotation frequency
    assert one_x and all(abs(c["freq_hz"] - c["speed_rpm"] / 60) < 1e-6 for c in one_x)
    # the skew ring: stable about static equilibrium, unstable with the clearance closed
    assert all(r["stable"] for r in rows) and not any(r["closed_clearance_stable"] for r in rows)


def test_runup_command_peaks_and_exit_codes(tmp_path, capsys):
    out = tmp_path / "ru.npz"
    assert (
        main(["runup", "--from-rpm", "2400", "--to-rpm", "6000", "--ring", "viscous", "--json", "--out", str(out)]) == 0
    )
    d = json.loads(capsys.readouterr().out)["meta"]  # the study engine's run-up result
    assert not d["diverged"] and 3500 < d["peaks"][0]["speed_rpm"] < 5500
    with np.load(out) as z:
        assert len(z["speed_rpm"]) == len(z["amp_y_m"]) > 50
    # the skew ring at a high loss factor diverges near standstill: exit 3 with the reason
    assert main(["runup", "--to-rpm", "3000", "--eta", "0.4", "--json"]) == 3
    d = json.loads(capsys.readouterr().out)["meta"]
    assert d["diverged"] and d["divergence_speed_rpm"] < 3000


@pytest.mark.parametrize(
    "args,flag",
    [
        (["simulate", "--speed-rpm", "-5"], "--speed-rpm"),
        (["simulate", "--speed-rpm", "fast"], "--speed-rpm"),
        (["simulate", "--amplitude", "1"], "--amplitude"),
        (["simulate", "--f-base", "-1"], "--f-base"),
        (["simulate", "--eta", "7"], "--eta"),
        (["simulate", "--eta", "nan"], "--eta"),
        (["simulate", "--ring", "rubber"], "--ring"),
        (["simulate", "--direction", "z"], "--direction"),
        (["simulate", "--unbalance", "-1e-5"], "--unbalance"),
        (["simulate", "--duration", "0"], "--duration"),
        (["simulate", "--discard", "soon"], "--discard"),
        (["simulate", "--discard", "-1"], "--discard"),
        (["simulate", "--node", "99"], "--node"),
        (["simulate", "--node", "middle"], "--node"),
        (["simulate", "--elements", "1"], "--elements"),
        (["simulate", "--out", "run.csv"], "--out"),
        (["simulate", "--preset", "nope"], "--preset"),
        (["modes", "--end-stiffness", "-3"], "--end-stiffness"),
        (["modes", "--speed-rpm", "1e9"], "--speed-rpm"),
        (["frobnicate"], "frobnicate"),
        (["runup", "--alpha", "0"], "--alpha"),
        (["runup", "--to-rpm", "100", "--from-rpm", "200"], "--to-rpm"),
        (["runup", "--window", "0"], "--window"),
        (["campbell", "--points", "1"], "--points"),
        (["sweep"], "sweep"),
        (["sweep", "--f-base", "1:2:x"], "--f-base"),
        (["sweep", "--set", "nonsense=3"], "--set"),
        (["simulate", "--set", "nonsense=3"], "--set"),
        (["simulate", "--set", "n_balls=2.5"], "--set n_balls"),
        (["simulate", "--set", "rayleigh_xi1=7"], "--set rayleigh_xi1"),
        (["simulate", "--set", "ring_model=rubber"], "--set ring_model"),
        (["simulate", "--set", "loss_factor"], "--set"),
        (["statics", "--set", "clearance_m=-1"], "--set clearance_m"),
        (["reproduce", "--out", "/tmp/x", "--only", "fig99"], "--only"),
    ],
)
def test_bad_input_is_one_line_exit_2(args, flag, capsys):
    rc = main(args)
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert flag in err
