"""Every value that cannot run is refused before any work, in the CLI (exit 2, one line naming the input) and in
the dashboard (the box goes back, the reason is shown). The list is generated from the parameters' own
declarations (below, above, not finite, not a number) plus the inputs that only the commands take."""

import math

import param
import pytest

from rotor_core import RotorParams
from rotor_core.cli import main


class WorkStarted(Exception):
    pass


@pytest.fixture
def no_work(monkeypatch):
    """Any time step or sweep case taken means the input got through: fail loudly."""
    import importlib

    from rotor_core.simulate import Simulation

    def refuse(*a, **k):
        raise WorkStarted()

    monkeypatch.setattr(Simulation, "advance", refuse)
    # both imported before either is patched: rotor_core.studies.paper binds sweep's map_cases at its import, and
    # imported after sweep's was patched it would keep the patch as its "original" (restored to it after the
    # test: a later study in the same process then "started work" at once)
    modules = [importlib.import_module(m) for m in ("rotor_core.sweep", "rotor_core.studies.paper")]
    for module in modules:
        monkeypatch.setattr(module, "map_cases", refuse)


def _numeric_params():
    out = []
    for name, par in RotorParams.param.objects().items():
        if name == "name" or not isinstance(par, param.Number) or par.bounds is None:
            continue
        lo, hi = par.bounds
        step = 1 if isinstance(par, param.Integer) else None
        if lo is not None:
            out.append((name, lo - (step or max(abs(lo) * 0.5, 1e-12))))
        if hi is not None:
            out.append((name, hi + (step or max(abs(hi) * 0.5, 1e-12))))
        out += [(name, "nan"), (name, "inf"), (name, "-inf"), (name, "twelve")]
    return out


PARAM_CASES = _numeric_params()

COMMAND_CASES = [
    # cross-parameter: each value in range, the model not runnable
    ["simulate", "--set", "newmark_beta=0"],
    ["simulate", "--set", "newmark_beta=0.1"],
    ["simulate", "--set", "newmark_gamma=0.9"],
    ["simulate", "--set", "rayleigh_xi2=0.5"],
    ["simulate", "--set", "rayleigh_xi1=0.3"],
    ["simulate", "--set", "dt_s=0.01"],
    ["simulate", "--set", "inner_radius_m=0.095"],
    ["simulate", "--set", "unbalance_node=25"],
    ["simulate", "--set", "contact_stiffness=1e6"],
    ["simulate", "--set", "divergence_clearances=1"],
    ["simulate", "--set", "divergence_limit_m=5e-5"],
    ["simulate", "--set", "support_stiffness_y=1"],
    ["simulate", "--set", "outer_radius_m=1.0"],
    # cost: estimated above 2e8 steps without --yes
    ["simulate", "--dt", "1e-9"],
    ["simulate", "--set", "max_dt_s=1e-9", "--speed-rpm", "0"],
    ["simulate", "--duration", "1000", "--f-base", "5000", "--amplitude", "1e-4"],
    ["runup", "--alpha", "1e-3"],
    ["runup", "--alpha", "0"],
    ["runup", "--alpha", "-5"],
    ["runup", "--to-rpm", "100", "--from-rpm", "200"],
    ["runup", "--window", "0"],
    ["runup", "--window", "nan"],
    ["sweep", "--f-base", "10:300:100000"],
    ["sweep", "--f-base", "inf:300:2"],
    ["sweep", "--f-base", "10,nan"],
    ["sweep", "--f-base", "10:300:0"],
    ["sweep", "--f-base", "10:300"],
    ["sweep", "--f-base", "-5,10"],
    ["sweep", "--amplitude", "1"],
    ["sweep", "--ring", "rubber"],
    ["sweep", "--set", "no_such=1"],
    ["sweep", "--set", "n_elements=2.5,4"],
    ["sweep"],
    ["sweep", "--f-base", "10,20", "--workers", "0"],
    ["sweep", "--f-base", "10,20", "--duration", "0"],
    ["sweep", "--f-base", "10,20", "--scheduler", "tcp://127.0.0.1:1"],
    ["sweep", "--f-base", "10,20", "--scheduler", "not an address"],
    # outputs checked before the run
    ["simulate", "--out", "/no/such/folder/x.npz"],
    ["simulate", "--out", "x.txt"],
    ["simulate", "--report", "/no/such/folder/x.html"],
    ["simulate", "--report", "/proc/x.html"],
    ["simulate", "--report", "x.pdf"],
    ["runup", "--out", "/no/such/folder/x.npz"],
    ["sweep", "--f-base", "10,20", "--out", "/no/such/x.npz"],
    ["reproduce", "--out", "/proc/report"],
    ["reproduce", "--out", "/tmp", "--only", "fig99"],
    ["reproduce", "--out", "/tmp", "--workers", "-1"],
    # command inputs
    ["simulate", "--node", "99"],
    ["simulate", "--node", "-1"],
    ["simulate", "--node", "left"],
    ["simulate", "--duration", "-1"],
    ["simulate", "--duration", "nan"],
    ["simulate", "--discard", "-1"],
    ["simulate", "--discard", "soon"],
    ["simulate", "--speed-rpm", "abc"],
    ["simulate", "--speed-rpm", "-1"],
    ["simulate", "--f-base", "inf"],
    ["simulate", "--amplitude", "nan"],
    ["simulate", "--ring", "rubber"],
    ["simulate", "--direction", "z"],
    ["simulate", "--preset", "nope"],
    ["simulate", "--elements", "1"],
    ["simulate", "--elements", "2.5"],
    ["simulate", "--set", "b_n"],
    ["simulate", "--set", "=3"],
    ["simulate", "--set", "ring_model=rubber"],
    ["simulate", "--set", "n_elements=4.5"],
    ["simulate", "--unknown-flag"],
    ["modes", "--end-stiffness", "-1"],
    ["modes", "--end-stiffness", "inf"],
    ["campbell", "--points", "0"],
    ["nonsense-command"],
    # inputs that ran for ever or misled (issue 17)
    ["simulate", "--duration", "1e-6", "--discard", "0"],
    ["runup", "--window", "1e-9"],
    ["frc", "--amplitude", "2e-4", "--unbalance", "1e-5", "--harmonics", "32", "--f-base", "10:300:3"],
    ["modes", "--shaft-only", "--end-stiffness", "1e300"],
]


def _run(argv, capsys):
    rc = main(argv)
    err = capsys.readouterr().err.strip()
    return rc, err


@pytest.mark.parametrize("name,value", PARAM_CASES, ids=[f"{n}={v}" for n, v in PARAM_CASES])
def test_cli_refuses_every_out_of_range_parameter(name, value, capsys, no_work):
    text = f"{value:.17g}" if isinstance(value, float) and math.isfinite(value) else str(value)
    rc, err = _run(["simulate", "--set", f"{name}={text}"], capsys)
    assert rc == 2, err
    assert err.startswith("error: ") and "\n" not in err and name in err


@pytest.mark.parametrize("argv", COMMAND_CASES, ids=[" ".join(a) for a in COMMAND_CASES])
def test_cli_refuses_inputs_that_cannot_run_before_any_work(argv, capsys, no_work):
    rc, err = _run(argv, capsys)
    assert rc == 2, err
    assert err.startswith("error: ") and "\n" not in err and "Traceback" not in err


def test_the_list_is_long():
    assert len(PARAM_CASES) + len(COMMAND_CASES) + len(DASHBOARD_CASES) >= 150


# ---------------------------------------------------------------------------------------------- dashboard
DASHBOARD_CASES = [
    (name, float(value) if isinstance(value, str) and value != "twelve" else value)
    for name, value in PARAM_CASES
    if value != "twelve"
] + [
    ("newmark_beta", 0.0),
    ("rayleigh_xi2", 0.5),
    ("dt_s", 0.01),
    ("dt_s", 1e-9),  # cost above the dashboard's cap
    ("inner_radius_m", 0.095),
    ("unbalance_node", 25),
]


@pytest.fixture(scope="module")
def session():
    pytest.importorskip("panel")
    from rotor_dashboard.session import DashboardSession

    s = DashboardSession(start_worker=False)
    yield s
    s.close()


@pytest.mark.parametrize("name,value", DASHBOARD_CASES, ids=[f"{n}={v}" for n, v in DASHBOARD_CASES])
def test_dashboard_refuses_values_that_cannot_run(session, name, value):
    before = getattr(session.rotor, name)
    reason = session.set_value(name, value)
    assert reason and name in reason and session.input_error == reason
    assert getattr(session.rotor, name) == before and session.job == 0  # unchanged, nothing started


def test_a_refused_box_goes_back_and_says_why(session):
    """Typed into the advanced box (display units: the clearance in um): 2000 um (above 1 mm) is refused, the box
    shows the value in force again and the message names the parameter; 30 um is taken (as 3e-5 m)."""
    from rotor_dashboard.views import ParameterPanel

    panel = ParameterPanel(session)
    box = panel.inputs["clearance_m"].widget
    assert box.value == pytest.approx(20.0)  # um
    box.value = 2000.0
    assert box.value == pytest.approx(20.0) and session.rotor.clearance_m == pytest.approx(20e-6)
    assert "clearance_m" in session.input_error and panel.input_alert.visible
    box.value = 30.0
    assert session.rotor.clearance_m == pytest.approx(30e-6) and session.input_error == ""
    beta = panel.inputs["newmark_beta"].widget
    beta.value = 0.0
    assert beta.value == 0.25 and "unconditionally stable" in session.input_error
    bn = panel.inputs["b_n"].widget
    bn.value = "three"
    assert bn.value == "3.2" and "b_n" in session.input_error
    bn.value = ""
    assert session.rotor.b_n is None
    session.rotor.param.update(clearance_m=20e-6, b_n=3.2)
    assert box.value == pytest.approx(20.0) and bn.value == "3.2"  # boxes follow changes made elsewhere


@pytest.mark.parametrize(
    "text",
    ["{", "[1, 2]", '{"nope": 1}', '{"speed_rpm": -5}', '{"speed_rpm": "fast"}', '{"newmark_beta": 0}', ""],
)
def test_a_bad_parameters_file_is_refused(text, tmp_path, capsys, no_work):
    f = tmp_path / "p.json"
    f.write_text(text)
    rc, err = _run(["simulate", "--params", str(f)], capsys)
    assert rc == 2 and err.startswith("error: --params") and "\n" not in err, err


def test_saved_parameters_come_back_exactly(tmp_path, capsys):
    """The JSON the dashboard downloads (RotorParams.to_json) is what --params reads: every value identical."""
    p = RotorParams.preset("passive", speed_rpm=3333.0, base_frequency_hz=77.0, clearance_m=25e-6)
    assert RotorParams.from_json(p.to_json()).values() == p.values()
    f = tmp_path / "p.json"
    f.write_text(p.to_json())
    assert main(["statics", "--params", str(f), "--json"]) == 0


# ---------------------------------------------------------------------------------------------- files and pipes
@pytest.fixture
def odd_files(tmp_path):
    """A FIFO, a symlink to a file that must not be overwritten, and parameters files that must be refused."""
    import json
    import os

    fifo = tmp_path / "fifo.npz"
    os.mkfifo(fifo)
    target = tmp_path / "precious.npz"
    target.write_bytes(b"keep me")
    (tmp_path / "link.npz").symlink_to(target)
    files = {
        "bool": {"speed_rpm": True},
        "deep": "[" * 100000,
        "keys": {f"k{i}": 1 for i in range(50000)},
        "big": {"speed_rpm": 1.0, "pad": "x" * 1_100_000},
    }
    for name, content in files.items():
        (tmp_path / f"{name}.json").write_text(content if isinstance(content, str) else json.dumps(content))
    return tmp_path


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--out", ""],
        ["simulate", "--out", "{d}/fifo.npz"],
        ["simulate", "--out", "{d}/link.npz"],
        ["simulate", "--params", "{d}/fifo.npz"],
        ["simulate", "--params", "/dev/zero"],
        ["simulate", "--params", "{d}/bool.json"],
        ["simulate", "--params", "{d}/deep.json"],
        ["simulate", "--params", "{d}/keys.json"],
        ["simulate", "--params", "{d}/big.json"],
    ],
    ids=[
        "out-empty",
        "out-fifo",
        "out-symlink",
        "params-fifo",
        "params-dev-zero",
        "params-bool",
        "params-deep",
        "params-50k-keys",
        "params-1MB",
    ],
)
def test_files_that_would_hang_or_mislead_are_refused_in_one_short_line(argv, odd_files, capsys, no_work):
    rc, err = _run([a.format(d=odd_files) for a in argv], capsys)
    assert rc == 2, err
    assert err.startswith("error: ") and "\n" not in err and len(err) < 400, err
    assert (odd_files / "precious.npz").read_bytes() == b"keep me"


def test_a_ctrl_c_inside_the_kernel_is_recognised_through_its_wrapping():
    from rotor_core.interrupts import interrupted

    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as inner:
            raise SystemError("CPUDispatcher(<function run_steps>) returned a result with an exception set") from inner
    except SystemError as e:
        assert interrupted(e)
    assert not interrupted(SystemError("a real failure")) and not interrupted(None)
