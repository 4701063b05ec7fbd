"""The study engine (rotor_core.studies.engine): a study kind written in this file, without editing the package,
registers, runs, streams, stops, exports and reports like the built-in ones; and the CLI's study commands run
through the engine's kinds.

The kind here sweeps Young's modulus and reports the bare shaft's first free-free bending frequency: with the
shear modulus tied to E by Poisson's ratio, every stiffness scales with E and the frequencies with sqrt(E) exactly
(Timoshenko or not), so a spec that set its values on the wrong parameter, or rows that did not follow their
values, fails the scaling law."""

from __future__ import annotations

import csv
import io
import json
import time
from dataclasses import dataclass

import numpy as np
import pytest

from rotor_core import RotorParams
from rotor_core.live import StopRun
from rotor_core.modal import shaft_modes
from rotor_core.params import assumptions
from rotor_core.studies import (
    KINDS,
    Spec,
    StudyDone,
    StudyKind,
    StudyPoint,
    StudyStarted,
    register,
    run_study,
    study_csv,
    study_npz,
    study_report,
    study_spec,
)
from rotor_core.studies.engine import finish


@dataclass
class StiffnessSpec(Spec):
    """``start``..``stop``: Young's modulus [Pa], ``n`` values."""

    swept = "youngs_modulus_pa"


class FreeFreeBending(StudyKind):
    name = "free_free_bending"
    title = "free-free bending against Young's modulus"
    spec = StiffnessSpec

    def run(self, p, spec, ctx):
        t0 = time.perf_counter()
        values = spec.values()
        yield StudyStarted(self.name, len(values), "first free-free bending mode of the bare shaft", assumptions(p))
        rows, stopped = [], False
        try:
            for v in values:
                m = shaft_modes(spec.params_at(p, v), speed_rpm=0.0)
                row = dict(youngs_modulus_pa=v, first_bending_hz=float(m.frequencies_hz[m.frequencies_hz > 1.0][0]))
                rows.append(row)
                yield StudyPoint(self.name, len(rows), len(values), [row])
        except StopRun:
            stopped = True
        yield finish(spec, p, rows, {}, stopped, t0)

    def summary(self, result):
        f = [r["first_bending_hz"] for r in result["rows"]]
        return f"first bending {min(f):.4g} to {max(f):.4g} Hz"


@pytest.fixture
def kind():
    register(FreeFreeBending())
    yield KINDS["free_free_bending"]
    del KINDS["free_free_bending"]


def shaft() -> RotorParams:
    return RotorParams.preset("passive")


def test_a_kind_from_a_test_file_runs_and_follows_the_scaling_law(kind):
    spec = study_spec("free_free_bending", 3.4e10, 13.6e10, 3)
    events = list(run_study(shaft(), spec))
    assert isinstance(events[0], StudyStarted) and isinstance(events[-1], StudyDone)
    assert [e.done for e in events if isinstance(e, StudyPoint)] == [1, 2, 3]
    rows = events[-1].result["rows"]
    e0, f0 = rows[0]["youngs_modulus_pa"], rows[0]["first_bending_hz"]
    assert [r["youngs_modulus_pa"] for r in rows] == [3.4e10, 8.5e10, 13.6e10]
    for r in rows:
        assert r["first_bending_hz"] / f0 == pytest.approx(np.sqrt(r["youngs_modulus_pa"] / e0), rel=1e-9)
    assert events[-1].result["spec"]["kind"] == "free_free_bending"
    assert kind.summary(events[-1].result).startswith("first bending")


def test_its_exports_and_report_come_from_the_engine(kind, tmp_path):
    result = list(run_study(shaft(), study_spec("free_free_bending", 6.8e10, 6.8e10, 1)))[-1].result
    lines = list(csv.reader(io.StringIO(study_csv(result))))
    assert lines[0][0].startswith("# rotor_core free_free_bending study: hysteretic ring")
    assert lines[1] == ["first_bending_hz", "youngs_modulus_pa"]  # the default table: the rows' scalars
    study_npz(result, str(tmp_path / "s.npz"))
    with np.load(tmp_path / "s.npz") as z:
        assert z["youngs_modulus_pa"].tolist() == [6.8e10]
        assert json.loads(str(z["study_json"]))["kind"] == "free_free_bending"
    html = open(study_report(result, str(tmp_path / "s.html"))["html"]).read()
    assert "free-free bending against Young" in html and "youngs_modulus_pa" in html


def test_a_stop_thrown_in_keeps_the_points_so_far(kind):
    events = run_study(shaft(), study_spec("free_free_bending", 3e10, 9e10, 20))
    next(events)
    next(events)
    done = events.throw(StopRun())
    assert done.stopped and len(done.result["rows"]) == 1


@pytest.mark.parametrize(
    "args, kw, words",
    [
        (("free_free_bending", 6e10, 7e10, 2), {"duration_s": 1.0}, "no field duration_s"),
        (("free_free_bending", 6e10, 1e13, 2), {}, "youngs_modulus_pa = 1e\\+13: .* at most"),
        (("free_free_bending", 7e10, 6e10, 2), {}, "to: must not be below"),
    ],
)
def test_its_bad_specs_are_refused_in_one_line(kind, args, kw, words):
    with pytest.raises(ValueError, match=words) as e:
        run_study(shaft(), study_spec(*args, **kw))
    assert "\n" not in str(e.value)


@pytest.mark.parametrize(
    "kind_name, argv",
    [
        ("campbell", ["campbell", "--points", "3", "--modes", "2", "--json"]),
        ("runup", ["runup", "--from-rpm", "3000", "--to-rpm", "3300", "--alpha", "300", "--json"]),
        ("frc", ["frc", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "99:101:2", "--json"]),
        (
            "bifurcation",
            ["bifurcation", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "112"]
            + ["--duration", "0.2", "--workers", "1", "--no-progress", "--json"],
        ),
    ],
)
def test_the_cli_runs_its_studies_through_the_engine(kind_name, argv, monkeypatch, capsys):
    """Each study command's printed result is the engine's: the kind's generator ran, and the JSON is its
    result (a command with its own path would print without running it)."""
    from rotor_core.cli import main

    ran = []
    original = type(KINDS[kind_name]).run

    def counted(self, p, spec, ctx):
        ran.append(spec.kind)
        yield from original(self, p, spec, ctx)

    monkeypatch.setattr(type(KINDS[kind_name]), "run", counted)
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert ran == [kind_name] and out["kind"] == kind_name and out["spec"]["kind"] == kind_name
