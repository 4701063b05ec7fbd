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
