"""Figures put into the page once they have something to draw.

BokehJS warns "could not set initial ranges" when it creates the view of a figure whose data ranges span
nothing, again after each layout of an equal-aspect one (the orbits), and "could not determine minimum data
value for log axis" for an empty log axis: 66 + 12 warnings on a first view at 1280 px, measured in the
browser's console, from the single run's six figures before their first samples. Hiding such a figure
(``visible``, of the figure or of its pane) did not quiet them: a hidden view is created and laid out all the
same. So a figure's pane here holds nothing until one of the figure's glyph renderers holds data (a pinned "A"
copy included) while its view wants it shown; from then on the figure stays in the page (a new run's cleared
sources do not make the page jump) and ``wanted`` alone hides it (the spectrum's log/linear choice, the
environment's SRS or PSDs). A view calls :func:`want`, never sets ``fig.visible``.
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
    """One Bokeh block (a figure or a layout of figures) and the pane that shows it once it has data."""

    def __init__(self, block, pane: pn.pane.Bokeh, wanted: bool = True) -> None:
        self.block, self.pane, self._wanted, self._watched = block, pane, wanted, set()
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
        for fig in self.figures:
            if fig.visible != self._wanted:
                fig.visible = self._wanted
        # data that span both axes: a band (VStrip) alone leaves the other axis empty
        spans = [r.data_source for r in glyphs if type(r.glyph).__name__ not in _ONE_AXIS]
        if self.pane.object is None and self._wanted and any(_has_rows(s) for s in spans):
            self.pane.object = self.block


def want(block, wanted: bool) -> None:
    """Say whether ``block`` is to be shown (before or after its pane is made)."""
    rule = _RULES.get(block)
    if rule is None:
        _WISHES[block] = bool(wanted)
    else:
        rule.wanted = wanted


def displayed_pane(block, **pane_params) -> pn.pane.Bokeh:
    """A Bokeh pane that shows ``block`` once it has data (and while it is wanted)."""
    pane = pn.pane.Bokeh(None, **pane_params)
    _RULES[block] = Displayed(block, pane, _WISHES.pop(block, True))
    return pane


def rule(block) -> Displayed | None:
    """``block``'s rule, if a pane was made for it."""
    return _RULES.get(block)
