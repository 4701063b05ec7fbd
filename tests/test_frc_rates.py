"""A check holds the verdict's rate, not only its sign (issue 36 item 3): with the hysteretic ring a point's
margin (its least stable oscillatory exponent) and the rate a perturbation shows (the ring's relaxation pole,
slower) are two numbers, and the twin Newmark runs measure the second."""

from __future__ import annotations

import json

import pytest

from rotor_core.cli import main


def test_a_checks_runs_decay_at_the_points_slowest_exponent_the_relaxation_pole(capsys):
    """The passive ring at 100 Hz, 0.2 mm, 4200 rpm: the oscillatory margin is far below the relaxation pole
    (measured -35 and -9.9 1/s in issue 36); the check's runs decay at the pole's rate, within 25 %, and not at
    the margin's. Catches: slowest_rate_1_s without the relaxation pole, a rate check that compares signs only."""
    args = ["frc", "--preset", "passive", "--f-base", "95:100:2", "--amplitude", "2e-4", "--stability", "hill"]
    assert main([*args, "--check", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    (check,) = d["meta"]["checks"]
    row = next(r for r in d["rows"] if r["f_base_hz"] == check["value"])
    assert row["slowest_rate_1_s"] > row["growth_rate_1_s"] + 10.0  # the pole is the slower by far
    measured = check["newmark_growth_rate_1_s"]
    assert check["rate_agrees"] is True and check["agrees"] is True
    assert measured == pytest.approx(row["slowest_rate_1_s"], rel=0.25)
    assert abs(measured - row["growth_rate_1_s"]) > 0.25 * abs(row["growth_rate_1_s"])
