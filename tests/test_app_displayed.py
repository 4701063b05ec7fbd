"""A figure enters the page once it has data to span both axes (app.displayed, issue 38 item 7: BokehJS warns
at each view it makes of a figure whose ranges span nothing), stays once there, and a view's wish hides it."""

import pytest

pytest.importorskip("panel")

from bokeh.plotting import figure  # noqa: E402
from rotor_dashboard.displayed import displayed_pane, rule, want  # noqa: E402
from rotor_dashboard.session import DashboardSession  # noqa: E402
from rotor_dashboard.views import OrbitView, SpectrumView  # noqa: E402

from rotor_core.report.figures import source  # noqa: E402


def test_a_figure_enters_its_pane_with_its_first_rows_and_stays():
    src = source(x=[], y=[])
    fig = figure()
    fig.line("x", "y", source=src)
    pane = displayed_pane(fig)
    assert pane.object is None
    src.data = dict(x=[0.0, 1.0], y=[0.0, 2.0])
    assert pane.object is fig and fig.visible
    src.data = dict(x=[], y=[])  # a new run's cleared source: the figure stays (the page does not jump)
    assert pane.object is fig and fig.visible


def test_a_band_alone_does_not_enter_but_a_pinned_copy_does():
    """A VStrip (the operating band) spans x only; a renderer added later (A's copy) is watched too."""
    band = source(left=[10.0], right=[20.0])
    fig = figure()
    fig.vstrip("left", "right", source=band)
    fig.line("x", "y", source=source(x=[], y=[]))
    pane = displayed_pane(fig)
    assert pane.object is None
    pinned = source(x=[], y=[])
    fig.line("x", "y", source=pinned, name="pinned")
    assert pane.object is None
    pinned.data = dict(x=[1.0, 2.0], y=[3.0, 4.0])
    assert pane.object is fig


def test_a_wish_said_before_the_pane_holds_and_hides_the_figure():
    src = source(x=[1.0, 2.0], y=[1.0, 2.0])
    fig = figure()
    fig.line("x", "y", source=src)
    want(fig, False)  # a kind view's figures() comes before the study view makes the panes
    pane = displayed_pane(fig)
    assert pane.object is None and not fig.visible and not rule(fig).wanted
    want(fig, True)
    assert pane.object is fig and fig.visible


def test_the_single_runs_figures_wait_for_the_run_and_the_linear_spectrum_for_its_choice():
    s = DashboardSession(start_worker=False)
    orbit, spectrum = OrbitView(s), SpectrumView(s)
    panes = [rule(orbit.figure).pane, rule(orbit.poincare).pane, spectrum.panes["log"], spectrum.panes["linear"]]
    assert all(p.object is None for p in panes)
    s.orbit.stream(dict(x=[1.0, -1.0], y=[2.0, -2.0]))
    s.spectrum.data = dict(f=[10.0, 20.0], a_x=[1e-6, 2e-6], a_y=[1e-6, 3e-6])
    assert rule(orbit.figure).pane.object is orbit.figure
    assert spectrum.panes["log"].object is spectrum.figures["log"] and spectrum.panes["linear"].object is None
    spectrum.scale.value = "linear"
    assert spectrum.panes["linear"].object is spectrum.figures["linear"] and not spectrum.figures["log"].visible
    # the section's axes: one span for both, about its points (set here, not by BokehJS's data ranges)
    s.poincare.data = dict(x=[0.0, 4.0], y=[10.0, 11.0])
    xr, yr = orbit.poincare.x_range, orbit.poincare.y_range
    assert (xr.start, xr.end) == pytest.approx((-0.2, 4.2)) and (yr.start, yr.end) == pytest.approx((8.3, 12.7))
