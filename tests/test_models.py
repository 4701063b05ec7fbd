"""Any rotor as data (issue 18): model files, ROSS rotors, couplings, disks, several bearings.

Which wrong model each test would catch is said in its docstring.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from rotor_core.assembly import build_model_system, build_system
from rotor_core.elements.shaft import element_matrices, hollow_section, tapered_element_matrices
from rotor_core.modal import model_modes
from rotor_core.model.builtin import FILES
from rotor_core.model.files import load_model
from rotor_core.model.resolve import bind_model
from rotor_core.model.ross import read_ross
from rotor_core.model.schema import (
    BearingStation,
    Coupling,
    LinearBearingLaw,
    Material,
    ModelFileError,
    RotorModel,
    Shaft,
    ShaftSection,
)
from rotor_core.params import ModelError, RotorParams
from rotor_core.statics import static_equilibrium
from tests.rotors import disk_on_shaft

DATA = Path(__file__).parent / "data"
ROSS = DATA / "ross"
MODELS = DATA / "models"


def _lateral_modes(model, speed_rad_s: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(damped natural frequencies [rad/s], log decrements) of the first n modes."""
    m = model_modes(model, speed_rad_s * 60 / (2 * np.pi))
    w = m.frequencies_hz[:n] * 2 * np.pi
    z = m.damping_ratios[:n]
    return w, 2 * np.pi * z / np.sqrt(1 - z**2)


@pytest.mark.parametrize("name", ["rotor_example", "rotor_tapered", "rotor_hutchinson"])
def test_a_ross_rotor_gives_ross_own_lateral_modes_at_every_speed(name):
    """ROSS 3.1.0's own run_modal frequencies and log decrements (tests/data/ross/make_reference.py), to 1e-8.

    The three files hold uniform, tapered (solid to hollow and back) and layered elements, Cowper's and
    Hutchinson's shear coefficients, disks (given and from geometry), bearings and a seal with speed tables
    (pchip and linear, evaluated between and beyond the tabulated speeds), cross-coupled coefficients and
    global proportional damping. A tapered element with its shear stiffness at the mid-section (2e-5 off),
    the wrong shear coefficient, a spline or clamped extrapolation, a disk's gyroscopic sign, or an ignored
    layer, seal or alpha/beta each moves some of these numbers by far more than 1e-8."""
    ref = json.loads((ROSS / f"{name}_modes.json").read_text())
    model = read_ross(ROSS / f"{name}.toml")
    for speed in ref["speeds_rad_s"]:
        want_w = np.array(ref["damped_natural_frequencies_rad_s"][str(speed)])
        want_ld = np.array(ref["log_decrements"][str(speed)])
        w, ld = _lateral_modes(model, speed, len(want_w))
        np.testing.assert_allclose(w, want_w, rtol=1e-8, err_msg=f"{name} at {speed} rad/s")
        np.testing.assert_allclose(ld, want_ld, atol=1e-7, err_msg=f"{name} at {speed} rad/s")


def test_a_tapered_element_with_equal_ends_is_the_uniform_element():
    """The tapered element's integration (area, second moment and shear stiffness along it) reduces to the
    uniform closed form when nothing tapers: a wrong weight or a missing term in it shows here first."""
    nu = 0.3
    uniform = element_matrices(0.2, hollow_section(0.01, 0.035, nu), 2e11, nu, 7800.0)
    tapered = tapered_element_matrices(0.2, (0.07, 0.02), (0.07, 0.02), 2e11, nu, 7800.0)
    for f in ("mass", "stiffness", "gyroscopic", "gravity"):
        a, b = getattr(uniform, f), getattr(tapered, f)
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(a)), f


def test_the_paper_written_as_a_model_file_is_the_paper():
    """The built-in paper-machine (rotor_core/model/builtin/paper_machine.toml) states the paper's machine field
    by field; its system must equal build_system(paper) to round-off. Catches a reader that takes diameters for
    radii, swaps a support's x and y, drops the inner rings, misplaces a station's bodies or converts Rayleigh
    ratios wrongly."""
    p = RotorParams.preset("paper")
    a = build_system(p)
    b = build_model_system(load_model(FILES["paper-machine"]), a.base, a.speed)
    assert a.dofs.names == b.dofs.names
    for f in ("mass", "damping", "gyroscopic", "stiffness", "gravity_load", "selection"):
        x, y = getattr(a, f), getattr(b, f)
        assert np.max(np.abs(x - y)) <= 1e-13 * np.max(np.abs(x)), f


def test_a_models_critical_rayleigh_ratio_replaces_its_own_damping_at_its_stated_frequencies():
    """The paper written as a file states 1 % at the pinned-pinned frequencies, where the skew ring needs more:
    its critical ratio must be the paper's own (the same bisection on the same closed-clearance modes, built from
    the file). Catches a model path that keeps the file's 1 % (always unstable, None), ignores its frequencies,
    or does not rebuild the damping at all; a model stating no ratios is refused with the reason."""
    from rotor_core.modal import critical_rayleigh_xi

    paper = critical_rayleigh_xi(RotorParams.preset("paper"), tol=1e-5)
    file_params = bind_model(RotorParams.preset("paper"), str(FILES["paper-machine"]))
    as_file = critical_rayleigh_xi(file_params, tol=1e-5)
    assert 0.01 < paper < 0.1
    assert as_file == pytest.approx(paper, abs=2e-5)
    with pytest.raises(ModelError, match="states its damping as 'none'"):
        critical_rayleigh_xi(bind_model(RotorParams(), str(ROSS / "rotor_example.toml")))


def _tube(length: float, n: int) -> ShaftSection:
    return ShaftSection(length, 0.05, 0.04, Material("steel", 2.1e11, 7800.0, 0.3), n)


def _pinned(name: str, node: int) -> BearingStation:
    k = (1e12,)
    zero = (0.0,)
    return BearingStation(name, node, LinearBearingLaw(k, zero, zero, k, zero, zero, zero, zero))


def test_a_rigid_coupling_makes_two_shafts_one_and_a_free_one_two():
    """Two 0.5 m tubes joined by a coupling of 1e12 N/m and 1e12 N m/rad have the modes of one 1 m tube on the
    same pinned ends (to 1e-5); with a coupling of no angular stiffness and a pinned joint the two halves are
    each a pinned-pinned 0.5 m tube. A coupling acting on the wrong DOFs, or on rotations as translations,
    fails one of the two."""
    one = RotorModel("one", (Shaft("a", (_tube(1.0, 8),)),), (_pinned("l", 0), _pinned("r", 8)), gravity_m_s2=0.0)
    two = RotorModel(
        "two",
        (Shaft("a", (_tube(0.5, 4),)), Shaft("b", (_tube(0.5, 4),))),
        (_pinned("l", 0), _pinned("r", 9)),
        couplings=(Coupling("c", "a", 1e12, 1e12),),
        gravity_m_s2=0.0,
    )
    w_one = model_modes(one, 0.0).frequencies_hz[:6]
    w_two = model_modes(two, 0.0).frequencies_hz[:6]
    np.testing.assert_allclose(w_two, w_one, rtol=1e-5)
    hinge = replace(
        two,
        couplings=(Coupling("c", "a", 0.0, 0.0),),
        bearings=(_pinned("l", 0), _pinned("j1", 4), _pinned("j2", 5), _pinned("r", 9)),
    )
    half = RotorModel("half", (Shaft("a", (_tube(0.5, 4),)),), (_pinned("l", 0), _pinned("r", 4)), gravity_m_s2=0.0)
    w_half = model_modes(half, 0.0).frequencies_hz[:2]
    w_hinge = model_modes(hinge, 0.0).frequencies_hz[:4]
    np.testing.assert_allclose(w_hinge, np.repeat(w_half, 2), rtol=1e-6)


def test_a_stiff_shaft_hanging_on_a_coupling_sags_as_a_bar_on_a_torsion_spring():
    """Shaft B (0.5 m, a material 1000 times stiffer than steel: a rigid bar) hangs by a coupling of 1e10 N/m
    laterally and k_r = 100 N m/rad angularly from shaft A (as rigid), held at both its nodes by 1e12 N/m. Under
    gravity it turns about the coupling by theta = m g L / (2 k_r) and its free end drops theta L (a rigid bar
    on a torsion spring), to 1e-4. A coupling whose angular spring acts on translations, or is left out, moves
    the tip by orders of magnitude."""
    rigid = Material("rigid", 2.1e14, 7800.0, 0.3)
    bar = ShaftSection(0.5, 0.05, 0.04, rigid, 4)
    k_r = 100.0
    model = RotorModel(
        "hinged bar",
        (Shaft("a", (replace(bar, n_elements=1),)), Shaft("b", (bar,))),
        (_pinned("p0", 0), _pinned("p1", 1)),
        couplings=(Coupling("c", "a", 1e10, k_r),),
    )
    s = build_model_system(model)
    X = static_equilibrium(s).displacement
    m = 7800.0 * np.pi / 4 * (0.05**2 - 0.04**2) * 0.5
    theta = m * 9.81 * 0.5 / (2 * k_r)
    assert X[s.dofs.shaft(6, "y")] == pytest.approx(-theta * 0.5, rel=1e-4)
    assert X[s.dofs.shaft(6, "phi")] == pytest.approx(theta, rel=1e-4)  # dy/dz = -phi: the tip drops


def test_the_tail_rotor_drive_line_hangs_on_its_hangers_by_its_weight_and_symmetrically():
    """Statics of the built-in drive line: the five supports' springs carry the whole weight (shafts, disks,
    rings, supports) to 1e-9, and the fore-aft symmetric line loads hanger 1 as hanger 5 and hanger 2 as 4. A
    station whose body is left out of the weight, or a coupling that transmits moment the wrong way, breaks
    one of them."""
    model = load_model(Path("rotor_core/model/builtin/tail_rotor_driveline.toml"))
    s = build_model_system(model)
    st = static_equilibrium(s)
    X = st.displacement
    carried = sum(-sp.stiffness[1] * X[s.dofs.index(f"{sp.body}.y")] for sp in s.supports)
    weight = -s.gravity_load.sum()
    assert carried == pytest.approx(weight, rel=1e-9)
    loads = s.link_forces(X).reshape(-1, 2)[:, 1]
    np.testing.assert_allclose(loads[0], loads[4], rtol=1e-6)
    np.testing.assert_allclose(loads[1], loads[3], rtol=1e-6)
    assert len(s.stations) == 5 and s.links.size == 10


def test_a_time_run_on_a_linear_ross_rotor_is_its_frequency_response(tmp_path):
    """Newmark on a model (ROSS's Hutchinson rotor extended with more mass-proportional damping, so its
    transient dies within the discarded second; an unbalance on its disk node) settles to the closed-form steady
    state of the same linear matrices, (K - W^2 M + i W (C + W G)) X = U W^2 (1, -i), within 1 % at the disk:
    the model's unbalance DOFs, disk gyroscopics and bearing coefficients reach the integrator as they reach
    the modes."""
    path = tmp_path / "damped.toml"
    path.write_text(f'extends = "{ROSS / "rotor_hutchinson.toml"}"\n[damping]\nkind = "rayleigh"\nalpha_1_s = 30.0\n')
    p = bind_model(RotorParams.preset("paper"), str(path))
    p.param.update(speed_rpm=2000.0, unbalance_kgm=1e-4, unbalance_node=2, base_amplitude_m=0.0, imperfection_m=0.0)
    from rotor_core.simulate import simulate

    res = simulate(p, duration_s=0.3, discard_s=1.0, node=2)
    s = build_system(p)
    W = p.omega_rad_s
    Z = s.stiffness - W**2 * s.mass + 1j * W * (s.damping + W * s.gyroscopic)
    F = np.zeros(s.n_dof, complex)
    ix, iy = s.unbalance_dofs()
    F[ix], F[iy] = 1e-4 * W**2, -1j * 1e-4 * W**2
    X = np.linalg.solve(Z, F)
    for c, i in (("x", ix), ("y", iy)):
        assert res.pp(f"shaft[2].{c}") == pytest.approx(2 * abs(X[i]), rel=0.01)


def test_a_model_file_extending_a_ross_rotor_swaps_its_bearings_for_hertzian_ones():
    """tests/data/models/ross_with_hertz.toml extends ROSS's example: same shaft and disks, its two bearings
    replaced by name with ball bearings in hysteretic rings on supports; the shaft sags into the clearance
    (only bottom balls loaded) and the linearised modes are stable."""
    base = read_ross(ROSS / "rotor_example.toml")
    m = load_model(MODELS / "ross_with_hertz.toml")
    assert m.shafts == base.shafts and m.disks == base.disks
    assert [(b.name, b.node, b.law.kind) for b in m.bearings] == [("Bearing 0", 0, "ball"), ("Bearing 1", 6, "ball")]
    s = build_model_system(m)
    st = static_equilibrium(s)
    r = (s.selection @ st.displacement).reshape(-1, 2)
    clearance = m.bearings[0].law.clearance_m
    assert np.all(r[:, 1] < -clearance)  # sagged through the clearance onto the bottom balls
    assert model_modes(m, 3000.0).stable


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "m.toml"
    path.write_text(text)
    return path


_GOOD = (FILES["paper-machine"]).read_text()


@pytest.mark.parametrize(
    "edit, message",
    [
        (
            ("outer_diameter_m = 0.18", "outer_diametre_m = 0.18"),
            "shafts[0] ('tube').sections[0].outer_diametre_m: unknown key (did you mean 'outer_diameter_m'?)",
        ),
        (('material = "tube"', 'material = "steel"'), "shafts[0] ('tube').sections[0].material: 'steel' is not in"),
        (("position_m = 1.4", "position_m = 1.35"), "bearings[1] ('right').position_m: 1.35 m is not a node"),
        (('law = "skew"', 'law = "rubbery"'), "bearings[0] ('left').ring.law: 'rubbery' is not a ring law"),
        (("loss_factor = 0.12", "loss_factor = -0.12"), "bearings[0] ('left').ring.loss_factor: must not be negative"),
        (('name = "right"', 'name = "left"'), "bearings: two bearings share a name"),
        (("n_balls = 8", "n_balls = 8.5"), "bearings[0] ('left').ball.n_balls: expected an integer"),
        (("inner_diameter_m = 0.168", "inner_diameter_m = 0.19"), "inner_diameter_m: 0.19 must be below the outer"),
        (("xi = [0.01, 0.01]", "xi = [0.01, true]"), "damping.xi: expected a finite number, got True"),
        (("length_m = 1.4\n", "\n"), "shafts[0] ('tube').sections[0].length_m: missing"),
        (("length_m = 1.4\n", "length_m = -1.4\n"), "shafts[0] ('tube').sections[0].length_m: must be positive"),
        (("node = 0", "node = 99"), "bearings[0] ('left').node: must be a shaft node in 0..20, got 99"),
        (("ball = {", "hertz = {"), "bearings[0] ('left').hertz: unknown key"),
    ],
)
def test_a_bad_model_file_is_refused_naming_its_entry_and_field(tmp_path, edit, message):
    text = _GOOD.replace(*edit, 1)
    assert text != _GOOD
    with pytest.raises(ModelFileError) as e:
        load_model(_write(tmp_path, text))
    assert message in str(e.value)


def test_a_ring_without_its_support_and_files_that_are_not_models_are_refused(tmp_path):
    no_support = _GOOD.replace(
        "support = { mass_kg = 10.0, stiffness_n_m = [5e8, 5e8], damping_ns_m = [1050.0, 1050.0] }\n", "", 1
    )
    with pytest.raises(ModelFileError, match=r"bearings\[0\] \('left'\).ring: a ring acts between an outer ring"):
        load_model(_write(tmp_path, no_support))
    with pytest.raises(ModelFileError, match="not valid TOML"):
        load_model(_write(tmp_path, "name = [unclosed"))
    with pytest.raises(ModelFileError, match="no such model file"):
        load_model(tmp_path / "missing.toml")
    # a file that extends another keeps its shafts: new ones would leave its bearings on other nodes
    (tmp_path / "base.toml").write_text(_GOOD)
    shafts = _GOOD[_GOOD.index("[[shafts]]") : _GOOD.index("[[bearings]]")]
    with pytest.raises(ModelFileError, match="shafts: a file that extends another keeps its shafts"):
        load_model(
            _write(
                tmp_path,
                'extends = "base.toml"\n[materials.tube]\nyoungs_modulus_pa = 7e10\n'
                "density_kg_m3 = 2800.0\npoisson = 0.3\n" + shafts,
            )
        )
    # two names whose DOFs would be the same
    twins = _GOOD.replace('name = "left"', 'name = "end 1"', 1).replace('name = "right"', 'name = "end_1"', 1)
    with pytest.raises(ModelFileError, match=r"bearings: \['end 1', 'end_1'\] differ only in characters"):
        load_model(_write(tmp_path, twins))
    # a non-monotone speed table
    bad = (
        'extends = "base.toml"\n[[bearings]]\nname = "extra"\nnode = 10\n'
        "linear = { kxx = [1e6, 2e6], speeds_rad_s = [10.0, 5.0] }\n"
    )
    with pytest.raises(ModelFileError, match=r"bearings\[2\] \('extra'\).linear.speeds_rad_s: speeds must increase"):
        load_model(_write(tmp_path, bad))


def test_parameters_for_a_model_must_mirror_it():
    """A RotorParams naming a model but keeping the paper's node count (not bound) is refused: its midspan node
    and time step would be the paper's, not the model's."""
    p = RotorParams.preset("paper")
    p.model = "tail-rotor-driveline"
    with pytest.raises(ModelError, match="clearance_m = 2e-05 but model 'tail-rotor-driveline' has 1e-05"):
        p.check()
    bind_model(p, "tail-rotor-driveline")
    p.check()


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "rotor_core", *args], capture_output=True, text=True, timeout=300)


def test_modes_and_simulate_take_a_model_and_name_it():
    r = _cli("modes", "--model", str(ROSS / "rotor_example.toml"), "--speed-rpm", "0", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    f = np.array(out["frequencies_hz"])
    assert np.all(np.diff(f) >= 0) and len(out["damping_ratios"]) == len(f)
    ref = json.loads((ROSS / "rotor_example_modes.json").read_text())["damped_natural_frequencies_rad_s"]["0.0"]
    np.testing.assert_allclose(f[: len(ref)] * 2 * np.pi, ref, rtol=1e-8)
    assert out["rotor_model"]["digest"] == read_ross(ROSS / "rotor_example.toml").digest()
    assert out["n_dof"] == 28 and [b["law"] for b in out["bearings"]] == ["linear", "linear"]
    r = _cli(
        "simulate",
        "--model",
        "tail-rotor-driveline",
        "--speed-rpm",
        "4500",
        "--duration",
        "0.05",
        "--discard",
        "0.05",
        "--json",
    )
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["rotor_model"]["name"] == "tail-rotor drive line" and out["n_dof"] == 164
    assert [b["name"] for b in out["bearings"]] == [f"hanger {k}" for k in range(1, 6)]


def test_a_paper_knob_beside_a_model_is_refused_in_one_line():
    r = _cli("modes", "--model", "tail-rotor-driveline", "--eta", "0.3")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        "error: --eta: describes the paper's machine; with --model tail-rotor-driveline the model file "
        "gives it (edit the file, or write one that extends it)"
    ]
    r = _cli("modes", "--model", "no/such/file.toml")
    assert r.returncode == 2 and "does not exist" in r.stderr
    # a model without supports cannot be shaken, and a linear one has nothing for the harmonic balance
    example = str(ROSS / "rotor_example.toml")
    r = _cli("simulate", "--model", example, "--amplitude", "1e-4", "--f-base", "50", "--duration", "0.1")
    assert r.returncode == 2 and "has no supports, and the foundation moves the rotor only through" in r.stderr
    r = _cli("frc", "--model", example, "--speed-rpm", "2000:3000:3", "--unbalance", "1e-4", "--no-progress")
    assert r.returncode == 2 and "no nonlinear bearing to condense onto" in r.stderr


def test_on_the_drive_line_the_harmonic_balance_and_time_integration_agree():
    """Two solvers, one model: the drive line at 4500 rpm with its unbalance, shaken at 0.1 mm, 90 Hz: the
    harmonic balance (condensed onto all five bearings) and a settled Newmark run give the centre hanger node's
    p-p and its 90 Hz line within 2 % (x within 3 %). Measured: HB 318.9 um p-p y and 152.6 um at 90 Hz, Newmark
    314.6 and 150.2 um (step-converged): the harmonic balance's truncation, which closes slowly with f_base's
    order (12: 317.6 um; a finer grid and more f_vc or f_rot harmonics change nothing), as the interior hangers'
    contact opens and closes each cycle (docs/models.md). A bearing left out of the condensation, a station's
    bodies out of order or a support not shaken moves either by far more."""
    from rotor_core.analysis import steady_state
    from rotor_core.frequency.harmonic_balance import HarmonicBalance
    from rotor_core.simulate import Simulation

    p = bind_model(RotorParams.preset("paper"), "tail-rotor-driveline")
    p.param.update(speed_rpm=4500.0, base_amplitude_m=1e-4, base_frequency_hz=90.0)
    hb = HarmonicBalance(p)
    sol = hb.solve(hb.linear_parts())
    assert sol.converged
    st = steady_state(Simulation(p).run(duration_s=0.6))
    assert st.settled
    pp_x, pp_y = sol.pp()
    assert pp_y == pytest.approx(st.pp_y_m, rel=0.02)
    assert pp_x == pytest.approx(st.pp_x_m, rel=0.03)
    line = next(t for t in sol.tones() if t["k"] == {"f_base": 1, "f_vc": 0, "f_rot": 0})
    assert line["amplitude_y_m"] == pytest.approx(st.spectrum.line("y", 90.0), rel=0.02)


def test_a_bearing_law_added_from_this_file_reads_builds_and_checks_itself(tmp_path):
    """A law registered here (an isotropic spring, its own table and check), with no package file edited: a
    model file that extends ROSS's example with both bearings as this law gives the modes of the same springs
    as linear bearings, and the law's own check refuses a bad value naming the entry."""
    from dataclasses import dataclass

    from rotor_core.elements.bearing_laws import BEARING_LAWS, BearingLaw, register_bearing_law
    from rotor_core.elements.linear_bearing import LinearBearing
    from rotor_core.model.fields import keys, num

    @dataclass(frozen=True)
    class IsotropicSpringLaw:
        stiffness_n_m: float
        kind: str = "isotropic_spring"

        def check(self, where, station):
            if not self.stiffness_n_m > 0:
                raise ModelFileError(f"{where}.stiffness_n_m: a spring must be stiff, got {self.stiffness_n_m!r}")

    def read(where, table):
        keys(where, table, {"stiffness_n_m"}, {"stiffness_n_m"})
        return IsotropicSpringLaw(num(where, table, "stiffness_n_m"))

    def make(law, station, key, coefficient_speed_rad_s, below):
        k = np.eye(2) * law.stiffness_n_m
        return LinearBearing(station.node, k, np.zeros((2, 2)), key, station.outer_ring_mass_kg, below)

    register_bearing_law(BearingLaw("isotropic_spring", read, make))
    try:
        text = f'extends = "{ROSS / "rotor_example.toml"}"\n'
        for name, node in (("Bearing 0", 0), ("Bearing 1", 6)):
            text += f'[[bearings]]\nname = "{name}"\nnode = {node}\nisotropic_spring = {{ stiffness_n_m = 1e6 }}\n'
        springs = load_model(_write(tmp_path, text))
        linear = load_model(
            _write(tmp_path, text.replace("isotropic_spring = { stiffness_n_m = 1e6 }", "linear = { kxx = 1e6 }"))
        )
        np.testing.assert_allclose(
            model_modes(springs, 3000.0).frequencies_hz[:8], model_modes(linear, 3000.0).frequencies_hz[:8], rtol=1e-12
        )
        with pytest.raises(
            ModelFileError, match=r"bearings\[0\] \('Bearing 0'\).isotropic_spring.stiffness_n_m: a spring"
        ):
            load_model(_write(tmp_path, text.replace("stiffness_n_m = 1e6", "stiffness_n_m = -1e6", 1)))
    finally:
        BEARING_LAWS.pop("isotropic_spring")


@pytest.mark.parametrize(
    "spec",
    [
        "tail-rotor-driveline",
        str(MODELS / "ross_with_hertz.toml"),
        str(ROSS / "rotor_tapered.toml"),  # linear laws tabulated against speed (pchip and linear), a seal
        str(ROSS / "rotor_hutchinson.toml"),  # cross-coupled coefficients
    ],
)
def test_stations_written_back_as_a_file_read_as_the_same_stations(spec, tmp_path):
    """The dashboard's edits are model files that extend the edited one (`model/writer.py`): every station
    written whole and read back must be the same station, every law's field and table kept (a dropped cage
    angle, a speed table written as a number or a lost interpolation rule would change a run silently); a
    built-in is extended by its name."""
    from rotor_core.model.resolve import model_path
    from rotor_core.model.writer import extension_text

    base = load_model(model_path(spec))
    extends = spec if spec == "tail-rotor-driveline" else str(Path(spec).resolve())
    path = tmp_path / "copy.toml"
    path.write_text(extension_text(extends, f"{base.name}, copied", list(base.bearings)))
    copy = load_model(path)
    assert copy.bearings == base.bearings and copy.shafts == base.shafts and copy.disks == base.disks
    assert copy.name == f"{base.name}, copied"


_RIGID = """
name = "tube on rigid bearings"
gravity_m_s2 = 0.0
[materials.steel]
youngs_modulus_pa = 2.1e11
density_kg_m3 = 7800
poisson = 0.3
[[shafts]]
name = "tube"
[[shafts.sections]]
length_m = 1.0
outer_diameter_m = 0.05
inner_diameter_m = 0.04
material = "steel"
n_elements = 20
[[bearings]]
name = "left"
node = 0
rigid = {RIGID}
[[bearings]]
name = "right"
node = 20
rigid = {RIGID}
"""


def test_a_tube_on_rigid_bearings_is_pinned_pinned(tmp_path):
    """`rigid = {}` bearings at both ends of a 50/40 mm steel tube, 1 m: its first bending frequency is the
    pinned-pinned Euler-Bernoulli one lowered by Timoshenko's first-order shear and rotary-inertia correction,
    f1 = f_EB (1 - (pi r_g / L)^2 (1 + E / (kappa G)) / 2) with Cowper's kappa for a hollow circle (to 0.05 %),
    and a penalty a hundred times stiffer moves it by less than 1e-4 (the rigid law's stated claim)."""
    E, rho, nu, L, D, d = 2.1e11, 7800.0, 0.3, 1.0, 0.05, 0.04
    inertia, area = np.pi / 64 * (D**4 - d**4), np.pi / 4 * (D**2 - d**2)
    f_eb = (np.pi / L) ** 2 * np.sqrt(E * inertia / (rho * area)) / (2 * np.pi)
    m2 = (d / D) ** 2
    kappa = 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
    shear = E / (kappa * E / (2 * (1 + nu)))
    f_timoshenko = f_eb * (1 - (np.pi**2 * inertia / area / L**2) * (1 + shear) / 2)
    freqs = {}
    for label, table in (("default", "{}"), ("stiffer", "{ stiffness_n_m = 1e14 }")):
        path = tmp_path / f"{label}.toml"
        path.write_text(_RIGID.replace("{RIGID}", table))
        freqs[label] = model_modes(load_model(path), 0.0).frequencies_hz
    f1 = freqs["default"][0]
    assert f1 == pytest.approx(f_timoshenko, rel=5e-4) and f1 < f_eb
    assert freqs["default"][1] == pytest.approx(f1, rel=1e-9)  # isotropic: the pair
    assert abs(freqs["stiffer"][0] - f1) < 1e-4 * f1
    with pytest.raises(ModelFileError, match=r"rigid.stiffness_n_m"):
        bad = tmp_path / "bad.toml"
        bad.write_text(_RIGID.replace("{RIGID}", "{ stiffness_n_m = -1.0 }"))
        load_model(bad)


def test_a_ball_bearing_given_by_its_ball_and_pitch_diameters_has_the_outer_race_ball_pass_ratio():
    """B_N from ball and pitch diameters is the outer-race ball-pass ratio of bearing kinematics,
    N / 2 (1 - d / D) at zero contact angle (8 balls, d / D = 0.2: the paper's 3.2), the same as from the race
    radii (D - d) / 2 and (D + d) / 2; mixing two ways, or a ball wider than its pitch circle, is refused."""
    from rotor_core.elements.ball_bearing import read_law

    base = dict(n_balls=8, clearance_m=2e-5, contact_stiffness_n_m15=7e9, damping_ns_m=300.0)
    by_diameters = read_law("ball", dict(base, ball_diameter_m=0.01, pitch_diameter_m=0.05))
    by_radii = read_law("ball", dict(base, inner_race_radius_m=0.02, outer_race_radius_m=0.03))
    assert by_diameters.b_n == pytest.approx(3.2, rel=1e-12) and by_radii.b_n == pytest.approx(3.2, rel=1e-12)
    with pytest.raises(ModelFileError, match="give one of b_n"):
        read_law("ball", dict(base, b_n=3.2, ball_diameter_m=0.01, pitch_diameter_m=0.05))
    with pytest.raises(ModelFileError, match="give one of b_n"):
        read_law("ball", dict(base, ball_diameter_m=0.01))
    with pytest.raises(ModelFileError, match="not below the pitch diameter"):
        read_law("ball", dict(base, ball_diameter_m=0.06, pitch_diameter_m=0.05))


def test_a_disk_given_by_its_geometry_has_a_cylinders_mass_and_inertias(tmp_path):
    """A disk by outer and inner diameter, width and material: a solid one has a solid cylinder's textbook mass
    rho pi r^2 w, I_p = m r^2 / 2 and I_d = m (3 r^2 + w^2) / 12; a thin ring's I_p tends to m R^2 (a
    diameter taken for a radius, a missing width term or a hollow disk's bore ignored would show)."""
    rho = 7850.0
    disks = """
[[disks]]
name = "solid"
node = 10
outer_diameter_m = 0.2
width_m = 0.03
material = "tube"
[[disks]]
name = "ring"
node = 12
outer_diameter_m = 0.2
inner_diameter_m = 0.198
width_m = 0.001
material = "tube"
"""
    path = tmp_path / "disks.toml"
    path.write_text(_GOOD.replace("density_kg_m3 = 2800.0", f"density_kg_m3 = {rho}") + disks)
    model = load_model(path)
    solid, ring = model.disks
    r, w = 0.1, 0.03
    m = rho * np.pi * r**2 * w
    assert solid.mass_kg == pytest.approx(m, rel=1e-12)
    assert solid.polar_inertia_kgm2 == pytest.approx(m * r**2 / 2, rel=1e-12)
    assert solid.diametral_inertia_kgm2 == pytest.approx(m * (3 * r**2 + w**2) / 12, rel=1e-12)
    assert ring.polar_inertia_kgm2 == pytest.approx(ring.mass_kg * r**2, rel=0.011)
    with pytest.raises(ModelFileError, match="not both"):
        path.write_text(_GOOD + disks.replace("width_m = 0.03", "width_m = 0.03\nmass_kg = 1.0"))
        load_model(path)


def _jeffcott(density: float) -> str:
    return disk_on_shaft(density_kg_m3=density, name="light-jeffcott")


def test_a_light_jeffcott_shaft_on_penalty_bearings_keeps_its_bending_mode_and_says_it_is_ill_conditioned(tmp_path):
    """A 10 kg disk at the middle of a 12 mm, 0.6 m shaft of density 1 kg/m^3 on the default 1e12 N/m rigid
    bearings: the Jeffcott closed form sqrt(48 E I / L^3 / m) gives 10.70 Hz, while the eigenvalues span 1.6e7x
    (the penalty against the light shaft). Before, |lambda| under 1e-7 of the largest was called rigid and the
    mode was listed as 0.00 Hz "rigid"; a rigid mode is now one that strains nothing. Catches: the magnitude
    test back, the conditioning and unit warnings dropped."""
    from rotor_core.modal import modes_at

    path = tmp_path / "jeffcott.toml"
    path.write_text(_jeffcott(1.0))
    system = build_model_system(load_model(path))
    m = modes_at(system, 1000.0)
    E, d, L = 2.0e11, 0.012, 0.6
    exact_hz = np.sqrt(48 * E * np.pi * d**4 / 64 / L**3 / 10.0) / (2 * np.pi)
    assert "rigid" not in m.whirl
    assert m.frequencies_hz[0] == pytest.approx(exact_hz, rel=2e-3)
    assert any("spans" in w for w in m.warnings)
    proc = subprocess.run(
        [sys.executable, "-m", "rotor_core", "modes", "--model", str(path)], capture_output=True, text=True
    )
    assert proc.returncode == 0
    assert "density_kg_m3 = 1 is outside" in proc.stderr and "spans" in proc.stderr
    assert proc.stdout.splitlines()[2].split()[1] == f"{exact_hz:.2f}"


def test_overdamped_roots_come_after_the_vibration_modes_and_whirl_at_rest_is_standstill(tmp_path):
    """The same rotor in steel with stiffness-proportional damping beta = 1e-4 s: every mode above
    2 / beta = 2e4 rad/s is overdamped. The vibration modes are listed first (before, the overdamped roots'
    0 Hz came first and filled the 16 printed rows), the overdamped ones after with their decay rates; at 0 rpm
    no vibration mode is called forward or backward. Catches: the old frequency-first order, whirl guessed at
    rest."""
    from rotor_core.modal import modes_at

    path = tmp_path / "jeffcott.toml"
    path.write_text(_jeffcott(7850.0) + '[damping]\nkind = "rayleigh"\nbeta_s = 1e-4\n')
    system = build_model_system(load_model(path))
    for rpm in (0.0, 3000.0):
        m = modes_at(system, rpm)
        kinds = ["vib" if w not in ("overdamped", "rigid", "relaxation") else w for w in m.whirl]
        assert "overdamped" in kinds
        first_over = kinds.index("overdamped")
        assert set(kinds[:first_over]) == {"vib"} and set(kinds[first_over:]) == {"overdamped"}
        over = np.array([lam for lam, k in zip(m.eigenvalues, kinds) if k != "vib"])
        assert np.all(np.abs(over.real) > 0.99 * np.abs(over))  # at or past critical damping
        vib = [w for w, k in zip(m.whirl, kinds) if k == "vib"]
        assert (set(vib) == {"standstill"}) if rpm == 0.0 else ("standstill" not in vib)


def test_a_model_without_ball_bearings_has_no_vc_line():
    """VC vibration comes from a ball bearing's cage: a rigid- or linear-bearing model's Campbell diagram has
    1X crossings only (before: the paper's geometric B_N 3.085 drew a VC line and listed its criticals)."""
    from rotor_core.studies.engine import run_to_end, study_spec

    p = bind_model(RotorParams(), str(MODELS / "linear_on_supports.toml"))
    result = run_to_end(p, study_spec("campbell", 0.0, 20000.0, 5, n_modes=4))
    assert result["meta"]["b_n"] is None
    assert {c["line"] for c in result["meta"]["crossings"]} == {"1X"}
