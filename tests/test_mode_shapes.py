"""Mode shapes (issue 38 item 2, command line): the deflected shape along the shaft and where the strain energy
is, held to closed forms."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from rotor_core.analysis.mode_shapes import mode_shape
from rotor_core.assembly import build_system
from rotor_core.modal import linearise, modes_at
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from tests.rotors import disk_on_shaft


def _first_shape(tmp_path, E, k):
    path = tmp_path / f"m_{E}_{k}.toml"
    path.write_text(disk_on_shaft(youngs_modulus_pa=E, bearing=f"linear = {{ kxx = {k!r}, kyy = {k!r} }}"))
    p = bind_model(RotorParams(), str(path))
    s = build_system(p)
    lin = linearise(s)
    m = modes_at(s, 1000.0, lin)
    return mode_shape(s, lin, m, 0), path


def test_a_light_shaft_bends_in_its_static_deflection_shape_and_a_stiff_one_rocks_on_its_bearings(tmp_path):
    """A 10 kg disk at mid-span of a light shaft on stiff bearings: the first mode is the static deflection under a
    mid-span load, z (3 L^2 - 4 z^2) / L^3 (0.481 and 0.852 at L/6 and L/3), within 1e-3, nearly all its strain
    energy in the shaft; the same disk on a shaft 1e4 times stiffer on soft bearings (1e3 N/m) moves as a rigid
    body: its orbit the same size at every node (1e-3) and its energy in the two bearings, half each. Catches:
    shapes normalised on the wrong component, energy shares from the mass matrix, the bearings' part dropped."""
    shape, path = _first_shape(tmp_path, 2.0e11, 1e9)
    a = np.array(shape["semi_major"])
    assert a[3] == pytest.approx(1.0)
    assert a[1] == pytest.approx(26 / 54, abs=1e-3) and a[2] == pytest.approx(23 / 27, abs=1e-3)
    assert shape["strain_energy_share"]["rotor"] > 0.999
    rigid, _ = _first_shape(tmp_path, 2.0e15, 1e3)
    assert np.allclose(rigid["semi_major"], 1.0, atol=1e-3)
    shares = rigid["strain_energy_share"]
    bearings = [v for k, v in shares.items() if k.startswith("bearing at")]
    assert len(bearings) == 2 and all(v == pytest.approx(0.5, abs=1e-3) for v in bearings)
    proc = subprocess.run(
        [sys.executable, "-m", "rotor_core", "modes", "--model", str(path), "--shapes", "2", "--json"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    shapes = json.loads(proc.stdout)["shapes"]
    assert len(shapes) == 2 and shapes[0]["semi_major"][3] == pytest.approx(1.0)


def test_the_report_draws_each_shape_a_quarter_period_apart_turning_with_its_whirl(tmp_path):
    """``modes --report``: each drawn shape's two phases (0 and a quarter period on) are conjugate
    semi-diameters of the node's orbit (their squares sum to a^2 + b^2, Apollonius) and turn from the first to
    the second the way the node whirls (counter-clockwise forward). Catches the quarter period drawn with the
    wrong sign or from the wrong part of the eigenvector."""
    from bokeh.models import ColumnDataSource

    from rotor_core.report.figures import mode_shape_plot

    _, path = _first_shape(tmp_path, 2.0e11, 1e9)
    report = tmp_path / "modes.html"
    proc = subprocess.run(
        [sys.executable, "-m", "rotor_core", "modes", "--model", str(path), "--shapes", "4", "--report", str(report)],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    assert f"wrote report {report}" in proc.stdout and report.stat().st_size > 100_000
    shapes = json.loads(report.with_suffix(".json").read_text())["shapes"]
    assert len(shapes) == 4
    turned = 0
    for shape in shapes:
        fig = mode_shape_plot(shape)
        d = next(r.data_source.data for r in fig.renderers if isinstance(r.data_source, ColumnDataSource))
        x, y, x4, y4 = (np.array(d[k]) for k in ("x", "y", "x_later", "y_later"))
        a, b = np.array(shape["semi_major"]), np.array(shape["semi_minor"])
        np.testing.assert_allclose(x**2 + y**2 + x4**2 + y4**2, a**2 + b**2, rtol=1e-6, atol=1e-9)  # JSON: 7 digits
        for k, whirl in enumerate(shape["node_whirl"]):
            if b[k] > 0.05 * a[k]:  # an orbit with an area: its sense is the cross product's sign
                cross = x[k] * y4[k] - y[k] * x4[k]
                assert (cross > 0) == (whirl == "forward"), (shape["index"], k, whirl)
                turned += 1
    assert turned > 0
