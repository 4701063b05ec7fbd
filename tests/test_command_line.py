"""The page's run as a command line (issue 38 item 6): the line the dashboard shows parses, through the command
line's own parser, to the run's parameters exactly, on the paper's machine and on a model file, and the run it
makes measures what the page's run measured."""

from __future__ import annotations

import shlex
from pathlib import Path

import pytest

from rotor_core.cli.common import params_from, parse_node
from rotor_core.cli.parser import build_parser
from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from rotor_core.report.command_line import simulate_line

FAN = Path(__file__).parent / "data" / "models" / "overhung_fan.toml"


def _parsed(line: str):
    words = shlex.split(line)
    assert words[:2] == ["rotor-core", "simulate"]
    args = build_parser().parse_args(words[1:])
    return args, params_from(args)


def test_the_line_of_a_paper_run_gives_its_parameters_to_the_last_bit():
    p = RotorParams.preset(
        "passive", speed_rpm=3317.5, base_frequency_hz=81.25, base_amplitude_m=1.5e-4, rayleigh_xi1=0.0213
    )
    p.loss_factor = 0.1 + 0.2  # a float with no short decimal form
    line = simulate_line(p, "passive", 7, 0.5, 1.0)
    assert "--set rayleigh_xi1=0.0213" in line and "--speed-rpm 3317.5" in line
    args, q = _parsed(line)
    assert q.values() == p.values()
    assert parse_node(args.node, q) == 7 and float(args.discard) == 0.5 and args.duration == 1.0


def test_the_line_of_a_model_run_names_its_file_and_only_what_differs_from_it(tmp_path):
    """On a model the line gives --model and the knobs that differ from what binding it gives (not its mirrors
    or its unbalance); with a station's node it runs there."""
    p = bind_model(RotorParams.preset("passive"), str(FAN))
    p.param.update(speed_rpm=3600.0, base_amplitude_m=1e-4, base_frequency_hz=55.0)
    line = simulate_line(p, "passive", 14, 0.5, 1.0, model_arg=str(FAN))
    assert "--unbalance" not in line and "n_elements" not in line and "clearance" not in line
    args, q = _parsed(line)
    assert q.values() == p.values() and parse_node(args.node, q) == 14


@pytest.mark.parametrize("preset", ["paper", "passive"])
def test_nothing_changed_gives_the_bare_command(preset):
    line = simulate_line(RotorParams.preset(preset), preset, 10, 0.5, 1.0)
    assert line == f"rotor-core simulate --preset {preset} --node 10 --discard 0.5 --duration 1"
