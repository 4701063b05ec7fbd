"""Figures hidden until they first have something to draw.

BokehJS warns "could not set initial ranges" when it paints a figure whose data ranges span nothing, again after
each layout of an equal-aspect one, and "could not determine minimum data value for log axis" for an empty log
axis: 78 warnings on a first view at 1280 px (the browser's console), from the single run's figures before their
first samples and mostly from the kept-orbits figure, painted though empty (its pane's ``visible`` alone did not
stop BokehJS painting it). So each figure here is hidden (the figure's own ``visible``) until one of its glyph
renderers first holds data that span both axes (a pinned "A" copy included; a band alone does not), and from
then on only while its view wants it shown (the spectrum's log/linear choice, the environment's SRS or PSDs): a
new run's cleared sources do not make the page jump. A view calls :func:`want`, never sets ``fig.visible``.
Measured after: 19 warnings on a first view, each from BokehJS making the view of a hidden empty figure.

The figures are in the page from the start. Putting a figure into the page only when its data came (a pane given
it then) left no warning at all, but gave "reference p1771 isn't known" errors in the browser under load (3 of 4
runs of the study tests beside two CPU hogs): a source's update reached the browser before the figure holding it.
"""

from __future__ import annotations

import weakref

import panel as pn

from rotor_core.report.compare import plots

#: each block's rule, and the wishes said before its pane was made (a kind view's figures come first)
_RULES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_WISHES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
#: glyphs with an extent on one axis only
_ONE_AXIS = ("VStrip", "HStrip", "VSpan", "HSpan")


def _has_rows(src) -> bool:
    return any(len(v) for v in src.data.values())


class Displayed:
    """One Bokeh block (a figure or a layout of figures): its figures hidden until the block first has data,
    then shown while wanted."""

    def __init__(self, block, wanted: bool = True) -> None:
        self.block, self._wanted, self._watched, self.drawn = block, wanted, set(), False
        self.figures = plots(block)
        for fig in self.figures:
            fig.on_change("renderers", self._update)  # a pinned copy added or removed
        self._update("renderers", None, None)

    @property
    def wanted(self) -> bool:
        return self._wanted

    @wanted.setter
    def wanted(self, value: bool) -> None:
        self._wanted = bool(value)
        self._update("wanted", None, None)

    def _update(self, attr, old, new) -> None:  # Bokeh's callback signature
        from bokeh.models import GlyphRenderer

        glyphs = [r for f in self.figures for r in f.renderers if isinstance(r, GlyphRenderer)]
        for src in {r.data_source.id: r.data_source for r in glyphs}.values():
            if src.id not in self._watched:
                self._watched.add(src.id)
                src.on_change("data", self._update)
        # data that span both axes: a band (VStrip) alone leaves the other axis empty
        self.drawn = self.drawn or any(
            _has_rows(r.data_source) for r in glyphs if type(r.glyph).__name__ not in _ONE_AXIS
        )
        shown = self._wanted and self.drawn
        for fig in self.figures:
            if fig.visible != shown:
                fig.visible = shown


def want(block, wanted: bool) -> None:
    """Say whether ``block`` is to be shown (before or after its pane is made)."""
    rule = _RULES.get(block)
    if rule is None:
        _WISHES[block] = bool(wanted)
    else:
        rule.wanted = wanted


def placeholder(block, **pane_params) -> pn.pane.Bokeh:
    """A Bokeh pane of ``block``, its figures hidden until it has data (and while it is not wanted)."""
    _RULES[block] = Displayed(block, _WISHES.pop(block, True))
    return pn.pane.Bokeh(block, **pane_params)


def rule(block) -> Displayed | None:
    """``block``'s rule, if a pane was made for it."""
    return _RULES.get(block)
