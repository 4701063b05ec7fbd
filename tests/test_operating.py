"""A model file's own operating point (``[operating]``, issue 34 item 6): the commands start from it, a flag
changes it for a run, what it leaves out is the default and a result says which; a bad table is refused by
field; the machine's digest does not depend on where it runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from rotor_core import RotorParams
from rotor_core.cli import main
from rotor_core.model.files import load_model
from rotor_core.model.resolve import bind_model, speed_text
from rotor_core.model.schema import ModelFileError

FAN = Path(__file__).parent / "data" / "models" / "overhung_fan.toml"


def _fan_at(tmp_path, table: str) -> Path:
    path = tmp_path / "fan_duty.toml"
    path.write_text(f'extends = "{FAN.as_posix()}"\n[operating]\n{table}\n')
    return path


def test_a_models_operating_table_sets_the_operating_point_and_a_flag_changes_it(tmp_path, capsys):
    """The fan at 2950 rpm, shaken at 60 Hz, 50 um: bound parameters carry them (and the rest of the page's
    knobs stay the defaults); `simulate --json` runs there unless --speed-rpm says otherwise; the modes header
    names the speed's source. Catches: the table read and not applied, a flag overridden by the table."""
    path = _fan_at(tmp_path, "speed_rpm = 2950\nbase_frequency_hz = 60\nbase_amplitude_m = 5e-5")
    p = bind_model(RotorParams(), str(path))
    assert (p.speed_rpm, p.base_frequency_hz, p.base_amplitude_m, p.base_direction) == (2950.0, 60.0, 5e-5, "y")
    assert speed_text(p) == "the model's operating speed"
    run = ["simulate", "--model", str(path), "--duration", "0.1", "--discard", "0.1", "--json"]
    assert main(run) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["f_rot_hz"] == pytest.approx(2950 / 60) and out["base_line_y_m"] is not None
    assert main([*run, "--speed-rpm", "3300"]) == 0
    assert json.loads(capsys.readouterr().out)["f_rot_hz"] == pytest.approx(55.0)
    assert main(["modes", "--model", str(path)]) == 0
    assert "at 2950 rpm (the model's operating speed)" in capsys.readouterr().out
    assert main(["modes", "--model", str(FAN)]) == 0  # no table: the default, and said so
    assert "4200 rpm (the default, the paper's: the model file states no [operating] speed_rpm)" in (
        capsys.readouterr().out
    )


def test_criticals_take_the_models_band_and_refuse_without_one(tmp_path, capsys):
    """`criticals` without --band reads band_rpm; a model without one is refused in one line naming both ways
    to give it."""
    path = _fan_at(tmp_path, "band_rpm = [2800, 3100]")
    assert main(["criticals", "--model", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["band_rpm"] == [2800.0, 3100.0]
    assert main(["criticals", "--model", str(FAN)]) == 2
    assert "band_rpm in the model's [operating]" in capsys.readouterr().err


@pytest.mark.parametrize(
    "table, message",
    [
        ("speed_rpm = -5", "operating.speed_rpm: -5 is outside"),
        ("band_rpm = [3000, 2000]", "operating.band_rpm: [3000, 2000] must satisfy"),
        ("base_amplitude_m = 1.0", "operating.base_amplitude_m: 1 is outside"),
        ('base_direction = "z"', "operating.base_direction: one of"),
        ("speed = 3000", "operating.speed: unknown key (did you mean 'speed_rpm'?)"),
    ],
)
def test_a_bad_operating_table_is_refused_by_field(tmp_path, table, message):
    with pytest.raises(ModelFileError, match=re.escape(message)):
        load_model(_fan_at(tmp_path, table))


def test_where_a_machine_runs_is_not_what_it_is(tmp_path):
    """The digest a result cites names the machine: the fan with and without a duty point is one machine."""
    base = load_model(FAN)
    path = tmp_path / "fan_with_duty.toml"
    path.write_text(FAN.read_text() + "\n[operating]\nspeed_rpm = 2950\n")
    duty = load_model(path)
    assert duty.operating.speed_rpm == 2950.0 and base.operating.speed_rpm is None
    assert duty.digest() == base.digest()


def test_a_sweep_runs_at_the_models_operating_point_and_tones_replace_its_sine(tmp_path, capsys):
    """A sweep's cases carry the table's speed and sine (before: the paper's 4200 rpm, the table read by the
    single-run commands only); --base-tones replace the table's sine (a default, not a flag: before, the run
    was refused as if --amplitude had been given) and, as that same sine, give its numbers."""
    path = _fan_at(tmp_path, "speed_rpm = 2950\nbase_frequency_hz = 60\nbase_amplitude_m = 5e-5")
    args = ["sweep", "--model", str(path), "--f-base", "50,60", "--duration", "0.1", "--workers", "1"]
    assert main([*args, "--json", "--no-progress"]) == 0
    rows = [r for r in json.loads(capsys.readouterr().out) if not r["is_reference"]]
    assert {r["speed_rpm"] for r in rows} == {2950.0} and {r["base_amplitude_m"] for r in rows} == {5e-5}
    run = ["simulate", "--model", str(path), "--duration", "0.1", "--discard", "0.1", "--json"]
    assert main([*run, "--base-tones", "60:5e-5"]) == 0
    tone = json.loads(capsys.readouterr().out)
    assert main(run) == 0
    sine = json.loads(capsys.readouterr().out)
    assert tone["base_motion"]["kind"] == "tones" and tone["pp_y_m"] == pytest.approx(sine["pp_y_m"], rel=1e-9)
    assert main([*run, "--base-tones", "60:5e-5", "--amplitude", "1e-4"]) == 2  # a sine given beside them
    assert "give one or the other" in capsys.readouterr().err
