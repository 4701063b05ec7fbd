"""A figure is hidden until it first has data that span both axes (app.displayed, issue 38 item 7: BokehJS warns
at each paint of a figure whose ranges span nothing), stays shown from then on, and a view's wish hides it."""

import pytest

pytest.importorskip("panel")

from bokeh.plotting import figure  # noqa: E402
from rotor_dashboard.displayed import placeholder, rule, want  # noqa: E402
from rotor_dashboard.session import DashboardSession  # noqa: E402
from rotor_dashboard.views import OrbitView, SpectrumView  # noqa: E402

from rotor_core.report.figures import source  # noqa: E402


def shows(place, fig) -> bool:
    """The pane holds ``fig`` and the figure is shown."""
    return place.object is fig and fig.visible


def test_a_figure_is_shown_from_its_first_rows_on():
    src = source(x=[], y=[])
    fig = figure()
    fig.line("x", "y", source=src)
    place = placeholder(fig)
    assert not shows(place, fig)
    src.data = dict(x=[0.0, 1.0], y=[0.0, 2.0])
    assert shows(place, fig) and fig.visible
    src.data = dict(x=[], y=[])  # a new run's cleared source: the figure stays (the page does not jump)
    assert shows(place, fig)


def test_a_band_alone_does_not_enter_but_a_pinned_copy_does():
    """A VStrip (the operating band) spans x only; a renderer added later (A's copy) is watched too."""
    band = source(left=[10.0], right=[20.0])
    fig = figure()
    fig.vstrip("left", "right", source=band)
    fig.line("x", "y", source=source(x=[], y=[]))
    place = placeholder(fig)
    assert not shows(place, fig)
    pinned = source(x=[], y=[])
    fig.line("x", "y", source=pinned, name="pinned")
    assert not shows(place, fig)
    pinned.data = dict(x=[1.0, 2.0], y=[3.0, 4.0])
    assert shows(place, fig)


def test_a_wish_said_before_the_pane_holds_and_hides_the_figure():
    src = source(x=[1.0, 2.0], y=[1.0, 2.0])
    fig = figure()
    fig.line("x", "y", source=src)
    want(fig, False)  # a kind view's figures() comes before the study view makes the panes
    place = placeholder(fig)
    assert not shows(place, fig) and not fig.visible and not rule(fig).wanted
    want(fig, True)
    assert shows(place, fig) and fig.visible


def test_the_single_runs_figures_wait_for_the_run_and_the_linear_spectrum_for_its_choice():
    s = DashboardSession(start_worker=False)
    orbit, spectrum = OrbitView(s), SpectrumView(s)
    figs = [orbit.figure, orbit.poincare, spectrum.figures["log"], spectrum.figures["linear"]]
    assert not any(f.visible for f in figs)
    s.orbit.stream(dict(x=[1.0, -1.0], y=[2.0, -2.0]))
    s.spectrum.data = dict(f=[10.0, 20.0], a_x=[1e-6, 2e-6], a_y=[1e-6, 3e-6])
    assert orbit.figure.visible and not orbit.poincare.visible
    assert spectrum.figures["log"].visible and not spectrum.figures["linear"].visible
    spectrum.scale.value = "linear"
    assert spectrum.figures["linear"].visible and not spectrum.figures["log"].visible
    # the section's axes: one span for both, about its points (set here, not by BokehJS's data ranges)
    s.poincare.data = dict(x=[0.0, 4.0], y=[10.0, 11.0])
    xr, yr = orbit.poincare.x_range, orbit.poincare.y_range
    assert (xr.start, xr.end) == pytest.approx((-0.2, 4.2)) and (yr.start, yr.end) == pytest.approx((8.3, 12.7))
