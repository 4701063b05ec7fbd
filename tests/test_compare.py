"""A/B comparison (issue 38 item 3) and every study view's shell command (item 5): ``--compare`` on the command
line against two separate runs, linearity through B - A, the model entries that differ, the overlay that keeps
A's data, and ``rotor-core study KIND`` reproducing a study's rows to the last bit from the line the page shows."""

import contextlib
import io
import json
import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest
from rotors import disk_on_shaft

from rotor_core import RotorParams
from rotor_core.analysis.compare import measure_rows, table_difference
from rotor_core.cli.main import main
from rotor_core.model.diff import configuration_differences, model_differences
from rotor_core.model.files import load_model
from rotor_core.model.resolve import bind_model
from rotor_core.studies import run_to_end, study_spec
from rotor_core.studies.snippet import result_line

ROOT = Path(__file__).resolve().parents[1]
BLOWER = ROOT / "docs" / "examples" / "blower.toml"


def cli_json(argv: list[str]) -> tuple[int, dict]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([*argv, "--json"])
    assert code in (0, 3, 4), err.getvalue()
    return code, json.loads(out.getvalue())


def computed(rows: list) -> str:
    """A study's rows without their wall times (all that two runs of it may differ in), as JSON."""
    return json.dumps([{k: v for k, v in r.items() if not k.endswith("wall_s")} for r in rows], default=float)


LINEAR = disk_on_shaft(
    bearing="rigid = {}\nsupport = { mass_kg = 0.5, stiffness_n_m = [4e6, 4e6], damping_ns_m = [300, 300] }",
    tail='[damping]\nkind = "rayleigh_ratios"\nxi = [0.02, 0.02]\nat_hz = [10.0, 40.0]\n',
)
LINEAR_RUN = ["--speed-rpm", "600", "--dt", "2e-4", "--set", "imperfection_m=0", "--discard", "0.3"]
LINEAR_RUN += ["--duration", "0.4", "--node", "3", "--f-base", "17", "--direction", "y"]


def test_simulate_compare_is_two_runs_and_b_minus_a_is_linear(tmp_path):
    """``simulate --compare-set`` gives A and B as two separate ``simulate`` runs give them (to the last bit),
    and on a linear rotor doubling the base amplitude in B doubles every motion measure: B - A equals A (to
    1e-9 of it). Catches B built from other flags than A's, a difference taken the wrong way round, and measures
    paired with the wrong keys."""
    model = tmp_path / "linear.toml"
    model.write_text(LINEAR)
    run = ["simulate", "--model", str(model), *LINEAR_RUN]
    _, a = cli_json([*run, "--amplitude", "1e-4"])
    _, b = cli_json([*run, "--amplitude", "2e-4"])
    _, both = cli_json([*run, "--amplitude", "1e-4", "--compare-set", "base_amplitude_m=2e-4"])
    for key in ("pp_x_m", "pp_y_m", "rms_y_relative_to_base_m", "peak_y_relative_to_base_m"):
        assert both["a"][key] == a[key] and both["b"][key] == b[key], key
    assert [d["name"] for d in both["differences"]] == ["base_amplitude_m"]
    rows = {m["name"]: m for m in both["measures"]}
    for key in ("pp_y_m", "pp_y_relative_to_base_m", "rms_y_m", "peak_y_relative_to_base_m"):
        m = rows[key]
        assert m["a"] > 1e-7, key
        assert m["difference"] == pytest.approx(m["a"], rel=1e-9), key
        assert m["change"] == pytest.approx(1.0, rel=1e-9), key


def test_the_page_study_line_gives_the_same_rows_from_the_shell(tmp_path, monkeypatch):
    """The command a study view shows (``result_line``) reruns the study from the shell with the same rows to
    the last bit, on the paper's machine with knobs changed and on a model file named by its name alone (run
    beside it); and ``--compare-set`` there gives both studies and B - A as the two separate studies."""
    p = RotorParams.preset("passive", loss_factor=0.21, speed_rpm=3100.0, base_amplitude_m=1.5e-4)
    spec = study_spec("campbell", start=0.0, stop=9000.0, n=4, n_modes=5)
    page = run_to_end(p, spec)
    line = result_line(page)
    assert line.startswith("rotor-core study campbell ") and "--field n_modes=5" in line
    _, shell = cli_json(shlex.split(line)[1:])
    assert computed(shell["rows"]) == computed(json.loads(json.dumps(page["rows"], default=float)))

    shutil.copy(BLOWER, tmp_path / "blower.toml")
    q = bind_model(RotorParams.preset("passive"), str(tmp_path / "blower.toml"))
    q.speed_rpm = 3300.0
    spec = study_spec("response", start=40.0, stop=50.0, n=2, duration_s=0.1, max_discard_s=0.3, harmonic_balance=False)
    page = run_to_end(q, spec)
    line = result_line(page)
    assert "--model blower.toml" in line and str(tmp_path) not in line
    monkeypatch.chdir(tmp_path)
    _, shell = cli_json(shlex.split(line)[1:])
    for mine, theirs in zip(page["rows"], shell["rows"], strict=True):
        for key in ("value", "pp_y_m", "pp_x_m"):
            assert theirs[key] == mine[key], key

    words = shlex.split(result_line(run_to_end(q, spec)))[1:]
    _, b = cli_json([*words, "--speed-rpm", "3600"])
    _, both = cli_json([*words, "--compare-set", "speed_rpm=3600"])
    assert computed(both["b"]["rows"]) == computed(b["rows"])
    assert [d["name"] for d in both["differences"]] == ["speed_rpm"]
    cols = both["difference_columns"]
    assert not any("wall_s" in c for c in cols)  # how long a point took is not a result to subtract
    j = cols.index("pp_y_m: B - A")
    for row, ra, rb in zip(both["difference_rows"], both["a"]["rows"], b["rows"], strict=True):
        assert row[0] == ra["value"] and ra["pp_y_m"] != rb["pp_y_m"]
        assert row[j] == rb["pp_y_m"] - ra["pp_y_m"]


def test_model_differences_name_the_entry_that_changed(tmp_path):
    """Two model files that differ in one bearing's ring stiffness list exactly that entry, by the bearing's
    name; the same machine from two paths lists nothing (where it was read from is not the machine)."""
    text = BLOWER.read_text()
    assert text.count("stiffness_n_m = 4e6") == 2  # both rings; B changes the first bearing's
    (tmp_path / "a.toml").write_text(text)
    (tmp_path / "b.toml").write_text(text.replace("stiffness_n_m = 4e6", "stiffness_n_m = 5e6", 1))
    (tmp_path / "again").mkdir()
    (tmp_path / "again" / "a.toml").write_text(text)
    a, b = load_model(tmp_path / "a.toml"), load_model(tmp_path / "b.toml")
    changed = model_differences(a, b)
    assert len(changed) == 1 and changed[0]["a"] == 4e6 and changed[0]["b"] == 5e6
    ring = next(x for x in a.bearings if x.ring is not None)
    assert changed[0]["name"] == f"bearings[{ring.name}].ring.stiffness_n_m"
    assert model_differences(a, load_model(tmp_path / "again" / "a.toml")) == []
    p = RotorParams.preset("paper")
    va = bind_model(RotorParams.preset("paper"), str(tmp_path / "a.toml")).values()
    vb = bind_model(p, str(tmp_path / "b.toml")).values()
    names = [d["name"] for d in configuration_differences(va, vb)]
    assert names == ["model", f"model: bearings[{ring.name}].ring.stiffness_n_m"]


def test_b_minus_a_pairs_values_not_positions():
    """A study table's difference is taken at the swept values both have, whatever their order or number."""
    cols = ["f_hz", "pp_um", "verdict"]
    a = [[10.0, 1.0, "stable"], [20.0, 4.0, "stable"], [30.0, 9.0, "stable"]]
    b = [[30.0, 8.0, "stable"], [10.0, 3.0, "unstable"], [40.0, 1.0, "stable"]]
    dcols, rows = table_difference(cols, a, b)
    assert dcols == ["f_hz", "pp_um: B - A"]
    assert rows == [[10.0, 2.0], [30.0, -1.0]]
    assert measure_rows({"x": 2.0, "s": "a"}, {"x": 5.0, "s": "b"}) == [
        dict(name="x", a=2.0, b=5.0, difference=3.0, change=1.5)
    ]


def test_an_overlay_keeps_a_and_draws_it_beneath_b():
    """A pinned figure's glyphs drawn on another figure hold A's data as it was (a copy, not the same source),
    grey and first (beneath B's), with a legend entry; pinning a figure onto itself twice does not copy its own
    earlier copy."""
    from bokeh.models import ColumnDataSource
    from bokeh.plotting import figure

    from rotor_core.report.compare import PINNED_COLOR, overlay, overlay_blocks

    src = ColumnDataSource(dict(x=[0.0, 1.0], y=[1.0, 2.0]))
    a = figure(title="orbit")
    a.line("x", "y", source=src, color="red", legend_label="y")
    b = figure(title="orbit")
    b.line("x", "y", source=ColumnDataSource(dict(x=[0.0], y=[0.0])), color="blue", legend_label="y")
    assert overlay_blocks([b], [a], "A: run 1") == 1
    pinned = b.renderers[0]
    assert pinned.name == "pinned" and pinned.glyph.line_color == PINNED_COLOR
    src.data = dict(x=[5.0], y=[5.0])  # A's figure moves on: the pinned copy does not
    assert list(pinned.data_source.data["y"]) == [1.0, 2.0]
    assert b.legend[0].items[0].label.value == "A: run 1"
    overlay(b, b, "A")
    assert sum(r.name == "pinned" for r in b.renderers) == 2  # one more: B's own line, not the earlier copy
    assert np.allclose(b.renderers[0].data_source.data["y"], [0.0])


def test_the_docs_list_every_kinds_fields():
    """docs/studies.md's table of each kind's fields (what ``--field`` takes) is every field of every spec."""
    import re
    from dataclasses import fields

    from rotor_core.studies import KINDS, kind_of

    text = (ROOT / "docs" / "studies.md").read_text()
    listed = {
        m.group(1): re.findall(r"`(\w+)`", m.group(2)) for m in re.finditer(r"^\| `([\w-]+)` \| (.*) \|$", text, re.M)
    }
    assert set(listed) == set(KINDS)
    for kind in KINDS:
        assert listed[kind] == [f.name for f in fields(kind_of(kind).spec)], kind
