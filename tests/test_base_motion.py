"""Foundation motion of any kind (issue 20): tones, records, random motion from a PSD, shocks, and what the
rotor does in them. Each test states the model and the assumptions it sets."""

from pathlib import Path

import numpy as np
import pytest

from rotor_core.assembly import build_system
from rotor_core.base_motion import (
    G_M_S2,
    BaseMotion,
    MotionError,
    PsdTable,
    SampledMotion,
    parse_tones,
    random_motion,
    read_psd,
    read_record,
    shock_motion,
    shock_response_spectrum,
    tones_motion,
)
from rotor_core.environment import record_names, run_environment, summarise
from rotor_core.frequency.base_transfer import predicted_random_response
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from rotor_core.simulate import Simulation

LINEAR_MODEL = Path(__file__).parent / "data" / "models" / "linear_on_supports.toml"


def _paper(**kw) -> RotorParams:
    # the paper's machine with the passive (hysteretic) ring at 4200 rpm, Rayleigh 1 %/1 %, 10 nm imperfection
    return RotorParams.preset("passive", rayleigh_xi1=0.01, rayleigh_xi2=0.01, imperfection_m=1e-8, **kw)


def _sampled(dt, n, x_fn, v_fn, periodic=False):
    t = np.arange(n) * dt
    x = np.zeros((n, 2))
    v = np.zeros((n, 2))
    x[:, 1], v[:, 1] = x_fn(t), v_fn(t)
    return BaseMotion("record", (), SampledMotion(dt, x, v, np.zeros((n, 2)), periodic))


def test_one_tone_is_the_sine_run_bit_for_bit():
    sine = Simulation(_paper(base_amplitude_m=2e-4, base_frequency_hz=100.0))
    tone = Simulation(_paper(), base_motion=tones_motion(parse_tones("100:2e-4")))
    assert tone.dt == sine.dt
    a, b = sine.advance(3000).values, tone.advance(3000).values
    assert np.array_equal(a, b)


def test_sampled_motion_and_a_phased_tone_agree_with_each_other():
    """The kernel's sampled path (exact samples of A sin(w t + phase)) and its tone path with that phase: two
    codings of one forcing, held to round-off; a sign or quadrature slip in either shows at 1e-5."""
    p = _paper()
    w, A, ph = 2 * np.pi * 130.0, 1.5e-4, 60.0
    tone = Simulation(p, base_motion=tones_motion(parse_tones(f"130:{A}:{ph}")))
    m = _sampled(
        tone.dt, 4000, lambda t: A * np.sin(w * t + np.deg2rad(ph)), lambda t: A * w * np.cos(w * t + np.deg2rad(ph))
    )
    sampled = Simulation(p, base_motion=m)
    a, b = tone.advance(3000).values, sampled.advance(3000).values
    assert np.max(np.abs(a - b)) < 1e-9 * np.max(np.abs(a))
    # and the phase matters: 0 degrees differs at the percent level
    zero = Simulation(p, base_motion=tones_motion(parse_tones(f"130:{A}:0"))).advance(3000).values
    assert np.max(np.abs(zero - a)) > 1e-2 * np.ptp(a)


def test_a_record_runs_to_its_end_and_no_further():
    p = _paper()
    dt = Simulation(p).dt
    m = _sampled(dt, 500, lambda t: 0 * t, lambda t: 0 * t)
    sim = Simulation(p, base_motion=m)
    sim.advance(400)
    with pytest.raises(MotionError, match="lasts"):
        sim.advance(200)


def _write_sine_record(path, f_hz, amp_m, fs_hz, cycles, unit="g"):
    t = np.arange(int(round(cycles / f_hz * fs_hz)) + 1) / fs_hz
    a = -amp_m * (2 * np.pi * f_hz) ** 2 * np.sin(2 * np.pi * f_hz * t)
    a = a / G_M_S2 if unit == "g" else a
    np.savetxt(path, np.column_stack([t, a]), delimiter=",", header=f"time_s,accel_y_{unit}", comments="")


def test_a_recorded_sine_gives_the_sine_run(tmp_path):
    """A record of the sine's acceleration (in g, 10 kHz, whole periods), resampled to the step, integrated and
    drift-corrected, gives the sine run's response to 0.05 % of its peak-to-peak (the record's spline and
    trapezoid errors and the drift correction's fit: measured 0.002 %)."""
    f, A = 100.0, 2e-4
    _write_sine_record(tmp_path / "sine.csv", f, A, 10_000.0, 40)
    sine = Simulation(_paper(base_amplitude_m=A, base_frequency_hz=f))
    rec = read_record(tmp_path / "sine.csv", sine.dt)
    t = np.arange(rec.sampled.displacement.shape[0]) * sine.dt
    assert np.max(np.abs(rec.sampled.displacement[:, 1] - A * np.sin(2 * np.pi * f * t))) < 5e-4 * A
    run = Simulation(_paper(), base_motion=rec)
    n = int(0.3 / sine.dt)
    a, b = sine.advance(n).values, run.advance(n).values
    assert np.max(np.abs(a - b)) < 5e-4 * np.ptp(a[:, 1])
    # a unit slip (m/s^2 read as g) would be 9.8x: the record's own unit is what is used
    _write_sine_record(tmp_path / "sine_si.csv", f, A, 10_000.0, 40, unit="m_s2")
    si = read_record(tmp_path / "sine_si.csv", sine.dt)
    assert np.allclose(si.sampled.displacement, rec.sampled.displacement, atol=1e-3 * A)


@pytest.mark.parametrize(
    "text, message",
    [
        ("time_s,accel_y_g\n0,0\n0.001,0\n0.001,1\n" + "".join(f"{0.002 + k * 1e-3},0\n" for k in range(30)), "line 4"),
        (
            "time_s,accel_y_g\n"
            + "".join(f"{k * 1e-3},0\n" for k in range(10))
            + "".join(f"{0.1 + k * 1e-3},0\n" for k in range(20)),
            "gap",
        ),
        ("time_s,accel_y_g\n" + "".join(f"{k * 1e-3},{'nan' if k == 7 else 0}\n" for k in range(30)), "line 9"),
        ("time_s,accel_y_ft_s2\n" + "".join(f"{k * 1e-3},0\n" for k in range(30)), "unit m_s2 or g"),
        ("time_s,accel_y_g\n" + "".join(f"{k * 1e-3},0\n" for k in range(5)), "at least 20"),
        ("t,accel_y_g\n" + "".join(f"{k * 1e-3},0\n" for k in range(30)), "time_s"),
    ],
    ids=["time-back", "gap", "nan", "unit", "short", "no-time"],
)
def test_bad_records_are_refused_naming_the_row(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(MotionError, match=message):
        read_record(path, 1e-5)


def test_psd_table_interpolates_log_log_and_refuses_bad_rows(tmp_path):
    path = tmp_path / "psd.csv"
    path.write_text("frequency_hz,psd_g2_hz\n10,0.001\n100,0.1\n")
    table = read_psd(path)
    # log-log: half way in log f is half way in log G; in m/s^2 units
    assert table(np.array([np.sqrt(1000.0)]))[0] == pytest.approx(0.01 * G_M_S2**2, rel=1e-12)
    assert table(np.array([5.0, 200.0])).tolist() == [0.0, 0.0]
    # closed form of a power law G = G1 (f/f1)^2 from 10 to 100 Hz: G1 f1 ((f2/f1)^3 - 1) / 3
    assert table.rms_m_s2() ** 2 == pytest.approx(0.001 * G_M_S2**2 * 10 * (1000 - 1) / 3, rel=1e-12)
    path.write_text("frequency_hz,psd_g2_hz\n10,0.001\n5,0.1\n")
    with pytest.raises(MotionError, match="line 3"):
        read_psd(path)
    path.write_text("frequency_hz,psd_g2_hz\n10,0.001\n20,0\n")
    with pytest.raises(MotionError, match="positive"):
        read_psd(path)


def test_random_motion_realises_its_table():
    """The synthesised acceleration's Welch PSD (scipy) against the table: the integral within 3 %, the mean
    line ratio within 3/sqrt(averages); its displacement and velocity are its integrals (finite differences of
    the displacement give the velocity to the step's second order)."""
    from rotor_core.analysis import environment as env

    table = PsdTable(np.array([20.0, 80.0, 400.0]), np.array([0.002, 0.02, 0.02]) * G_M_S2**2)
    dt = 2e-5
    m = random_motion(table, 8.0, dt, seed=7)
    a = m.sampled.acceleration[:, 1]
    plan = env.welch_plan(len(a), dt)
    f, p = env.psd(a, plan)
    r = env.band_ratio(f, p, table, 25.0, 390.0)
    assert r["integral_ratio"] == pytest.approx(1.0, abs=0.03)
    assert r["mean_ratio"] == pytest.approx(1.0, abs=3 / np.sqrt(plan.averages))
    assert env.rms(a) == pytest.approx(table.rms_m_s2(), rel=0.01)
    assert np.all(m.sampled.acceleration[:, 0] == 0.0)
    x, v = m.sampled.displacement[:, 1], m.sampled.velocity[:, 1]
    dv = (np.roll(x, -1) - np.roll(x, 1)) / (2 * dt)
    assert np.max(np.abs(dv - v)) < 2e-3 * np.max(np.abs(v))
    # seeds: the same seed the same motion, another seed another
    assert np.array_equal(random_motion(table, 8.0, dt, seed=7).sampled.acceleration, m.sampled.acceleration)
    assert not np.allclose(random_motion(table, 8.0, dt, seed=8).sampled.acceleration, m.sampled.acceleration)


def test_linear_random_response_matches_the_frequency_domain_prediction():
    """On a machine with no nonlinear link (linear bearings in viscous rings on supports, Rayleigh 2 % at 20 and
    400 Hz: tests/data/models/linear_on_supports.toml), the midspan's RMS under random foundation motion agrees
    with the transfer function's prediction within 1.5/sqrt(B_e T) (three standard deviations of an RMS
    estimated from a record of T seconds of a response of statistical bandwidth B_e), and with the discretised
    line sum closer still. Catches a wrong support gain, PSD scaling (one- vs two-sided) or units."""
    p = RotorParams(imperfection_m=0.0)
    bind_model(p, str(LINEAR_MODEL))
    system = build_system(p)
    table = PsdTable(np.array([10.0, 400.0]), np.array([0.01, 0.01]) * G_M_S2**2)
    probe = Simulation(p, record="node", system=system)
    dt = min(probe.dt, 1 / (p.steps_per_period * 400.0))
    T = 4.0
    m = random_motion(table, T, dt, seed=3)
    sim = Simulation(p, record=record_names(system, p.middle_node), system=system, base_motion=m)
    run = run_environment(sim, T, 1.0)
    out = summarise(run, sim, table)
    node = system.dofs.indices([system.dofs.shaft_name(p.middle_node, "y")])
    pred = predicted_random_response(system, table, (10.0, 400.0), node, axis=1)
    rms_pred, be = float(pred["rms_m"][0]), float(pred["bandwidth_hz"][0])
    measured = out["rms_y_m"]
    assert measured == pytest.approx(rms_pred, rel=1.5 / np.sqrt(be * T))
    # the record's own lines (df = 1/T, amplitudes sqrt(2 G df)) give its periodic steady state's variance:
    # what is left is Newmark's period error and the lead-in's remnant (measured 0.1 %)
    lines = predicted_random_response(system, table, (10.0, 400.0), node, axis=1, line_spacing_hz=1 / T)
    assert measured == pytest.approx(float(lines["rms_m"][0]), rel=0.01)
    rel = predicted_random_response(system, table, (10.0, 400.0), node, axis=1, relative=True)
    assert out["rms_y_relative_to_base_m"] == pytest.approx(float(rel["rms_m"][0]), rel=1.5 / np.sqrt(be * T))
    # the unshaken axis moves through the gyroscopic coupling at 4200 rpm (40 % of y here), as predicted
    nx = system.dofs.indices([system.dofs.shaft_name(p.middle_node, "x")])
    px = predicted_random_response(system, table, (10.0, 400.0), nx, axis=1)
    bx = float(px["bandwidth_hz"][0])
    assert out["rms_x_m"] == pytest.approx(float(px["rms_m"][0]), rel=1.5 / np.sqrt(bx * T))
    assert out["rms_x_m"] > 0.1 * measured


def test_shock_pulses_have_their_closed_form_velocity_change_and_srs():
    A, T, dt = 200.0, 0.011, 1e-5
    half = shock_motion("half-sine", A, T, 0.1, dt)
    hav = shock_motion("haversine", A, T, 0.1, dt)
    assert half.facts["velocity_change_m_s"] == pytest.approx(2 * A * T / np.pi, rel=1e-12)
    assert hav.facts["velocity_change_m_s"] == pytest.approx(A * T / 2, rel=1e-12)
    # the displacement's slope is the velocity (closed forms consistent)
    x, v = half.sampled.displacement[:, 1], half.sampled.velocity[:, 1]
    assert np.max(np.abs(np.gradient(x, dt)[1:-1] - v[1:-1])) < 1e-3 * v.max()
    # SRS: a stiff oscillator follows the input (its peak), a soft one barely moves; the half-sine's
    # undamped primary-spectrum peak is about 1.77 A near f T = 0.8 (Harris' Shock and Vibration Handbook)
    srs = shock_response_spectrum(half.sampled.acceleration[:, 1], dt, np.array([1.0, 0.8 / T, 2000.0]), damping=0.0)
    assert srs[2] == pytest.approx(A, rel=0.05)
    assert srs[1] == pytest.approx(1.77 * A, rel=0.03)
    assert srs[0] < 0.2 * A
    with pytest.raises(MotionError, match="shape"):
        shock_motion("square", A, T, 0.1, dt)


def test_bearing_contact_in_a_quiet_and_a_violent_environment():
    """Gravity keeps the paper's bearings loaded under a 1 nm tone (clearance open 0 %, peak ball load the
    static one to within the ball-pass variation); a 30 g half-sine shock upwards lifts the shaft off its balls."""
    p = _paper()
    system = build_system(p)
    quiet = Simulation(
        p, record=record_names(system, p.middle_node), system=system, base_motion=tones_motion(parse_tones("100:1e-9"))
    )
    out = summarise(run_environment(quiet, 0.1, 0.05), quiet, None)
    from rotor_core.statics import static_report

    static_peak = max(max(b) for b in static_report(system, quiet.static)["ball_loads_n"])
    for b in out["bearings"]:
        assert b["clearance_open_fraction"] == 0.0 and not b["lost_contact"]
        assert static_peak * 0.9 < b["peak_ball_load_n"] < static_peak * 1.2
    dt = quiet.dt
    shock = shock_motion("half-sine", 30 * G_M_S2, 0.005, 0.06, dt)
    violent = Simulation(p, record=record_names(system, p.middle_node), system=system, base_motion=shock)
    out = summarise(run_environment(violent, 0.05, 0.0), violent, None)
    assert out["shock"]["any_bearing_lost_contact"]
    assert all(b["clearance_open_fraction"] > 0 for b in out["bearings"])


def test_simulate_sine_on_random_from_the_command_line(tmp_path, capsys):
    """`simulate --base-psd --base-tones` on the paper's machine with the passive ring: the JSON states the
    motion (seed, method, table), the spectra's resolution and averages, and each bearing's contact; the
    realised PSD matches its table; --spectra keeps the arrays."""
    import json

    from rotor_core.cli import main

    psd = tmp_path / "psd.csv"
    psd.write_text("frequency_hz,psd_g2_hz\n10,0.002\n40,0.02\n300,0.02\n500,0.004\n")
    spectra = tmp_path / "spectra.json"
    args = ["simulate", "--preset", "passive", "--base-psd", str(psd), "--base-tones", "21.6:2.6e-4", "--seed", "4"]
    assert main([*args, "--duration", "1", "--discard", "0.3", "--json", "--spectra", str(spectra)]) == 0
    d = json.loads(capsys.readouterr().out)
    m = d["base_motion"]
    assert m["kind"] == "random" and m["seed"] == 4 and m["method"].startswith("spectral representation")
    assert m["tones"][0]["frequency_hz"] == 21.6 and m["psd_unit"] == "g^2/Hz"
    assert d["spectra"]["averages"] >= 10 and d["spectra"]["resolution_hz"] > 0
    assert d["input"]["y"]["realised_vs_table"]["integral_ratio"] == pytest.approx(1.0, abs=0.05)
    assert {b["station"] for b in d["bearings"]} == {"left", "right"}
    assert all(0.0 <= b["clearance_open_fraction"] <= 1.0 and b["peak_ball_load_n"] > 0 for b in d["bearings"])
    assert "midspan" not in d  # its PSD arrays only in --spectra's file
    kept = json.loads(spectra.read_text())
    assert len(kept["midspan"]["y"]["psd_m2_hz"]["value"]) > 10


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--base-tones", "100:2e-4", "--amplitude", "1e-4", "--f-base", "50"], "one or the other"),
        (["--base-tones", "100"], "f_hz:amplitude_m"),
        (["--base-tones", "100:1"], "amplitude must be in"),
        (["--base-motion", "/nonexistent.csv"], "no such file"),
        (["--base-shock", "half-sine:20"], "SHAPE:PEAK_G:MS"),
        (["--base-shock", "square:20:11"], "shape must be"),
        (["--base-shock", "half-sine:20:11", "--base-tones", "100:1e-5"], "random motion only"),
    ],
    ids=["sine-and-tones", "tone-text", "tone-amplitude", "record-missing", "shock-text", "shock-shape", "shock-tones"],
)
def test_bad_environment_flags_are_refused_before_work(extra, message, capsys):
    from rotor_core.cli import main

    assert main(["simulate", *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_a_sweep_in_an_environment_gives_each_case_the_simulate_run(tmp_path, capsys):
    """`sweep --base-psd`: each case runs in the same realisation (the seed's) with the stated lead-in, so its
    row holds the numbers `simulate` prints for that case; a bad table or a sine beside the motion is refused
    before any case runs."""
    import json

    from rotor_core.cli import main

    psd = tmp_path / "psd.csv"
    psd.write_text("frequency_hz,psd_g2_hz\n10,0.002\n40,0.02\n300,0.02\n500,0.004\n")
    motion = ["--base-psd", str(psd), "--seed", "3", "--duration", "0.5", "--discard", "0.2"]
    assert main(["sweep", "--preset", "passive", "--speed-rpm", "3000,4200", *motion, "--json", "--workers", "1"]) == 0
    rows = {r["speed_rpm"]: r for r in json.loads(capsys.readouterr().out)}
    assert set(rows) == {3000.0, 4200.0} and not any(r["is_reference"] for r in rows.values())
    assert main(["simulate", "--preset", "passive", "--speed-rpm", "4200", *motion, "--json"]) == 0
    one = json.loads(capsys.readouterr().out)
    row = rows[4200.0]
    assert row["rms_y_relative_to_base_m"] == pytest.approx(one["rms_y_relative_to_base_m"], rel=1e-12)
    opened = max(b["clearance_open_fraction"] for b in one["bearings"])
    assert row["clearance_open_max"] == pytest.approx(opened, rel=1e-12)
    assert row["peak_ball_load_max_n"] == pytest.approx(max(b["peak_ball_load_n"] for b in one["bearings"]), rel=1e-12)
    psd.write_text("frequency_hz,psd_g2_hz\n10,0.002\n5,0.02\n")
    assert main(["sweep", "--speed-rpm", "3000,4200", *motion]) == 2
    assert "line 3" in capsys.readouterr().err
    assert main(["sweep", "--f-base", "50,60", "--base-tones", "100:1e-5"]) == 2
    assert "no --amplitude or --f-base" in capsys.readouterr().err


@pytest.mark.parametrize("ring", ["hysteretic", "viscous"])
def test_the_pages_default_shock_runs_to_the_end_with_its_pulse_after_the_lead_in(ring):
    """The environment view's defaults: a 20 g, 11 ms half-sine after a 0.5 s lead-in, 2 s analysed, on the
    paper's machine with a passive ring. The foundation moves on at 1.37 m/s, 3.4 m by the end: before, the
    numerical guard (1 m on any DOF) stopped the run at 0.73 s and it was reported as a divergence with a
    growth rate. The run ends OK; the pulse starts where the lead-in ends, so the analysed record holds the
    response (before, at t = 0 inside the discarded lead-in) and the text says when it came. Catches: the guard
    back on absolute displacement, the pulse at t = 0."""
    from rotor_core.environment import summary_text
    from rotor_core.studies.engine import run_to_end, study_spec

    p = RotorParams.preset("passive" if ring == "hysteretic" else "viscous")
    spec = study_spec("environment", duration_s=2.0, max_discard_s=0.5, motion={"shock": "half-sine:20:11"})
    result = run_to_end(p, spec)
    meta = result["meta"]
    assert not meta["diverged"]
    assert meta["base_motion"]["start_s"] == 0.5
    assert "from t = 0.5 s" in summary_text(meta)
    # a 1.37 m/s step on the rings' isolation mode: the midspan's relative peak is a millimetre, not the
    # micrometres of a tail
    assert meta["peak_y_relative_to_base_m"] > 5e-4


def test_a_station_named_for_its_bearing_is_printed_once():
    """Issue 38 item 7: "fan-side bearing", not "bearing fan-side bearing"; a station named otherwise keeps the
    word in front ("bearing left")."""
    from rotor_core.environment import environment_rows

    side = {"rms_m": 1e-6, "peak_m": 2e-6}
    summary = dict(
        diverged=False,
        node=3,
        bearings=[dict(station="fan-side bearing", x=side, y=side), dict(station="left", x=side, y=side)],
        rms_x_relative_to_base_m=1e-6,
        rms_y_relative_to_base_m=1e-6,
        peak_x_relative_to_base_m=2e-6,
        peak_y_relative_to_base_m=2e-6,
    )
    assert [r["where"] for r in environment_rows(summary)] == ["fan-side bearing", "bearing left", "node 3"]
