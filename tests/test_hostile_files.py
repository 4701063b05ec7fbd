"""Files made to hurt (issue 35): each is refused in one line, exit 2, before it is inflated or parsed whole, and
bounded in time and memory while it is. A check that read the file first and then refused it would pass the
messages but fail the memory bound: that is the edit these tests catch."""

import time
import tracemalloc

import numpy as np
import pytest

from rotor_core.cli import main

MODEL = """name = "probe"
[materials.steel]
youngs_modulus_pa = {modulus}
density_kg_m3 = 7810
poisson = 0.3
[[shafts]]
name = "s"
[[shafts.sections]]
length_m = 1.0
outer_diameter_m = 0.05
inner_diameter_m = 0.0
material = "steel"
n_elements = {elements}
[[bearings]]
name = "a"
node = 0
rigid = {{}}
[[bearings]]
name = "b"
node = {elements}
outer_ring_mass_kg = 0.2
linear = {{ kxx = 1e7, kyy = 1e7, cxx = 100, cyy = 100 }}
ring = {{ law = "viscous", stiffness_n_m = 2e6, loss_factor = 0.3 }}
support = {{ mass_kg = {support_mass}, stiffness_n_m = [1e7, 1e7], damping_ns_m = [200, 200] }}
"""


def model_text(modulus="211e9", elements=10, support_mass="1.0"):
    return MODEL.format(modulus=modulus, elements=elements, support_mass=support_mass)


def _refused(argv, capsys) -> str:
    rc = main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert err.startswith("error: ") and "\n" not in err and len(err) < 400, err
    return err


@pytest.fixture
def bomb(tmp_path):
    """A 96 kB NPZ that inflates to 49 million int8 rows per column (the issue's file)."""
    path = tmp_path / "bomb.npz"
    zeros = np.zeros(49_000_000, np.int8)
    np.savez_compressed(path, time_s=zeros, accel_y_g=zeros)
    assert path.stat().st_size < 200_000
    return path


def test_a_compressed_record_bomb_is_refused_from_its_headers_in_bounded_time_and_memory(bomb, capsys):
    small = bomb.with_name("small.npz")
    np.savez(small, time_s=np.zeros(30), accel_y_g=np.zeros(30))
    _refused(["simulate", "--base-motion", str(small), "--duration", "1"], capsys)  # the command's imports done
    tracemalloc.start()
    t0 = time.perf_counter()
    err = _refused(["simulate", "--base-motion", str(bomb), "--duration", "1"], capsys)
    elapsed = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert "2,000,000 samples" in err, err
    # read whole it took 32 s and 5.4 GB; from the headers, milliseconds (bound loose for a loaded machine)
    assert peak < 5e6, f"{peak / 1e6:.0f} MB traced while refusing"
    assert elapsed < 10.0


def test_a_bomb_that_lies_in_its_zip_directory_is_still_bounded_by_its_npy_header(tmp_path, capsys, monkeypatch):
    """The zip directory's declared size is checked first; the .npy header's shape next: a file whose arrays are
    small enough for the first but hold more rows than the cap is refused by the second."""
    import rotor_core.base_motion as bm

    monkeypatch.setattr(bm, "MAX_RECORD_ROWS", 1000)
    path = tmp_path / "long.npz"
    t = np.arange(1500) * 1e-3
    np.savez(path, time_s=t, accel_y_g=np.sin(t))
    err = _refused(["simulate", "--base-motion", str(path), "--duration", "1"], capsys)
    assert "1,500 samples" in err or "inflates" in err, err


@pytest.mark.parametrize(
    "arrays,words",
    [
        (dict(time_s=np.array([object()] * 30), accel_y_g=np.zeros(30)), "numbers are needed"),
        (dict(time_s=np.zeros((30, 30)), accel_y_g=np.zeros(30)), "one column"),
        (dict(time_s=np.arange(40) * 1e-12, accel_y_g=np.zeros(40)), "under 20 time steps"),
        (dict(time_s=np.arange(30.0), a=np.zeros(30), b=np.zeros(30), c=np.zeros(30)), "4 arrays"),
    ],
    ids=["object-dtype", "2-d", "picosecond-spacing", "four-arrays"],
)
def test_npz_records_that_cannot_be_a_record_say_why(arrays, words, tmp_path, capsys):
    path = tmp_path / "r.npz"
    np.savez(path, **arrays)
    assert words in _refused(["simulate", "--base-motion", str(path), "--duration", "1"], capsys)


def test_a_csv_record_is_counted_as_it_is_read(tmp_path, capsys, monkeypatch):
    import rotor_core.base_motion as bm

    monkeypatch.setattr(bm, "MAX_RECORD_ROWS", 100)
    path = tmp_path / "r.csv"
    path.write_text("time_s,accel_y_g\n" + "".join(f"{k * 1e-3},0\n" for k in range(500)))
    assert "more than 100 rows" in _refused(["simulate", "--base-motion", str(path), "--duration", "1"], capsys)


@pytest.mark.parametrize(
    "text,words",
    [
        ("a = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deep"),
        ('name = "x"\ngravity_m_s2 = ' + "9" * 5000 + "\n", "cannot be read"),
        (model_text(support_mass="1e300"), "support.mass_kg: 1e+300 is beyond 1e+06"),
        (model_text(modulus="1e308"), "youngs_modulus_pa: 1e+308 is beyond 1e+16"),
        (model_text(elements=301), "301 shaft elements in all, above the 300"),
    ],
    ids=["deep-nesting", "5000-digits", "support-1e300-kg", "modulus-1e308", "301-elements"],
)
def test_hostile_model_files_are_refused_in_one_line_exit_2(text, words, tmp_path, capsys):
    path = tmp_path / "m.toml"
    path.write_text(text)
    for command in ("modes", "statics"):
        assert words in _refused([command, "--model", str(path)], capsys)


def test_the_largest_model_the_solvers_take_runs(tmp_path, capsys):
    """300 elements is the limit everywhere (the README, the page's upload check and the solvers said 300, 300
    and 200): at the limit a model runs."""
    path = tmp_path / "m.toml"
    path.write_text(model_text(elements=300))
    assert main(["statics", "--model", str(path), "--json"]) == 0, capsys.readouterr().err


def test_an_absurd_psd_value_is_refused_naming_its_line(tmp_path, capsys):
    path = tmp_path / "psd.csv"
    path.write_text("frequency_hz,psd_g2_hz\n10,1e300\n100,1\n")
    err = _refused(["simulate", "--base-psd", str(path), "--duration", "0.5"], capsys)
    assert "line 2" in err and "1e+04 g^2/Hz" in err


def test_a_refusal_quotes_an_excerpt_not_the_whole_value():
    from rotor_core.errors import excerpt

    long = "speeds_rad_s: a list of speeds >= 0 rad/s, got " + repr([1.0] * 140_000)
    short = excerpt(long)
    assert len(short) < 200 and short.startswith("speeds_rad_s: a list") and "characters)" in short
    assert excerpt("bearings[0] ('a').ball.n_balls: 3..40, got 2") == "bearings[0] ('a').ball.n_balls: 3..40, got 2"
