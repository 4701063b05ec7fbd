"""The numbers stay: CLI output against the JSON kept in tests/golden (see its README), on every Python CI runs.

Floats agree to 1e-8 relative; quantities that are differences of nearly equal numbers (a settled run's
window-to-window change, damping ratios of undamped modes) to an absolute bound, and a divergence time to a
few steps (the growth amplifies round-off). A change that moves them on purpose is named in CHANGELOG.md and
the files are made again.
"""

import json
import subprocess
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden"
ABS = {
    "settle_change": 1e-6,
    "damping_ratios": 1e-9,
    "closed_clearance_min_zeta": 1e-9,
    "diverged_at_s": 1e-4,
    "window_s": 1e-4,
    "n_steps": 5,
}
WALL = {"solver_wall_s", "wall_s"}


def compare(old, new, path="", key=""):
    if isinstance(old, dict):
        for k, v in old.items():
            if k in WALL:
                continue
            assert k in new, f"{path}/{k} missing"
            compare(v, new[k], f"{path}/{k}", k)
    elif isinstance(old, list):
        assert len(old) == len(new), f"{path}: {len(old)} vs {len(new)} entries"
        for i, (a, b) in enumerate(zip(old, new)):
            compare(a, b, f"{path}[{i}]", key)
    elif isinstance(old, float) and old != old:  # NaN, kept before 0.6 printed it as JSON's null
        assert new is None, path
    elif isinstance(old, float) or (key in ABS and isinstance(old, int)):
        assert new == pytest.approx(old, rel=1e-8, abs=ABS.get(key, 1e-300), nan_ok=True), path
    else:
        assert old == new, path


CASES = {
    "modes.json": ["modes", "--json"],
    "campbell.json": ["campbell", "--points", "11", "--modes", "6", "--json"],
    "sim_visc100.json": [
        "simulate",
        "--ring",
        "viscous",
        "--f-base",
        "100",
        "--amplitude",
        "2e-4",
        "--duration",
        "0.5",
        "--json",
    ],
    "sim_unb.json": [
        "simulate",
        "--ring",
        "viscous",
        "--unbalance",
        "1e-5",
        "--speed-rpm",
        "3000",
        "--duration",
        "0.3",
        "--json",
    ],
    "sim_skew80.json": ["simulate", "--f-base", "80", "--amplitude", "2e-4", "--duration", "0.5", "--json"],
    "sim_hyst100.json": [
        "simulate",
        "--ring",
        "hysteretic",
        "--f-base",
        "100",
        "--amplitude",
        "2e-4",
        "--duration",
        "0.5",
        "--json",
    ],
    "runup.json": ["runup", "--from-rpm", "2400", "--to-rpm", "6000", "--ring", "viscous", "--json"],
    "sweep.json": [
        "sweep",
        "--f-base",
        "10,100,224",
        "--amplitude",
        "2e-4",
        "--ring",
        "viscous",
        "--duration",
        "0.3",
        "--workers",
        "2",
        "--json",
        "--no-progress",
    ],
}


def _as_kept(name: str, new: dict) -> dict:
    """Since 0.6 campbell and runup print the study engine's result (rotor_core.studies); the kept files have
    the shape they printed before, so the new result is laid out that way (no number is computed here)."""
    if name == "campbell.json":
        rows, meta = new["rows"], new["meta"]
        cross = {
            line: [{k: v for k, v in c.items() if k != "line"} for c in meta["crossings"] if c["line"] == line]
            for line in ("1X", "VC")
        }
        out = {k: [r[k] for r in rows] for k in ("frequencies_hz", "damping_ratios", "whirl", "stable")}
        out.update({k: [r[k] for r in rows] for k in ("closed_clearance_stable", "closed_clearance_min_zeta")})
        return dict(
            out,
            speeds_rpm=[r["speed_rpm"] for r in rows],
            b_n=meta["b_n"],
            crossings_1x=cross["1X"],
            crossings_vc=cross["VC"],
        )
    if name == "runup.json":
        return new["meta"]
    return new


# The files were made with the rotor's Rayleigh damping on absolute velocity (the paper's eq. 14 as written);
# since 0.7 the default damps velocity relative to the foundation (CHANGELOG.md, issue 37), which moves every
# base-excited number by a few per cent. The files keep holding the integrator to its bits in the form they
# were made in; tests/test_physics_pins.py holds what the foundation frame changes.
INERTIAL = ["--set", "rotor_damping_frame=inertial"]


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_output_matches_v01(name):
    extra = INERTIAL if CASES[name][0] in ("simulate", "runup", "sweep") else []
    proc = subprocess.run(
        [sys.executable, "-m", "rotor_core", *CASES[name], *extra], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode in (0, 3), proc.stderr
    old = json.loads((GOLDEN / name).read_text())
    new = _as_kept(name, json.loads(proc.stdout))
    if isinstance(old, dict) and old.get("diverged"):  # a diverged run reports no steady amplitudes or tones
        assert new["pp_x_m"] is None and new["peaks_x"] == [] and new["combination_table"] == []
    compare(old, new)
