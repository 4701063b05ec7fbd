"""The bearing bound on a run (issue 37 item 6): a start-up transient that passes it is said to be one.

``tests/data/models/overhung_fan.toml`` is a rotor written from docs/models.md as a newcomer would (motor stub on
a linear bearing, a coupling, a fan shaft on two ball bearings with 10 um clearance, one in a hysteretic ring,
an overhung aluminium impeller). Shaken at 0.2 mm, its start-up passes the bound of 10 clearances (100 um)
within milliseconds; the bound used to end such runs as "diverged" with a "growth rate" fitted on the
transient's rise (1014 1/s at 935 Hz at 240 Hz). Each check below reads the bearings' relative displacements
from the recorded states, not from the run's own summary.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from rotor_core.model.resolve import bind_model
from rotor_core.params import RotorParams
from rotor_core.simulate import Simulation

FAN = Path(__file__).parent / "data" / "models" / "overhung_fan.toml"


def _fan_run(f_base_hz: float):
    p = bind_model(RotorParams(), str(FAN))
    p.param.update(speed_rpm=3000.0, base_frequency_hz=f_base_hz, base_amplitude_m=2e-4)
    sim = Simulation(p, record="all")
    result = sim.run(duration_s=0.3)
    links = result.values @ sim.system.selection.T  # the bearings' relative displacements over the kept window
    return sim, result, float(np.abs(links).max())


def test_a_start_up_transient_past_the_bound_is_reported_as_one_and_the_run_settles():
    """At 200 Hz the bound is passed at 0.030 s; the linearised system is stable, so the run goes on, settles,
    and its kept window's largest bearing displacement (83 um measured) is within the bound: "a start-up
    transient". Catches: the bound ending the run (diverged, no response), a kept window said to be within the
    bound when it is not."""
    sim, result, peak = _fan_run(200.0)
    bound = sim.params.divergence_bound_m
    assert not result.diverged and result.settled
    b = result.bearing_bound
    assert b is not None and b["linearisation"]["stable"]
    assert 0.0 < b["first_passed_s"] < 0.1
    assert not b["in_kept_window"] and peak < bound
    from rotor_core.simulate import bound_text

    assert "start-up transient" in bound_text(b, sim.params.divergence_clearances)


def test_a_steady_response_beyond_the_bound_is_an_overload_not_a_divergence():
    """At 240 Hz the settled response keeps the bearings 244 um off centre (past the 100 um bound): the run
    settles and says the kept window passes the bound. With the runaway bound at 2x the bound (a stable
    linearisation does not let a run go on for ever) the same run ends as diverged, naming why. Catches: the
    kept window's passes not recorded, the runaway bound never applied."""
    sim, result, peak = _fan_run(240.0)
    assert not result.diverged and result.settled
    assert result.bearing_bound["in_kept_window"] and peak > sim.params.divergence_bound_m

    class Tight(Simulation):
        RUNAWAY_FACTOR = 2.0

    p = bind_model(RotorParams(), str(FAN))
    p.param.update(speed_rpm=3000.0, base_frequency_hz=240.0, base_amplitude_m=2e-4)
    tight = Tight(p).run(duration_s=0.3)
    assert tight.diverged
    assert "2 times the bearing bound" in tight.divergence_reason and "linearisation is stable" in (
        tight.divergence_reason
    )


def test_an_unstable_linearisation_still_ends_the_run_at_the_bound():
    """The paper's skew ring shaken at 0.2 mm, 80 Hz (the golden file sim_skew80.json) feeds backward whirl: its
    closed-clearance linearisation grows, so the bound still ends the run where it did (0.3196 s), with no pass
    recorded. Catches: every run let past the bound."""
    p = RotorParams.preset("paper")
    p.param.update(base_frequency_hz=80.0, base_amplitude_m=2e-4)
    result = Simulation(p).run(duration_s=0.5)
    assert result.diverged and result.bearing_bound is None
    assert result.diverged_at_s == pytest.approx(0.3196, abs=1e-4)
