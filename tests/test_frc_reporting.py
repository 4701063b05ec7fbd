"""What `frc` says about its own work (issue 36 item 2): its cost estimate before it starts, a line a point on
stderr when no terminal shows a bar, and a curve with points that have no answer ends with exit status 4 and
one paragraph naming them with what may get them one (before: "NOT CONVERGED" in the table and exit 0)."""

from __future__ import annotations

import json

import pytest

from rotor_core.cli import main, study_commands

RUN = ["frc", "--preset", "passive", "--f-base", "90:100:2", "--amplitude", "2e-4", "--stability", "none"]


@pytest.fixture
def last_point_unsolved(monkeypatch):
    """The real curve, its last point then marked as the harmonic balance leaves a point it could not solve."""
    real = study_commands.study_result

    def study_result(*args, **kwargs):
        out = real(*args, **kwargs)
        out["rows"][-1].update(converged=False, residual=0.31, stable=None)
        return out

    monkeypatch.setattr(study_commands, "study_result", study_result)


def test_a_curve_reports_its_estimate_and_each_point_on_stderr_when_piped(capsys):
    assert main(RUN) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("frc: 2 points, 69 harmonics, estimated at about")
    assert err[1].startswith("frc: 1/2 after") and err[1].endswith("f_base_hz 90 no verdict")
    assert err[2].startswith("frc: 2/2 after") and "f_base_hz 100" in err[2]


def test_points_without_an_answer_end_the_command_with_status_4_and_say_what_to_try(capsys, last_point_unsolved):
    assert main(RUN) == 4
    out = capsys.readouterr().out
    assert "NOT CONVERGED (residual 0.31): no verdict" in out
    advice = out.strip().splitlines()[-1]
    assert advice.startswith("NO ANSWER at 1 point (100): the harmonic balance did not converge")
    assert "--harmonics f_base=20,f_vc=8" in advice and "(exit status 4)" in advice
    assert main([*RUN, "--json"]) == 4
    d = json.loads(capsys.readouterr().out)
    assert d["n_not_converged"] == 1 and d["not_converged_advice"] == advice


def test_the_pace_after_the_first_point_gives_the_time_to_go():
    """The first point (a curve's solve from rest) sets where the pace is measured from; a later point's time
    to go is the points after the first at their own pace; none at the first or the last."""
    from rotor_core.cli.common import to_go_text

    first: list = []
    assert to_go_text(first, 1, 11, 25.0) == "" and first == [(1, 25.0)]
    assert to_go_text(first, 3, 11, 29.0) == "; about 16 s to go"  # 2 s a point after the first, 8 left
    assert to_go_text(first, 11, 11, 45.0) == ""
    assert to_go_text([(1, 0.0)], 2, 400, 2.0) == "; about 13 min to go"


def test_the_estimate_is_measured_on_the_machine_at_hand():
    """A point's cost is probed on the model itself: the drive line (10 link coordinates, 158 averaged modes
    under Hill's cutoff) costs several times the paper's machine a point (about 2.3 s against 0.2 s measured);
    the estimate that scaled the paper's cost by the lattice alone gave the drive line less than the paper."""
    from rotor_core import RotorParams
    from rotor_core.model.resolve import bind_model
    from rotor_core.studies.frc import FrcSpec

    spec = FrcSpec(start=60.0, stop=80.0, n=10, stability="hill")
    paper = RotorParams.preset("passive", base_amplitude_m=2e-4)
    line = bind_model(RotorParams(), "tail-rotor-driveline")
    line.base_amplitude_m = 1e-4
    assert spec.estimated_s(0, line) > 5 * spec.estimated_s(0, paper)
