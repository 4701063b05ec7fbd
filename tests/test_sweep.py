"""Sweeps: grid building, failures recorded, local processes and a Dask cluster giving identical numbers."""

import numpy as np
import pytest

from rotor_core.sweep import SweepResult, build_cases, parse_values, run_case, run_sweep

GRID = {"base_frequency_hz": [10.0, 224.0], "base_amplitude_m": [1e-4, 2e-4]}
FIXED = {"ring_model": "viscous", "speed_rpm": 4200.0}


def test_parse_values():
    assert parse_values("10:300:30")[:2] == [10.0, 20.0] and len(parse_values("10:300:30")) == 30
    assert parse_values("2e-4,4e-4") == [2e-4, 4e-4]
    assert parse_values("viscous,skew") == ["viscous", "skew"]
    with pytest.raises(ValueError, match="--f-base"):
        parse_values("1:2:x", "--f-base")


def test_cases_include_fixed_foundation_references():
    cases = build_cases(GRID, FIXED)
    refs = [c for c in cases if c["is_reference"]]
    assert len(cases) == 5 and len(refs) == 1
    assert refs[0]["overrides"] == {"ring_model": "viscous", "speed_rpm": 4200.0, "base_amplitude_m": 0.0}


def test_failed_case_is_recorded_not_raised():
    row = run_case(
        dict(index=0, preset="paper", overrides={"n_elements": 3, "unbalance_node": 50}, duration_s=0.1, discard_s=0.0)
    )
    assert row["status"] == "failed" and "unbalance_node" in row["error"]


def test_local_sweep_table_amplitude_linear_in_A(tmp_path):
    """Paper Fig. 14 (passive ring): the amplitude ratio grows linearly with A. Far below the isolation mode
    (10 Hz) it is linear to 1%; above it (224 Hz) the bearing clearance makes the slope change with A by up
    to ~10% (the model is nonlinear there; the report shows it)."""
    res = run_sweep(GRID, fixed=FIXED, duration_s=0.5, workers=2)
    assert set(res.columns["status"]) == {"ok"}
    axes, ratio = res.grid("amplitude_ratio_y")
    assert list(axes["base_amplitude_m"]) == [1e-4, 2e-4] and list(axes["base_frequency_hz"]) == [10.0, 224.0]
    assert ratio[0, 1] / ratio[0, 0] == pytest.approx(2.0, rel=0.01)
    assert ratio[1, 1] / ratio[1, 0] == pytest.approx(2.0, rel=0.15)
    assert np.all(ratio[0] > 5 * ratio[1])  # the ring isolates: far less motion above resonance
    axes, trans = res.grid("transmissibility_y")
    assert trans[0, 0] == pytest.approx(1.0, abs=0.05)
    path = tmp_path / "sweep.npz"
    res.save(path)
    back = SweepResult.load(path)
    assert back.param_names == res.param_names
    np.testing.assert_array_equal(back.columns["pp_y_m"], res.columns["pp_y_m"])
    assert (tmp_path / "sweep.csv").read_text().startswith("base_amplitude_m,")


def test_dask_cluster_gives_identical_results():
    distributed = pytest.importorskip("distributed")
    grid = {"base_frequency_hz": [40.0, 100.0]}
    fixed = dict(FIXED, base_amplitude_m=2e-4)
    local = run_sweep(grid, fixed=fixed, duration_s=0.3, workers=1)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address=None, processes=True
    ) as cluster:
        remote = run_sweep(grid, fixed=fixed, duration_s=0.3, scheduler=cluster.scheduler_address)
    assert remote.meta["backend"].startswith("dask")
    for col in ("pp_x_m", "pp_y_m", "amplitude_ratio_y", "n_steps"):
        np.testing.assert_array_equal(remote.columns[col], local.columns[col])


def test_csv_round_trips_messages_with_quotes_and_commas(tmp_path):
    import csv

    res = SweepResult(
        ["base_frequency_hz"],
        {
            "base_frequency_hz": np.array([10.0, 20.0]),
            "is_reference": np.array([False, False]),
            "status": np.array(["ok", "failed"]),
            "error": np.array(["", 'ValueError: "x", then y,\nline two']),
            "pp_y_m": np.array([1e-6, np.nan]),
        },
    )
    path = tmp_path / "t.csv"
    res.to_csv(path)
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert rows[1]["error"] == 'ValueError: "x", then y,\nline two'
    assert float(rows[0]["pp_y_m"]) == 1e-6 and rows[1]["status"] == "failed"


def test_ratio_and_transmissibility_are_on_the_shaken_axis():
    """Base motion along x (passive ring, 100 Hz, 0.2 mm): the leading transmissibility and amplitude ratio are
    the x motion's (the shaken axis), which is far larger than the y response the table's *_y columns keep; the
    paper's ratio divides by the fixed-foundation case's own x p-p."""
    grid = {"base_amplitude_m": [2e-4]}
    res = run_sweep(grid, fixed=dict(FIXED, base_direction="x", base_frequency_hz=100.0), duration_s=0.3, workers=1)
    cols = res.columns
    i = int(np.flatnonzero(~cols["is_reference"])[0])
    r = int(np.flatnonzero(cols["is_reference"])[0])
    assert cols["shaken_axis"][i] == "x" and cols["pp_x_m"][i] > 3 * cols["pp_y_m"][i]
    assert cols["transmissibility"][i] > 3 * cols["transmissibility_y"][i]
    assert cols["transmissibility"][i] == pytest.approx(cols["pp_x_m"][i] / 4e-4)
    assert cols["amplitude_ratio"][i] == pytest.approx(cols["pp_x_m"][i] / cols["pp_x_m"][r])
