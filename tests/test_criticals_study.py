"""The critical speeds as a study kind (issue 38 item 1's page view): on a Jeffcott rotor (a 10 kg disk at
midspan of a massless shaft on rigid bearings, 2 % damping) its critical is the closed form sqrt(48 E I / L^3 /
m), its AF 1 / (2 zeta), the Bode phase lag passes 90 degrees there and tends to 180, and the amplitude far above
tends to the mass centre's eccentricity U / m (times r^2 / (r^2 - 1)); the kind's rows are the ``criticals``
command's."""

import contextlib
import io
import json
import math

import numpy as np
import pytest
from rotors import disk_on_shaft

from rotor_core import RotorParams
from rotor_core.cli.main import main
from rotor_core.model.resolve import bind_model
from rotor_core.studies import run_to_end, study_spec

E, D, L, M, ZETA, U = 2.0e11, 0.012, 0.6, 10.0, 0.02, 1e-4


@pytest.fixture(scope="module")
def jeffcott(tmp_path_factory):
    path = tmp_path_factory.mktemp("jeffcott") / "jeffcott.toml"
    path.write_text(
        disk_on_shaft(tail=f'[damping]\nkind = "rayleigh_ratios"\nxi = [{ZETA}, {ZETA}]\nat_hz = [10.0, 11.0]\n')
    )
    p = bind_model(RotorParams.preset("paper"), str(path))
    spec = study_spec("criticals", start=500.0, stop=800.0, n=400, to_rpm=7000.0, unbalance_kgm=U, node=3)
    return path, run_to_end(p, spec)


def test_the_jeffcott_critical_its_af_and_its_bode_and_polar_plots(jeffcott):
    _, result = jeffcott
    k = 48 * E * (math.pi * D**4 / 64) / L**3
    critical_rpm = math.sqrt(k / M) * 60 / (2 * math.pi)
    (row,) = result["rows"]
    assert row["whirl"] == "forward" and row["speed_rpm"] == pytest.approx(critical_rpm, rel=2e-3)
    assert row["amplification_factor"] == pytest.approx(1 / (2 * ZETA), rel=0.02)
    bode = result["meta"]["bode"]
    s, semi = np.array(bode["speed_rpm"]), np.array(bode["semi_major_m"])
    lag = np.array(bode["phase_x_deg"])
    assert np.interp(90.0, lag, s) == pytest.approx(critical_rpm, rel=0.01)  # lag rises through 90 at resonance
    assert lag[0] < 10 and lag[-1] > 175
    r = s[-1] / critical_rpm
    assert semi[-1] == pytest.approx(U / M * r**2 / math.sqrt((1 - r**2) ** 2 + (2 * ZETA * r) ** 2), rel=5e-3)
    # the polar plot is the same response: its angle is the Bode lag (mod 360), its radius the x amplitude
    x = np.array(bode["x_re_m"]) + 1j * np.array(bode["x_im_m"])
    np.testing.assert_allclose(np.abs(x), bode["amp_x_m"], rtol=1e-12)
    wrapped = (np.degrees(-np.angle(x)) - lag + 180.0) % 360.0 - 180.0
    assert np.max(np.abs(wrapped)) < 1e-6


def test_the_kind_is_the_criticals_command(jeffcott):
    path, result = jeffcott
    out = io.StringIO()
    argv = ["criticals", "--model", str(path), "--band", "500:800", "--to-rpm", "7000", "--unbalance", str(U)]
    with contextlib.redirect_stdout(out):
        assert main([*argv, "--json"]) == 0
    rows = json.loads(out.getvalue())["criticals"]
    assert len(rows) == len(result["rows"])
    for theirs, mine in zip(rows, result["rows"]):
        assert set(theirs) == set(mine)
        for key, value in mine.items():  # to 1e-9: the eigensolver's threads round differently from call to call
            if isinstance(value, float):
                assert theirs[key] == pytest.approx(value, rel=1e-9), key
            else:
                assert theirs[key] == json.loads(json.dumps(value)), key


def test_planar_modes_of_anisotropic_bearings_are_split_criticals():
    """The paper's machine (passive ring): its gravity-loaded ball bearings are stiffer vertically, so its first
    bending modes are planar (no forward or backward whirl) at two frequencies; a rotating unbalance drives each
    through its forward half, so each is a critical (the split criticals), each at its own frequency x 60."""
    from rotor_core.assembly import build_system
    from rotor_core.frequency.unbalance_response import critical_speeds

    p = RotorParams.preset("passive")
    rows = critical_speeds(p, build_system(p), (3800.0, 4600.0), 5000.0)["criticals"]
    assert [r["whirl"] for r in rows] == ["planar", "planar"]
    for r in rows:
        assert r["speed_rpm"] == pytest.approx(60 * r["mode_hz"], rel=0.01)
        assert r["amplification_factor"] == pytest.approx(1 / (2 * r["damping_ratio"]), rel=0.25)
    assert 3000 < rows[0]["speed_rpm"] < 3800 < rows[1]["speed_rpm"] < 4600
