"""The ring designer (issue 38 item 4): on the paper's machine as a file, a search over the rings' stiffness and
loss factor finds a design whose worst transmissibility over the band is below the paper's skew ring's (whose
curve is unstable there), stable at every point; the written file is the design that was evaluated; damping
lowers the peak at every stiffness searched; the refusals are one line."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from rotor_core.cli import main

BAND = ["--f-base", "10:300:8", "--amplitude", "2e-4", "--speed-rpm", "4200"]


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("design")
    out = folder / "design.toml"
    argv = ["design-rings", "--model", "paper-machine", *BAND, "--grid", "2x2", "--refine", "3"]
    argv += ["--law", "hysteretic", "--stiffness", "3e5:3e6", "--loss", "0.05:0.5", "--workers", "1"]
    argv += ["--out", str(out), "--json", "--no-progress", "--yes"]
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(argv) == 0
    return json.loads(text.getvalue()), out


def test_the_design_beats_the_skew_ring_stable_throughout_and_its_file_is_what_was_evaluated(designed):
    """The paper's skew ring is unstable over part of the band (its backward whirl); the best hysteretic design
    within the bounds is stable at every point and its worst transmissibility is lower; the file written
    extends the built-in machine and, run by frc over the same band, gives that worst transmissibility to
    round-off. Catches a design file that does not carry the evaluated ring (a lost loss factor, the original
    law kept) or an objective taken over unstable points."""
    result, out = designed
    meta = result["meta"]
    base, best = meta["baseline"], meta["best"]
    assert base["feasible"] is False and base["n_unstable"] > 0
    assert best["feasible"] and best["objective"] < base["objective"]
    assert 3e5 <= best["stiffness_n_m"] <= 3e6 and 0.05 <= best["loss_factor"] <= 0.5
    text = out.read_text()
    assert 'extends = "paper-machine"' in text and text.count('law = "hysteretic"') == 2
    check = io.StringIO()
    argv = ["frc", "--model", str(out), *BAND, "--stability", "hill", "--check", "0", "--json", "--no-progress"]
    with contextlib.redirect_stdout(check):
        assert main(argv) == 0
    rows = json.loads(check.getvalue())["rows"]
    assert all(r["stable"] for r in rows)
    assert max(r["transmissibility"] for r in rows) == pytest.approx(best["objective"], rel=1e-9)


def test_more_loss_lowers_the_peak_at_each_stiffness_and_the_front_trades_stiffness_for_it(designed):
    """Where the worst point of the lightly damped ring is a resonance (transmissibility above 2: the stiff
    end, its mode inside the band), the more damped ring at that stiffness has the lower peak (a loss factor that
    did not reach the ring would leave them equal; above a resonance damping raises the transmission, so the
    soft end, whose worst point on this 8-point band is the low-frequency plateau near 1, says nothing); along
    the Pareto front a softer design is better, never worse."""
    result, _ = designed
    grid = [r for r in result["rows"] if r["stage"] == "grid"]
    peaked = 0
    for k in {r["stiffness_n_m"] for r in grid}:
        at = sorted((r for r in grid if r["stiffness_n_m"] == k), key=lambda r: r["loss_factor"])
        if at[0]["objective"] > 2.0:
            assert at[-1]["objective"] < 0.6 * at[0]["objective"], k
            peaked += 1
    assert peaked >= 1
    front = result["meta"]["front"]
    assert front and all(a["objective"] < b["objective"] for a, b in zip(front, front[1:]))
    assert all(a["stiffness_n_m"] < b["stiffness_n_m"] for a, b in zip(front, front[1:]))


@pytest.mark.parametrize(
    "extra, words",
    [
        (
            ["--model", "paper"],
            "takes a model (a built-in or a model file): the paper's machine as a file is the built-in paper-machine",
        ),
        (["--model", "paper-machine", "--stiffness", "3e6:3e5"], "stiffness: 3e+06:300000 must satisfy"),
        (["--model", "paper-machine", "--grid", "5by4"], "--grid: write KxE"),
        (["--model", "paper-machine", "--law", "rubber"], "law: one of"),
    ],
)
def test_refusals(extra, words, capsys):
    assert main(["design-rings", *BAND, *extra]) == 2
    assert words in capsys.readouterr().err
