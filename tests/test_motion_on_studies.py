"""One foundation motion for the run-up, frequency-response, bifurcation and harmonic-balance studies (issue 34
item 2): a motion described as the environment's (tones, random; a shock for a run-up) rides on a study's own
sine, as one BaseMotion whose first tone is that sine; in the harmonic balance each tone is a base frequency of
the lattice. Each test would fail on a motion dropped on its way to the case runner, added with the wrong phase
or axis, or measured from the wrong reference."""

from __future__ import annotations

import numpy as np
import pytest

from rotor_core.base_motion import BaseTone, tones_motion
from rotor_core.cli.main import main
from rotor_core.params import RotorParams
from rotor_core.simulate import Simulation
from rotor_core.studies import run_to_end, study_spec


def passive(**kw) -> RotorParams:
    return RotorParams.preset("passive", **kw)


def test_a_motion_on_the_knobs_sine_is_one_motion_with_the_sine_first_bit_for_bit():
    """Simulation(sine on, motion) is Simulation(sine off, the sine as the motion's first tone, then the
    motion): the knobs' sine and a BaseMotion are one representation (a fold that phase-shifted, reordered or
    dropped the sine would not be bit-identical)."""
    p = passive(base_amplitude_m=2e-4, base_frequency_hz=100.0)
    off = RotorParams(**dict(p.values(), base_amplitude_m=0.0))
    extra = BaseTone(37.0, 1e-4, 30.0, "x")
    a = Simulation(p, base_motion=tones_motion((extra,))).run(duration_s=0.05, discard_s=0.05)
    sine = BaseTone(100.0, 2e-4, 0.0, p.base_direction)
    b = Simulation(off, base_motion=tones_motion((sine, extra))).run(duration_s=0.05, discard_s=0.05)
    assert np.array_equal(a.values, b.values)
    alone = Simulation(p).run(duration_s=0.05, discard_s=0.05)
    assert np.max(np.abs(alone.values - a.values)) > 1e-6  # the extra tone is felt


def test_a_tone_in_phase_with_the_swept_sine_is_the_sine_at_twice_the_amplitude():
    """Two sines of one frequency, phase and axis are one sine of their summed amplitude (exact superposition
    of the foundation's motion, whatever the bearings do): the response at f_base = 100 Hz, A = 0.1 mm with the
    tone 100 Hz 0.1 mm on top is the response at A = 0.2 mm. A tone dropped, put on the other axis or out of
    phase moves the p-p by tens of per cent."""
    p = passive(base_amplitude_m=1e-4, speed_rpm=4200.0)
    common = dict(duration_s=0.3, max_discard_s=1.5, harmonic_balance=False)
    on_top = run_to_end(p, study_spec("response", 100.0, 100.0, 1, motion={"tones": "100:1e-4"}, **common))
    doubled = run_to_end(
        passive(base_amplitude_m=2e-4, speed_rpm=4200.0), study_spec("response", 100.0, 100.0, 1, **common)
    )
    single = run_to_end(p, study_spec("response", 100.0, 100.0, 1, **common))
    r2, r1, r = doubled["rows"][0], single["rows"][0], on_top["rows"][0]
    assert r["status"] == r2["status"] == r1["status"] == "ok"
    assert r["pp_y_m"] == pytest.approx(r2["pp_y_m"], rel=1e-6)
    assert r["pp_x_m"] == pytest.approx(r2["pp_x_m"], rel=1e-6, abs=1e-12)
    assert abs(r2["pp_y_m"] / r1["pp_y_m"] - 1) > 0.2
    assert on_top["meta"]["motion"]["tones"][0]["frequency_hz"] == 100.0  # the result states the motion


def test_the_response_curve_puts_tones_in_its_lattice_and_says_random_motion_is_not_in_it():
    """With tones on top, the frequency response's harmonic-balance curve has a base frequency per tone (f_t1)
    and is drawn; with random motion it is not drawn, and the result says so rather than drawing the sine's
    curve as if it were the answer."""
    p = passive(base_amplitude_m=1e-4)
    common = dict(duration_s=0.2, max_discard_s=0.4, hb_points=2)
    tones = run_to_end(p, study_spec("response", 100.0, 110.0, 1, motion={"tones": "37:1e-5"}, **common))
    assert len(tones["meta"]["harmonic_balance"]) == 2
    assert "f_t1" in tones["meta"]["hb_said"]
    psd = "frequency_hz,psd_g2_hz\n10,0.001\n200,0.001\n"
    rand = run_to_end(p, study_spec("response", 100.0, 110.0, 1, motion={"psd_csv": psd}, **common))
    assert rand["meta"]["harmonic_balance"] == []
    assert "not drawn: random motion" in rand["meta"]["hb_said"]


def _hb_pp_and_time_pp(p, tone):
    from rotor_core.frequency import HarmonicBalance
    from rotor_core.frequency.continuation import solve_from_rest

    hb = HarmonicBalance(p, tones=(tone,))
    sol = solve_from_rest(hb, hb.linear_parts())
    assert sol.converged and hb.names == ["f_base", "f_t1", "f_vc"]
    run = sol.simulation(record="node").run(duration_s=1.0, discard_s=2.0)
    x, y = run.orbit()
    return sol.pp(), (np.ptp(x), np.ptp(y))


@pytest.mark.parametrize(
    "tone",
    [BaseTone(37.3, 5e-5, 0.0, "y"), BaseTone(50.0, 5e-5, 30.0, "y")],
    ids=["incommensurate", "half f_base at 30 degrees"],
)
def test_a_harmonic_balance_with_a_foundation_tone_is_the_time_run_in_the_same_motion(tone):
    """The sine at 100 Hz, 0.2 mm with a foundation tone on top: the harmonic balance (the tone its own base
    frequency) against a settled time run in the same motion, p-p y within 1.5 %. At 37.3 Hz the trajectory
    covers the torus; at 50 Hz it is a closed curve on it, and the p-p is the curve's (the torus's was 619 um
    against the run's 568). A tone's phase turned the wrong way gives 533 um there, a tone dropped 420 um."""
    hb_pp, run_pp = _hb_pp_and_time_pp(passive(base_amplitude_m=2e-4, base_frequency_hz=100.0), tone)
    assert hb_pp[1] == pytest.approx(run_pp[1], rel=0.015)


def test_frc_takes_tones_only():
    p = passive(base_amplitude_m=2e-4)
    with pytest.raises(ValueError, match="takes foundation tones, not random"):
        study_spec("frc", 60.0, 70.0, 2, motion={"psd_csv": "frequency_hz,psd_g2_hz\n10,1e-3\n99,1e-3\n"}).check(p)
    with pytest.raises(ValueError, match="frequencies are f_base, f_rot, f_t1, f_vc"):
        study_spec("frc", 60.0, 70.0, 2, motion={"tones": "37:1e-5"}, orders={"f_t2": 2}).check(p)


def test_an_incommensurate_tone_on_the_sine_turns_a_period_one_orbit_quasi_periodic():
    """At f_base = 112 Hz the passive machine's orbit is period 1 (f_vc = 2 f_base); a foundation tone at 37.3 Hz
    (no small ratio with 112 Hz) on top makes the once-per-base-period section a closed curve: quasi-periodic."""
    p = passive(base_amplitude_m=2e-4)
    alone = run_to_end(p, study_spec("bifurcation", 112.0, 112.0, 1, duration_s=0.5))
    moved = run_to_end(p, study_spec("bifurcation", 112.0, 112.0, 1, duration_s=0.5, motion={"tones": "37.3:1e-4"}))
    assert (alone["rows"][0]["kind"], alone["rows"][0]["period"]) == ("periodic", 1)
    assert moved["rows"][0]["kind"] == "quasi-periodic"


def test_a_run_up_on_a_slow_foundation_tone_is_measured_from_the_foundation():
    """A 4 Hz foundation tone of 1 mm, far below every mode, carries the rotor with it: measured from the
    foundation its envelope stays a small fraction of the tone (an absolute envelope would be about 1 mm); a
    150 Hz tone shows in every late frame's spectrum at 150 Hz whatever the speed (1X moves with it)."""
    p = passive()
    slow = run_to_end(p, study_spec("runup", 0.0, 2000.0, 4, motion={"tones": "4:1e-3"}))
    assert slow["meta"]["relative_to"] == "the foundation"
    assert max(slow["meta"]["envelope"]["amp_y_m"]) < 0.05e-3
    fast = run_to_end(p, study_spec("runup", 0.0, 2000.0, 4, motion={"tones": "150:5e-5"}))
    for row in fast["rows"][1:]:
        f, a = np.array(row["spec_f_hz"]), np.array(row["spec_a_m"])
        assert abs(f[np.argmax(a)] - 150.0) < 12.0, row["speed_rpm"]


def test_a_transient_is_refused_where_a_steady_state_is_measured_and_a_short_record_in_a_run_up(tmp_path):
    p = passive(base_amplitude_m=2e-4)
    for kind in ("response", "bifurcation"):
        with pytest.raises(ValueError, match="transient, not a steady state"):
            study_spec(kind, 100.0, 110.0, 2, motion={"shock": "half-sine:20:11"}).check(p)
    rec = tmp_path / "short.csv"
    t = np.arange(0, 0.2, 1e-4)
    rec.write_text("time_s,accel_y_g\n" + "\n".join(f"{v:.6g},{0.1 * np.sin(60 * v):.6g}" for v in t))
    with pytest.raises(ValueError, match="shorter than"):
        study_spec("runup", 0.0, 3000.0, 3, motion={"record_path": str(rec)}).check(p)


def test_the_commands_take_the_motion_flags_or_refuse_them_in_one_line(capsys, tmp_path):
    out = tmp_path / "b.json"
    args = ["bifurcation", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "112", "--duration", "0.5"]
    assert main([*args, "--base-tones", "37.3:1e-4", "--out", str(out), "--no-progress"]) == 0
    assert "112.00 Hz: quasi-periodic" in capsys.readouterr().out
    assert main([*args, "--base-shock", "half-sine:20:11"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "transient" in err[0]
    ramp = ["runup", "--preset", "passive", "--to-rpm", "1500", "--alpha", "200", "--base-tones", "150:5e-5"]
    assert main([*ramp, "--json"]) == 0
    assert '"relative_to": "the foundation"' in capsys.readouterr().out
    curve = ["frc", "--preset", "passive", "--amplitude", "2e-4", "--f-base", "100:110:2", "--check", "0"]
    assert main([*curve, "--base-tones", "37.3:5e-5", "--stability", "hill", "--harmonics", "f_t1=1"]) == 0
    printed = capsys.readouterr().out
    assert "orders f_base 16, f_t1 1, f_vc 4" in printed and "37.3 Hz" in printed


def test_tones_on_one_fundamental_share_a_dimension_and_match_a_time_run():
    """Foundation tones at 50 and 100 Hz (the second at 40 degrees) with no sine: one lattice dimension at 50 Hz,
    the tones at its harmonics 1 and 2 (a dimension per tone would make the torus's grid 16 times larger and
    its p-p the torus's, not the trajectory's); the p-p matches a time run in the same motion within 1.5 %.
    A second tone put at harmonic 1, or with its phase dropped, moves the p-p by more."""
    from rotor_core.frequency import HarmonicBalance
    from rotor_core.frequency.continuation import solve_from_rest

    p = passive(base_amplitude_m=0.0)
    hb = HarmonicBalance(p, tones=(BaseTone(50.0, 1e-4), BaseTone(100.0, 5e-5, 40.0)))
    assert hb.names == ["f_t1", "f_vc"] and hb.tone_groups[0][0] == 50.0
    assert [n for _, n in hb.tone_groups[0][1]] == [1, 2]
    sol = solve_from_rest(hb, hb.linear_parts())
    run = sol.simulation(record="node").run(duration_s=1.0, discard_s=2.0)
    x, y = run.orbit()
    assert sol.pp()[1] == pytest.approx(np.ptp(y), rel=0.015)


def test_a_lattice_too_large_for_memory_is_refused_before_it_is_made():
    """Two incommensurate tones beside the sine, the VC and the unbalance: a five-dimensional torus grid of two
    million points, refused in one line naming its size (before, the page's worker grew past 2 GB)."""
    from rotor_core.frequency import HarmonicBalance

    p = passive(base_amplitude_m=1e-4, unbalance_kgm=1e-5)
    with pytest.raises(ValueError, match=r"32x16x16x16x16 grid, .* fewer incommensurate frequencies"):
        HarmonicBalance(p, tones=(BaseTone(21.6, 1e-4), BaseTone(37.3, 4e-5)))


def test_the_ring_designer_carries_tones_to_every_candidate_and_refuses_other_motion():
    from rotor_core.model.resolve import bind_model
    from rotor_core.studies.ring_design import _payload

    p = bind_model(RotorParams(), "tail-rotor-driveline")
    p.base_amplitude_m = 1e-4
    spec = study_spec("ring-design", 40.0, 80.0, 3, motion={"tones": "21.6:1e-5"})
    spec.check(p)
    assert _payload(p, spec, 1e6, 0.2)["motion"] == {"tones": "21.6:1e-5"}
    with pytest.raises(ValueError, match="takes foundation tones, not shock"):
        study_spec("ring-design", 40.0, 80.0, 3, motion={"shock": "half-sine:20:11"}).check(p)
