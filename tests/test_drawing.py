"""The machine's drawing (issue 38 item 7): a disk drawn to scale, as tall as the uniform disk of its mass and
polar inertia (the overhung fan's 400 mm aluminium impeller, given by its geometry, reaches sqrt(R^2 + r^2) =
200.8 mm, not a bar twice the shaft's radius), and every bearing's label inside the frame."""

from pathlib import Path

import pytest

from rotor_core.model.resolve import resolve_model
from rotor_core.report.figures import rotor_drawing

FAN = Path(__file__).resolve().parent / "data" / "models" / "overhung_fan.toml"


def test_a_disk_is_drawn_to_scale_and_the_labels_stay_inside():
    from bokeh.models import GlyphRenderer, LabelSet, Quad

    model = resolve_model(str(FAN))
    fig = rotor_drawing(model)
    (bars,) = [r for r in fig.renderers if isinstance(r, GlyphRenderer) and isinstance(r.glyph, Quad)]
    top = bars.data_source.data["top"][0]
    assert top == pytest.approx(
        1e3 * (0.20**2 + 0.0175**2) ** 0.5, rel=1e-9
    )  # a uniform annulus: I_p = m (R^2 + r^2) / 2
    assert fig.y_range.end > top and fig.y_range.start < -top
    (labels,) = [x for x in fig.center if isinstance(x, LabelSet)]
    z, y = labels.source.data["z"], labels.source.data["y"]
    assert len(z) == len(model.bearings)
    span = fig.x_range.end - fig.x_range.start
    for zi, yi in zip(z, y):
        # centred under its station, with room on both sides for a name, and below the drawing with room beneath
        assert fig.x_range.start + 0.05 * span < zi < fig.x_range.end - 0.05 * span
        assert fig.y_range.start < yi < -top
    assert labels.text_align == "center"
