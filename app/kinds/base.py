"""What a study view knows about its kind: its title, help and inputs, its range's defaults, the Bokeh sources
its figures draw from, how the kind's events fill them, and the figures. One module per kind registers a
:class:`KindView`; the store (:mod:`rotor_dashboard.studies`) and the view (:mod:`rotor_dashboard.study_views`)
are the same for every kind and ask it. The kind's computation, export columns and summary sentence are the
engine's (:mod:`rotor_core.studies`); the figures are the report's (:mod:`rotor_core.report.study_figures`), so
the page and the offline report draw the same thing.
"""

from __future__ import annotations

import functools

from rotor_core.studies import StudyStarted

#: the study views in the order the page lists them: view name -> KindView (filled by register)
KIND_VIEWS: dict = {}


class KindView:
    """The defaults: a kind with no figure of its own still runs, streams its status and exports."""

    kind = ""
    view_name = ""  # as the page's view selector names it
    title = ""
    help = ""
    #: store field -> label, in the order the inputs are shown
    fields: dict = {"start": "From", "stop": "To", "n": "Points"}
    #: store field -> the widget it is shown in (``factory(parameter, name=, css_classes=)``), before the common
    #: choices of study_views.WIDGETS; a field in neither is a number box
    widgets: dict = {}
    #: store field -> value when the view opens (start, stop, n and any other)
    defaults: dict = {"start": 0.0, "stop": 1.0, "n": 10}
    #: which of the kind's own fields (:meth:`parameters`) a shared link carries; None: every one
    shared: tuple | None = None

    def parameters(self) -> dict:
        """The kind's own store fields beyond the common ones of StudyStore: name -> a new ``param.Parameter``
        (display units, as the view shows them). The store of this kind is a subclass declaring them."""
        return {}

    @functools.cached_property
    def own_fields(self) -> tuple:
        """The names of :meth:`parameters` (asked once: each call makes new parameters)."""
        return tuple(self.parameters())

    def shared_fields(self) -> tuple:
        return self.own_fields if self.shared is None else tuple(self.shared)

    def opens(self, store) -> str | None:
        """The single-run parameter a tapped point of this kind sets (its SI value is the row's), or None."""
        return None

    def setup(self, store) -> None:
        """Once, when a session makes the store (watches between its own fields)."""

    def sources(self) -> dict:
        """store attribute -> (source name suffix, its empty columns): made once per store, emptied at each start."""
        return {}

    def empty(self, attr: str, store) -> dict:
        """The empty columns of ``attr`` for the study about to start (some depend on its spec)."""
        return self.sources()[attr][1]

    def form(self, store) -> dict:
        """SI spec fields from the kind's own store fields: by default each as it is (the spec takes the ones its
        kind declares); a kind whose fields are in display units or describe a compound value converts them."""
        return {name: getattr(store, name) for name in self.own_fields}

    def scale(self, store) -> float:
        """Display unit to SI for start and stop (A is typed in mm)."""
        return 1.0

    def started(self, store, e: StudyStarted) -> None:
        pass

    def points(self, store, e) -> str | None:
        """Rows arrived (``store.rows`` holds them all); returns the status to show, or None for the usual."""
        return None

    def curve(self, store, e) -> None:
        pass

    def done(self, store, e) -> None:
        pass

    def what(self, result: dict) -> str:
        """What the finished study holds, for its status line."""
        return f"{len(result['rows'])} points"

    def figures(self, view) -> list:
        """The Bokeh figures of ``view`` (a StudyView), wired to its store's sources."""
        return []

    def extra_inputs(self, view) -> list:
        return []

    def applies(self, store, name: str | None) -> bool:
        """Whether the input of field ``name`` (None: the kind's extra inputs) applies to what the store holds
        now; one that does not is hidden (issue 38 item 7: only the inputs that apply)."""
        return True

    def extra_panes(self, view) -> list:
        """Panes shown after the figures (a table)."""
        return []

    def downloads(self, store) -> list:
        """The kind's own downloads beside the common ones: ``(label, css class, write(path), file name)``,
        ``write`` called on a thread (LookupError: nothing to write yet, said in the page)."""
        return []


def register(cls: type) -> type:
    """Add a study view (a class decorator); its kind must be one of the engine's (rotor_core.studies.KINDS)."""
    from rotor_core.studies import kind_of

    kind_of(cls.kind)  # an unknown kind is refused here, not when the page opens
    KIND_VIEWS[cls.view_name] = cls()
    return cls


def kind_view(kind: str) -> KindView:
    for v in KIND_VIEWS.values():
        if v.kind == kind:
            return v
    raise KeyError(f"no study view for kind {kind!r}")
