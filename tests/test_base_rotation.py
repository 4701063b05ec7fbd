"""The foundation turning (issue 37 item 3), held to the closed forms of a rigid rotor on a turning base.

A stiff steel shaft (60 mm, 0.5 m) with a 400 mm disk at mid-span, on two stiff linear bearings at its ends,
spinning at 6000 rpm: its first mode is far above every base frequency used here, so it answers as a rigid
body, and the bearings' forces ``k x`` are read from the run's recorded states (not from the load the module
computes). Expected values come from the geometry alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotor_core.base_rotation import BaseRotation, RateTone, RotationError, rigid_rotation
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from rotor_core.simulate import Simulation

RHO, D_SHAFT, L = 7850.0, 0.06, 0.5
D_DISK, W_DISK = 0.4, 0.03
K_BEARING = 1e8
SPIN_RPM = 6000.0

MODEL = f"""
name = "rigid rotor on a turning base"
gravity_m_s2 = 0.0
[materials.steel]
youngs_modulus_pa = 2.1e11
density_kg_m3 = {RHO}
poisson = 0.3
[[shafts]]
name = "s"
[[shafts.sections]]
length_m = {L}
outer_diameter_m = {D_SHAFT}
material = "steel"
n_elements = 6
[[disks]]
name = "disk"
node = 3
outer_diameter_m = {D_DISK}
inner_diameter_m = {D_SHAFT}
width_m = {W_DISK}
material = "steel"
[[bearings]]
name = "a"
node = 0
linear = {{ kxx = {K_BEARING}, kyy = {K_BEARING}, cxx = 2000.0, cyy = 2000.0 }}
[[bearings]]
name = "b"
node = 6
linear = {{ kxx = {K_BEARING}, kyy = {K_BEARING}, cxx = 2000.0, cyy = 2000.0 }}
[damping]
kind = "rayleigh_ratios"
xi = [0.02, 0.02]
at_hz = [100.0, 1000.0]
"""


def _rotor_inertia():
    """(mass [kg], polar inertia [kg m^2]) of shaft and disk from their geometry."""
    m_shaft = RHO * np.pi * D_SHAFT**2 / 4 * L
    m_disk = RHO * np.pi * (D_DISK**2 - D_SHAFT**2) / 4 * W_DISK
    ip = m_shaft * D_SHAFT**2 / 8 + m_disk * (D_DISK**2 + D_SHAFT**2) / 8
    return m_shaft + m_disk, ip


def _run(tmp_path, rotation, seconds=1.0, discard=0.5):
    path = tmp_path / "rigid.toml"
    path.write_text(MODEL)
    p = bind_model(RotorParams(), str(path))
    p.param.update(speed_rpm=SPIN_RPM, unbalance_kgm=0.0, dt_s=2e-4)
    sim = Simulation(p, record="all", base_rotation=rotation)
    sim.advance_time(discard)
    chunk = sim.advance_time(seconds)
    d = sim.system.dofs
    forces = {
        (end, axis): -K_BEARING * chunk.values[:, d.index(f"shaft[{node}].{axis}")]
        for end, node in (("a", 0), ("b", 6))
        for axis in "xy"
    }
    return chunk.t, forces, sim


def test_a_steady_pitch_rate_loads_the_bearings_with_the_gyroscopic_couple(tmp_path):
    """Pitch at 1 rad/s about X while spinning at 6000 rpm about +Z: the spin's angular momentum I_p Omega must
    be turned, and the bearings carry the couple I_p Omega p as equal and opposite forces along X, I_p Omega p /
    L (784 N here), within 1 %, with none along Y; the right bearing pushes towards -X (the moment needed is
    w_b x H = -I_p Omega p e_Y). Yaw at 1 rad/s about Y gives the same along Y, the other way round. Catches:
    the gyroscopic load left out, on the wrong axis or with the wrong sign, the spin not in it."""
    _, ip = _rotor_inertia()
    omega = SPIN_RPM * 2 * np.pi / 60
    expected = ip * omega * 1.0 / L
    _, f, _ = _run(tmp_path, BaseRotation(rate_rad_s=(1.0, 0.0)), seconds=0.2)
    fa, fb = f["a", "x"].mean(), f["b", "x"].mean()
    assert fb == pytest.approx(-expected, rel=0.01) and fa == pytest.approx(expected, rel=0.01)
    assert abs(f["a", "y"]).max() < 1e-6 * expected and abs(f["b", "y"]).max() < 1e-6 * expected
    _, f, _ = _run(tmp_path, BaseRotation(rate_rad_s=(0.0, 1.0)), seconds=0.2)
    assert f["b", "y"].mean() == pytest.approx(-expected, rel=0.01)
    assert f["a", "y"].mean() == pytest.approx(expected, rel=0.01)


def _line(t, x, w):
    """Amplitude of the w [rad/s] component of x(t) (least squares on sin, cos and a mean)."""
    A = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    c = np.linalg.lstsq(A, x, rcond=None)[0]
    return float(np.hypot(c[0], c[1]))


def test_a_pitch_oscillation_about_a_distant_pivot_shakes_the_rotor_by_its_angular_acceleration(tmp_path):
    """Pitch p = 0.5 sin(2 pi 2 t) rad/s about a point 5 m ahead of the shaft's start: the rotor's centre,
    5.25 m from the pivot, is accelerated sideways by (z - z_p) p', so the bearings' Y forces sum to
    m (z_c - z_p) P w (a 2 Hz line, quasi-static: the first mode is far above), within 1 %; their X forces
    carry the gyroscopic couple I_p Omega P / L at the same frequency. Catches: the Euler term left out, the
    pivot's distance not in it, the rates' derivative taken for the rate."""
    m, ip = _rotor_inertia()
    P, f_hz, pivot = 0.5, 2.0, -5.0
    w = 2 * np.pi * f_hz
    rot = BaseRotation(tones=(RateTone(f_hz, P, 0.0, "x"),), pivot_z_m=pivot)
    t, f, _ = _run(tmp_path, rot, seconds=1.0, discard=1.0)
    total_y = f["a", "y"] + f["b", "y"]
    assert _line(t, total_y, w) == pytest.approx(m * (L / 2 - pivot) * P * w, rel=0.01)
    couple = 0.5 * (f["a", "x"] - f["b", "x"])
    assert _line(t, couple, w) == pytest.approx(ip * SPIN_RPM * 2 * np.pi / 60 * P / L, rel=0.01)


def test_the_rigid_rotation_is_one_the_structure_does_not_resist_and_bad_input_is_refused(tmp_path):
    """e_X and e_Y are rigid motions of the free shaft (K_shaft e = 0: a mistaken sign between y and phi
    would bend it), and a run-up or an absurd rate is refused in one line."""
    path = tmp_path / "rigid.toml"
    path.write_text(MODEL)
    p = bind_model(RotorParams(), str(path))
    sim = Simulation(p, record="node")
    K_shaft = sim.system.elements[0].blocks()[0].stiffness
    n = K_shaft.shape[0]
    for axis in "xy":
        e = rigid_rotation(sim.system, axis, 1.3)[:n]  # the shaft's DOFs come first here (no stations' bodies)
        assert np.abs(K_shaft @ e).max() < 1e-9 * np.abs(K_shaft).max()
    with pytest.raises(RotationError, match="at most 10"):
        BaseRotation(rate_rad_s=(50.0, 0.0)).check()
    p.param.update(angular_accel_rad_s2=10.0, final_speed_rpm=8000.0)
    with pytest.raises(RotationError, match="run-up"):
        Simulation(p, base_rotation=BaseRotation(rate_rad_s=(0.1, 0.0)))


def test_a_steady_roll_about_the_shaft_shifts_every_whirl_by_the_roll_rate(tmp_path):
    """Rolling at r = 5 rad/s about the shaft's own axis (the helicopter's roll, along a tail drive line), on
    isotropic bearings: seen from the base, each mode is the same rotor's inertial mode (spinning at Omega + r,
    its base-fixed dampers turning at r) with its whirl frequency shifted by -r/(2 pi) if forward and
    +r/(2 pi) if backward, and its decay rate unchanged, to 1e-6 (an axisymmetric rotor in a frame turning about
    its axis). Catches:
    the Coriolis term's factor 2 or sign, the spin taken relative to inertial space, the centripetal term, the
    gyroscopic term's r G R left out."""
    from rotor_core.base_rotation import roll_matrices
    from rotor_core.modal import linearise, modes_of

    path = tmp_path / "rigid.toml"
    path.write_text(MODEL)
    p = bind_model(RotorParams(), str(path))
    sim = Simulation(p, record="node")
    s = sim.system
    r, spin = 5.0, SPIN_RPM * 2 * np.pi / 60
    lin = linearise(s)
    d = s.dofs
    x, y = d.shaft_indices("x"), d.shaft_indices("y")
    # the same rotor in inertial space: spinning at Omega + r, its bearings' and Rayleigh's dampers (fixed in the
    # base) turning with the base at r, which is rotating damping's circulatory term (elements/rotating.py)
    from rotor_core.elements.rotating import circulatory, rotation_generator

    N = r * circulatory(lin.damping, rotation_generator(d.names))
    inertial = modes_of(lin.mass, lin.damping + (spin + r) * lin.gyroscopic, lin.stiffness + N, x, y, SPIN_RPM)
    C, K = roll_matrices(s, r, spin)
    seen = modes_of(s.mass, C + spin * s.gyroscopic, K, x, y, SPIN_RPM)
    shift = r / (2 * np.pi)
    for i in range(6):
        lam, whirl = inertial.eigenvalues[i], inertial.whirl[i]
        assert whirl in ("forward", "backward")
        f = inertial.frequencies_hz[i] + (-shift if whirl == "forward" else shift)
        j = int(np.argmin(np.abs(seen.frequencies_hz - f)))
        assert seen.frequencies_hz[j] == pytest.approx(f, rel=1e-6)
        assert seen.eigenvalues[j].real == pytest.approx(lam.real, rel=1e-6)


def test_a_recorded_rate_history_gives_the_run_its_tone_gives(tmp_path):
    """The pitch tone of the distant-pivot test (0.5 rad/s, 2 Hz), written as a rate record sampled every
    2 ms: the bearings' forces over 1-2 s equal the tone run's to 0.5 % of their amplitude (the spline's
    rate and derivative against the closed form). A bad record is refused naming its line. Catches: the record's
    derivative (the Euler term) or its rate (the gyroscopic term) dropped or swapped, its time offset."""
    from rotor_core.base_rotation import read_rate_record

    t = np.arange(0.0, 3.0 + 1e-9, 0.002)
    csv = tmp_path / "pitch.csv"
    csv.write_text("time_s,rate_x_rad_s\n" + "\n".join(f"{a:.6f},{0.5 * np.sin(4 * np.pi * a):.9f}" for a in t))
    tone = BaseRotation(tones=(RateTone(2.0, 0.5, 0.0, "x"),), pivot_z_m=-5.0)
    recorded = BaseRotation(record=read_rate_record(csv), pivot_z_m=-5.0)
    _, f_tone, _ = _run(tmp_path, tone, seconds=1.0, discard=1.0)
    _, f_rec, _ = _run(tmp_path, recorded, seconds=1.0, discard=1.0)
    for key in f_tone:
        scale = np.abs(f_tone[key]).max()
        assert np.abs(f_rec[key] - f_tone[key]).max() < 5e-3 * scale
    csv.write_text("time_s,rate_x_rad_s\n0,0\n0.1,0.1\n0.1,0.2\n0.3,0.1\n0.4,0\n")
    with pytest.raises(RotationError, match="line 4: time does not increase"):
        read_rate_record(csv)
