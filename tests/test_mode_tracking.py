"""Campbell modes followed across speeds (issue 38 items 1 and 7): lines that follow a mode's shape through a
crossing where the eigensolver's frequency order swaps, gyroscopic forward lines that rise and backward lines
that fall on a disk rotor, one whirl label per line, and crossings that carry their damping and line."""

import numpy as np
import pytest
from rotors import disk_on_shaft

from rotor_core import RotorParams
from rotor_core.analysis.mode_tracking import mac, track_modes
from rotor_core.model.resolve import bind_model
from rotor_core.report.study_figures import campbell_columns, campbell_segment_columns
from rotor_core.studies import run_to_end, study_spec


def shape(x: np.ndarray) -> dict:
    """A mode shape as Campbell rows keep it: x and y at the nodes (planar along x here)."""
    zero = [0.0] * len(x)
    return dict(x_re=list(x), x_im=zero, y_re=zero, y_im=zero)


def test_a_line_follows_its_shape_through_a_crossing_the_frequency_order_swaps():
    """Two modes with orthogonal shapes cross (A rises 100 -> 120 Hz, B falls 115 -> 105 Hz). The rows list them
    by frequency, so after the crossing A is listed second; each line keeps its own shape (MAC 1 along it).
    Pairing by frequency alone would jump to the other mode where they are close (110 -> 107.5, not 115)."""
    a, b = np.array([1.0, 2.0, 1.0]), np.array([1.0, 0.0, -1.0])
    assert mac(a + 0j, b + 0j) == pytest.approx(0.0)
    fa, fb = [100.0, 105.0, 110.0, 115.0, 120.0], [115.0, 112.5, 110.1, 107.5, 105.0]
    rows = []
    for i in range(5):
        modes = sorted([(fa[i], "A", a), (fb[i], "B", b)], key=lambda m: m[0])
        rows.append(
            dict(
                speed_rpm=1000.0 * i,
                frequencies_hz=[m[0] for m in modes],
                damping_ratios=[0.01 if m[1] == "A" else 0.05 for m in modes],
                whirl=["forward" if m[1] == "A" else "backward" for m in modes],
                shapes=[shape(m[2]) for m in modes],
            )
        )
    lines = track_modes(rows)
    assert len(lines) == 2
    for line in lines:
        zetas = {rows[i]["damping_ratios"][j] for i, j in line["points"]}
        assert len(zetas) == 1, line  # every point of a line is the same mode
    (rise,) = [ln for ln in lines if ln["whirl"] == "forward"]
    assert [rows[i]["frequencies_hz"][j] for i, j in rise["points"]] == fa
    points = campbell_columns(rows)
    segments = campbell_segment_columns(points)
    assert len(segments["x0"]) == 8 and set(segments["zeta"]) == {0.01, 0.05}


@pytest.fixture(scope="module")
def gyroscopic_campbell():
    """An off-centre disk (polar inertia 0.06 kg m^2) on a steel shaft in isotropic linear bearings, 0 to 60000
    rpm: the gyroscopic moment stiffens forward whirl and softens backward whirl."""
    import tempfile
    from pathlib import Path

    text = disk_on_shaft(
        density_kg_m3=7800.0,
        diameter_m=0.02,
        disk_kg=5.0,
        bearing="linear = { kxx = 2e6, kyy = 2e6, cxx = 200, cyy = 200 }",
        tail='[damping]\nkind = "rayleigh_ratios"\nxi = [0.01, 0.01]\nat_hz = [10.0, 100.0]\n',
    ).replace(
        "node = 3\nmass_kg = 5.0\npolar_inertia_kgm2 = 0.0\ndiametral_inertia_kgm2 = 0.0",
        "node = 2\nmass_kg = 5.0\npolar_inertia_kgm2 = 0.06\ndiametral_inertia_kgm2 = 0.03",
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "gyro.toml"
        path.write_text(text)
        p = bind_model(RotorParams.preset("paper"), str(path))
        yield run_to_end(p, study_spec("campbell", start=0.0, stop=60000.0, n=31, n_modes=6))


def test_gyroscopic_forward_lines_rise_and_backward_lines_fall(gyroscopic_campbell):
    """Each tracked line carries one whirl label, its points' own labels agree with it at every speed but
    standstill, a forward line's frequency rises with speed and a backward line's falls; the lines alternate
    backward/forward in pairs split from each 0 rpm frequency."""
    rows = gyroscopic_campbell["rows"]
    lines = track_modes(rows)
    assert len(lines) == 6 and all(len(ln["points"]) == len(rows) for ln in lines)
    assert sorted(ln["whirl"] for ln in lines) == ["backward"] * 3 + ["forward"] * 3
    for ln in lines:
        labels = {rows[i]["whirl"][j] for i, j in ln["points"][1:]}
        assert labels == {ln["whirl"]}, (ln["whirl"], labels)
        f = np.array([rows[i]["frequencies_hz"][j] for i, j in ln["points"]])
        steps = np.diff(f)
        assert np.all(steps > 0) if ln["whirl"] == "forward" else np.all(steps < 0), (ln["whirl"], f)
        macs = [
            mac(
                *(
                    np.concatenate(
                        [np.array(s["x_re"]) + 1j * np.array(s["x_im"]), np.array(s["y_re"]) + 1j * np.array(s["y_im"])]
                    )
                    for s in (rows[i0]["shapes"][j0], rows[i1]["shapes"][j1])
                )
            )
            for (i0, j0), (i1, j1) in zip(ln["points"][1:], ln["points"][2:])
        ]
        assert min(macs) > 0.9  # a line is one mode from speed to speed
    # the first bending pair splits from one frequency at standstill
    f0 = sorted(rows[0]["frequencies_hz"])
    assert f0[0] == pytest.approx(f0[1], rel=1e-6)


def test_crossings_carry_their_damping_and_the_line_they_are_on(gyroscopic_campbell):
    """Each critical speed (a crossing with 1X) lies on a tracked line: its damping ratio is that of the line
    between the bracketing speeds, its line's whirl is given, and the forward lines' 1X crossings are at their
    own frequency x 60 rpm (f = speed / 60)."""
    result = gyroscopic_campbell
    rows, cross = result["rows"], result["meta"]["crossings"]
    one_x = [c for c in cross if c["line"] == "1X"]
    assert one_x and all(c["line_whirl"] in ("forward", "backward") for c in one_x)
    speeds = np.array([r["speed_rpm"] for r in rows])
    for c in one_x:
        assert c["freq_hz"] == pytest.approx(c["speed_rpm"] / 60.0)
        z = np.array([r["damping_ratios"][c["mode"]] for r in rows])
        assert min(z) - 1e-12 <= c["damping_ratio"] <= max(z) + 1e-12
        i = int(np.searchsorted(speeds, c["speed_rpm"])) - 1
        lo, hi = sorted((z[i], z[i + 1]))
        assert lo - 1e-12 <= c["damping_ratio"] <= hi + 1e-12
