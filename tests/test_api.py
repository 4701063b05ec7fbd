"""The notebook's API (rotor_core.api): the README's block as written, and the adapter held to the command line
and to linear superposition, so a wrong mapping of an operating point onto the solvers' parameters shows."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
from pathlib import Path

import numpy as np
import pytest

import rotor_core as rc
from rotor_core.cli import main
from tests.rotors import disk_on_shaft

ROOT = Path(__file__).resolve().parents[1]
BLOWER = ROOT / "docs" / "examples" / "blower.toml"


def readme_block() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("## Python API\n") :]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readme_python_api_block_runs_as_written(tmp_path, capsys):
    """The README's notebook block, in a folder with the examples where the README has them: its results are
    typed (tables as DataFrames, figures as Bokeh models) and its report is written."""
    pytest.importorskip("pandas")
    os.symlink(ROOT / "docs", tmp_path / "docs")
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        scope: dict = {}
        exec(compile(readme_block(), "README.md", "exec"), scope)
    finally:
        os.chdir(cwd)
    assert (tmp_path / "blower_run.html").stat().st_size > 10_000
    run, curve = scope["run"], scope["curve"]
    assert run.node == scope["rotor"].stations["disk stage 1"]
    assert list(scope["modes"].columns) == ["frequency_hz", "damping_ratio", "whirl", "growth_rate_1_s"]
    assert len(scope["curve_table"]) == 3 and "pp_y_m" in scope["curve_table"].columns
    from bokeh.model import Model

    assert scope["figures"] and all(isinstance(f, Model) for f in scope["figures"])
    assert scope["shaken"].environment is not None  # two tones: a foundation environment's run
    assert curve.kind == "frc" and all(r["converged"] for r in curve.rows)
    assert "3 of 3 points converged" in capsys.readouterr().out
    # the frc study's figure draws its rows' p-p y [um] along f_base (stable: every point here)
    (fig,) = curve.figures()
    data = fig.renderers[0].data_source.data
    assert data["value"] == [r["f_base_hz"] for r in curve.rows]
    np.testing.assert_allclose(data["y_stable"], [r["pp_y_m"] * 1e6 for r in curve.rows], rtol=1e-12)


def test_an_operating_point_runs_what_the_command_line_runs():
    """The API's sine run on a model file is the CLI's simulate on it to the last bit, and an empty operating
    point takes the file's [operating] table: catches an adapter that drops the preset, the file's speed or
    sine, or the unbalance."""
    rotor = rc.load_rotor(BLOWER)
    p = rotor.params(rc.OperatingPoint())
    assert (p.speed_rpm, p.base_frequency_hz, p.base_amplitude_m, p.unbalance_kgm) == (3600.0, 45.0, 1e-4, 2e-5)
    op = rc.OperatingPoint(speed_rpm=3000, unbalance_kgm=1e-5, base=rc.sine(60.0, 5e-5, "xy"))
    run = rotor.simulate(op, duration_s=0.2, discard_s=0.3, node="free end")
    argv = ["simulate", "--model", str(BLOWER), "--speed-rpm", "3000", "--unbalance", "1e-5", "--f-base", "60"]
    argv += ["--amplitude", "5e-5", "--direction", "xy", "--duration", "0.2", "--discard", "0.3"]
    argv += ["--node", "free end", "--json"]
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    cli = json.loads(out.getvalue())
    for key, value in run.measures.items():
        assert cli[key] == value, key


def test_two_tones_superpose_on_a_linear_rotor(tmp_path):
    """On a linear rotor (rigid bearings on supports, no gravity, no imperfection, one fixed step) the run under
    two tones, one along x with a 90 degree phase, is the sum of the runs under each, and a tone's 180 degrees
    flips its run: catches a tone dropped, a phase taken in radians or a direction swapped on the way from the
    operating point to the motion."""
    path = tmp_path / "linear.toml"
    path.write_text(
        disk_on_shaft(
            bearing="rigid = {}\nsupport = { mass_kg = 0.5, stiffness_n_m = [4e6, 4e6], damping_ns_m = [300, 300] }",
            tail='[damping]\nkind = "rayleigh_ratios"\nxi = [0.02, 0.02]\nat_hz = [10.0, 40.0]\n',
        )
    )
    rotor = rc.load_rotor(path)
    settings = dict(dt_s=2e-4, imperfection_m=0.0)

    def history(base):
        op = rc.OperatingPoint(speed_rpm=600, base=base, settings=settings)
        return rotor.simulate(op, duration_s=0.4, discard_s=0.2, node="disk disk").result.values

    a = history(rc.tones("9:1e-3:0:y,9:0:0:x"))
    b = history(rc.tones("9:0:0:y,23:4e-4:90:x"))
    both = history(rc.tones("9:1e-3:0:y,23:4e-4:90:x"))
    scale = np.max(np.abs(both))
    assert scale > 1e-5
    np.testing.assert_allclose(both, a + b, rtol=0, atol=1e-9 * scale)
    # the x tone moves x alone (a point-mass disk on isotropic rigid bearings: no gyroscopic coupling), and a
    # phase of 180 degrees is the same run's negative
    assert np.max(np.abs(b[:, 1])) < 1e-9 * scale < np.max(np.abs(b[:, 0]))
    flipped = history(rc.tones("23:4e-4:180:x"))
    np.testing.assert_allclose(flipped, -history(rc.tones("23:4e-4:0:x")), rtol=0, atol=1e-9 * scale)


def test_refusals_are_one_line():
    """What an operating point cannot be is refused before anything runs, naming what to do instead."""
    rotor = rc.load_rotor(BLOWER)
    with pytest.raises(ValueError, match="takes the foundation's single sine.*environment study"):
        rotor.study("frc", rc.OperatingPoint(base=rc.tones("45:1e-4,90:1e-5")), start=40, stop=50, n=3)
    with pytest.raises(ValueError, match="length_m: describe the paper's machine"):
        rotor.params(rc.OperatingPoint(settings={"length_m": 2.0}))
    with pytest.raises(ValueError, match="station 'impeller': not one of 'drive end', 'free end'"):
        rotor.node("impeller")
    with pytest.raises(FileNotFoundError, match="not a file"):
        rc.load_rotor("no_such_rotor.toml")
    with pytest.raises(TypeError, match="OperatingPoint.base"):
        rotor.simulate(rc.OperatingPoint(base=3.0))


def test_the_paper_machine_through_the_api_is_the_preset():
    """``load_rotor("paper", preset)`` at an operating point is the preset with those knobs, value for value."""
    rotor = rc.load_rotor("paper", preset="passive")
    p = rotor.params(rc.OperatingPoint(speed_rpm=3000, base=rc.sine(80.0, 2e-4), settings={"loss_factor": 0.2}))
    q = rc.RotorParams.preset(
        "passive", speed_rpm=3000.0, base_frequency_hz=80.0, base_amplitude_m=2e-4, loss_factor=0.2
    )
    assert p.values() == q.values()
    assert rotor.model.n_nodes == q.n_elements + 1


def test_modes_and_criticals_through_the_api_are_the_commands():
    """A rotor's modes and criticals are the ``modes`` and ``criticals`` commands' on the same file (to 1e-9:
    the eigensolver's threads round differently from call to call); its mode figures are the first vibration
    modes' shapes."""
    rotor = rc.load_rotor(BLOWER)
    modes = rotor.modes()

    def command(*argv):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main([*argv, "--model", str(BLOWER), "--json"]) == 0
        return json.loads(out.getvalue())

    cli = command("modes")
    assert modes.table["frequency_hz"].tolist() == pytest.approx(cli["frequencies_hz"], rel=1e-9)
    assert modes.table["damping_ratio"].tolist() == pytest.approx(cli["damping_ratios"], rel=1e-9, abs=1e-12)
    figs = modes.figures(3)
    assert [f.title.text.split(":")[0] for f in figs] == [f"mode {sh['index']}" for sh in modes.shapes(3)]
    crit = rotor.criticals()  # the file's [operating] band, 3300-3900 rpm
    rows = command("criticals")["criticals"]
    assert len(crit.rows) == len(rows) > 0
    for mine, theirs in zip(crit.rows, rows):
        for key in ("speed_rpm", "amplification_factor", "separation_margin_pct", "required_margin_pct"):
            assert mine[key] == pytest.approx(theirs[key], rel=1e-9), key
        assert mine["passes"] == theirs["passes"] and mine["speed_rpm"] > 3900
