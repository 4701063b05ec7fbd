"""Critical speeds against a standard (issue 38 item 1): amplification factors by the half-power method and the
separation margins API 617 requires, from the unbalance response of the linearised rotor."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from rotor_core.analysis.margins import half_power, judge, required_margin_pct, separation_margin_pct
from rotor_core.assembly import build_system
from rotor_core.frequency.unbalance_response import critical_speeds, unbalance_response
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from tests.rotors import disk_on_shaft

E, D, L, MASS = 2.0e11, 0.012, 0.6, 10.0
W_N = np.sqrt(48 * E * (np.pi * D**4 / 64) / L**3 / MASS)  # 67.26 rad/s: 642 rpm


def _jeffcott(tmp_path, zeta):
    path = tmp_path / f"jeffcott_{zeta}.toml"
    damping = f'[damping]\nkind = "rayleigh"\nalpha_1_s = {float(2 * zeta * W_N)!r}'
    path.write_text(disk_on_shaft(bearing="linear = { kxx = 1e9, kyy = 1e9 }", tail=damping))
    p = bind_model(RotorParams(), str(path))
    return p, build_system(p)


@pytest.mark.parametrize("zeta", [0.01, 0.05])
def test_a_single_mode_rotors_amplification_factor_is_one_over_twice_its_damping_ratio(tmp_path, zeta):
    """A Jeffcott rotor (10 kg disk on a light shaft) damped by alpha = 2 zeta w_n: its unbalance response's
    half-power AF is 1/(2 zeta) within 5 % (50 and 10), the critical at w_n (642 rpm); against a band of
    1000-1200 rpm its margin is 100 (1000 - N_c)/1000 = 35.8 % and the required one min(16, 17 (1 - 1/(AF -
    1.5))): it passes; against 600-700 rpm it is inside the band and fails. Catches: AF from the peak's width at
    half the amplitude instead of 0.707, the margin counted from the wrong band edge, the rules' constants."""
    p, s = _jeffcott(tmp_path, zeta)
    out = critical_speeds(p, s, (1000.0, 1200.0), 1800.0)
    (row,) = out["criticals"]
    assert row["speed_rpm"] == pytest.approx(W_N * 60 / (2 * np.pi), rel=0.01)
    assert row["amplification_factor"] == pytest.approx(1 / (2 * zeta), rel=0.05)
    assert row["af_method"] == "half-power"
    assert row["separation_margin_pct"] == pytest.approx(100 * (1000 - row["speed_rpm"]) / 1000, rel=1e-9)
    af = row["amplification_factor"]
    assert row["required_margin_pct"] == pytest.approx(min(16.0, 17 * (1 - 1 / (af - 1.5))))
    assert row["passes"]
    (inside,) = critical_speeds(p, s, (600.0, 700.0), 1800.0)["criticals"]
    assert inside["separation_margin_pct"] < 0 and not inside["passes"]


def test_the_rules_for_margins_and_a_critically_damped_peak():
    """Above the band the requirement is 10 + 17 (1 - 1/(AF - 1.5)), capped at 26; below, capped at 16; an AF under
    2.5 needs none (and so passes even inside the band). Half-power points are looked for down to the valleys
    only: two peaks do not share a skirt."""
    assert required_margin_pct(10.0, 6000.0, (4000.0, 5000.0)) == pytest.approx(10 + 17 * (1 - 1 / 8.5))
    assert required_margin_pct(1000.0, 6000.0, (4000.0, 5000.0)) == 26.0
    assert required_margin_pct(1000.0, 1000.0, (4000.0, 5000.0)) == 16.0
    assert required_margin_pct(2.4, 4500.0, (4000.0, 5000.0)) == 0.0
    assert separation_margin_pct(6000.0, (4000.0, 5000.0)) == pytest.approx(20.0)
    assert judge(dict(speed_rpm=4500.0, amplification_factor=2.0), (4000.0, 5000.0))["passes"]
    s = np.linspace(0, 10, 1001)
    a = 1.0 / np.hypot(1 - (s / 3) ** 2, 0.05 * s / 3) + 1.2 / np.hypot(1 - (s / 3.6) ** 2, 0.05 * s / 3.6)
    hp = half_power(s, a, near_rpm=3.0)
    assert hp["peak_rpm"] == pytest.approx(3.0, rel=0.02) and hp["n2_rpm"] < 3.6


def test_the_drive_line_flags_its_two_criticals_inside_its_band_from_the_command_line():
    """The tail-rotor drive line runs between its forward criticals at 4124 and 4646 rpm, inside its 4000-5000
    rpm band: `criticals --json` lists both with their AF and required margins and says they fail; the next
    forward critical (6879 rpm) passes. Catches: backward modes counted (3627 rpm), a band edge misread."""
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "rotor_core",
            "criticals",
            "--model",
            "tail-rotor-driveline",
            "--band",
            "4000:5000",
            "--to-rpm",
            "8000",
            "--json",
        ],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)["criticals"]
    inside = [r for r in rows if 4000 <= r["speed_rpm"] <= 5000]
    assert [round(r["speed_rpm"], -1) for r in inside] == [4120, 4650]
    assert all(not r["passes"] and r["amplification_factor"] > 2.5 and r["required_margin_pct"] > 0 for r in inside)
    assert all(r["whirl"] == "forward" for r in rows)
    assert any(r["speed_rpm"] > 6000 and r["passes"] for r in rows)


def test_the_unbalance_response_is_the_jeffcott_closed_form(tmp_path):
    """U W^2 / |k - m W^2 + i c W| at the disk at three speeds, 0.5 % (the bearings' own 1e9 N/m compliance).
    Catches: the unbalance's phase between x and y (a backward-turning load), the speed in rpm taken as rad/s."""
    p, s = _jeffcott(tmp_path, 0.02)
    k = MASS * W_N**2
    for rpm in (300.0, 640.0, 900.0):
        w = rpm * 2 * np.pi / 60
        r = unbalance_response(s, [rpm], 3, 1e-5)
        expected = 1e-5 * w**2 / abs(k - MASS * w**2 + 1j * 2 * 0.02 * W_N * MASS * w)
        assert r["semi_major_m"][0, 3] == pytest.approx(expected, rel=0.005)
        assert abs(r["x"][0, 3] - 1j * r["y"][0, 3]) < 1e-9 * abs(r["x"][0, 3])  # a forward circle


BALL = (
    "outer_ring_mass_kg = 0.05\nball = { n_balls = 9, clearance_m = 10e-6, contact_stiffness_n_m15 = 8e9, "
    'damping_ns_m = 200.0, ball_diameter_m = 0.0095, pitch_diameter_m = 0.0525 }\nring = { law = "none" }\n'
    "support = { mass_kg = 0.05, stiffness_n_m = [1e12, 1e12], damping_ns_m = [1e3, 1e3] }"
)


def test_a_ball_bearings_relative_orbit_is_the_shaft_node_orbit_when_its_housing_is_rigid(tmp_path):
    """The Jeffcott disk on ball bearings whose outer rings sit in rigid fits on near-rigid supports: the
    shaft's orbit relative to each outer ring (from the links' selection rows, what the clearance check
    reads) is the shaft node's own orbit within 1 % at every speed, and the same at both ends (the rotor is
    symmetric). Catches: the semi-minor axis, one axis only, another station's rows, a factor 2."""
    path = tmp_path / "jeffcott_balls.toml"
    text = disk_on_shaft(bearing=BALL, tail='[damping]\nkind = "rayleigh"\nalpha_1_s = 6.0\n')
    path.write_text(text.replace("gravity_m_s2 = 0.0", "gravity_m_s2 = 9.81"))
    p = bind_model(RotorParams(), str(path))
    s = build_system(p)
    r = unbalance_response(s, [300.0, 640.0, 900.0], 3, 1e-4)
    rel = r["bearing_semi_major_m"]
    assert [b["station"] for b in r["bearings"]] == ["a", "b"]
    np.testing.assert_allclose(rel[:, 0], r["semi_major_m"][:, 0], rtol=0.01)
    np.testing.assert_allclose(rel[:, 1], r["semi_major_m"][:, 6], rtol=0.01)
    np.testing.assert_allclose(rel[:, 0], rel[:, 1], rtol=1e-6)


def test_an_iso_grade_sets_the_unbalance_and_the_clearance_check_scales_with_it(tmp_path, capsys):
    """`criticals --grade G`: U = 9549 G m / n g mm (m the rotor's mass, n the band's top); the response, and so
    each ball bearing's p-p in the clearance check, is linear in U (G6.3 gives 6.3 / 2.5 of G2.5's), the AF and
    margins not at all; used_pct is the p-p over the diametral clearance. Catches: the grade's U taken per
    bearing or in kg mm, a clearance p-p that does not follow the unbalance, the diametral clearance taken as
    the radial one."""
    from rotor_core.cli import main

    fan = "tests/data/models/overhung_fan.toml"
    rows = {}
    for grade in ("G2.5", "6.3"):
        assert main(["criticals", "--model", fan, "--band", "3000:4000", "--grade", grade, "--json"]) == 0
        rows[grade] = json.loads(capsys.readouterr().out)
    s = build_system(bind_model(RotorParams(), fan))
    mass = s.elements[0].mass_kg
    assert rows["G2.5"]["unbalance_kgm"] == pytest.approx(9549 * 2.5 * mass / 4000 * 1e-6, rel=1e-12)
    (a,) = rows["G2.5"]["criticals"]
    (b,) = rows["6.3"]["criticals"]
    assert a["amplification_factor"] == pytest.approx(b["amplification_factor"], rel=1e-9)
    assert [c["station"] for c in a["clearance"]] == ["fan_drive_end", "fan_non_drive_end"]
    for ca, cb in zip(a["clearance"], b["clearance"]):
        assert cb["peak_pp_m"] == pytest.approx(6.3 / 2.5 * ca["peak_pp_m"], rel=1e-9)
        assert ca["used_pct"] == pytest.approx(100 * ca["peak_pp_m"] / 20e-6, rel=1e-12)  # 10 um radial
        assert ca["limit_m"] == pytest.approx(15e-6) and ca["passes"] == (ca["peak_pp_m"] <= 15e-6)
    assert main(["criticals", "--model", fan, "--band", "3000:4000", "--grade", "G2.5", "--unbalance", "1e-5"]) == 2
    assert "give one" in capsys.readouterr().err
