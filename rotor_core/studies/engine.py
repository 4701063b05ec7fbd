"""One study engine: a registry of study kinds, one generator per study, one runner for the cases.

A kind is a :class:`StudyKind` registered under its name (``register``): its spec class, its generator of
events (``run``), and what it hands the reports: its export table (``table``), its summary sentence (``summary``,
computed words only) and its report figures (``figures``). The CLI, the offline report and the dashboard take
every kind through :func:`run_study`, :func:`~rotor_core.studies.export.study_csv` and these hooks, so a new
kind is one module that registers itself (``tests/test_study_engine.py`` adds one from a test file).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, fields

from ..params import RotorParams, assumption_text, assumptions
from .events import StudyDone
from .spec import Spec

#: the registered kinds, by name, in the order they were registered
KINDS: dict[str, StudyKind] = {}


@dataclass
class Context:
    """Where a study's cases run and how the caller ends it: ``workers`` (1: this process, None or n: local
    processes), ``scheduler`` (a Dask address), ``tick_s`` (a :class:`StudyTick` at least this often while cases
    run elsewhere), ``interrupt()`` (optional: looked at inside long work between two events), ``progress(fraction)``
    (optional: called inside long work that yields no event on the way, such as an arclength curve)."""

    workers: int | None = 1
    scheduler: str | None = None
    tick_s: float = 0.2
    interrupt: Callable[[], bool] | None = None
    progress: Callable[[float], None] | None = None

    def cases(self, func, payloads: list):
        """Each case's ``(index, result)`` as it finishes, ``None`` while waiting (see ``cases.iter_cases``)."""
        from ..cases import iter_cases

        return iter_cases(func, payloads, workers=self.workers, scheduler=self.scheduler, tick_s=self.tick_s)

    def interrupted(self) -> bool:
        return self.interrupt is not None and self.interrupt()


class StudyKind:
    """A study kind: subclass, set ``name``, ``title`` and ``spec``, write ``run``; ``register(Kind())``."""

    name: str = ""
    title: str = ""  # in words, for headings
    spec: type[Spec] = Spec

    def run(self, p: RotorParams, spec: Spec, ctx: Context) -> Iterator:
        """Yield StudyStarted, StudyPoint ... and last :func:`finish`'s StudyDone; a StopRun thrown in ends the
        study with what it has (``stopped=True``)."""
        raise NotImplementedError

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        """The study's rows flattened to a table (header, rows), for CSV and NPZ."""
        cols = sorted({k for r in result["rows"] for k, v in r.items() if not isinstance(v, (list, dict))})
        return cols, [[r.get(c) for c in cols] for r in result["rows"]]

    def report_table(self, result: dict) -> tuple[list[str], list[list]]:
        """The table the offline report shows (by default the export table)."""
        return self.table(result)

    def summary(self, result: dict) -> str:
        """What the finished study found, from its rows (no fixed sentences)."""
        return f"{len(result['rows'])} points"

    def figures(self, result: dict) -> list:
        """The report's Bokeh models for this study (imported here only: Bokeh is optional)."""
        return []


def register(kind: StudyKind) -> StudyKind:
    """Add ``kind`` to the registry (a later one of the same name replaces it)."""
    if not kind.name or not (isinstance(kind.spec, type) and issubclass(kind.spec, Spec)):
        raise TypeError("register: a study kind needs a name and a Spec subclass")
    kind.spec.kind = kind.name
    KINDS[kind.name] = kind
    return kind


def kind_of(name: str) -> StudyKind:
    try:
        return KINDS[name]
    except KeyError:
        raise ValueError(f"study: unknown kind {name!r}; one of {', '.join(KINDS)}") from None


def spec_fields(kind: str) -> list[str]:
    """The fields a kind's spec takes (besides its kind)."""
    return [f.name for f in fields(kind_of(kind).spec)]


def study_spec(kind: str, *args, **values) -> Spec:
    """The typed spec of ``kind`` (ValueError, one line, for an unknown kind or a field it does not take)."""
    cls = kind_of(kind).spec
    known = set(spec_fields(kind))
    unknown = sorted(set(values) - known)
    if unknown:
        raise ValueError(f"{kind} study: no field {', '.join(unknown)}; it takes {', '.join(sorted(known))}")
    return cls(*args, **values)


def run_study(p: RotorParams, spec: Spec, ctx: Context | None = None) -> Iterator:
    """The study ``spec`` as a generator of events (checked first: ValueError before anything runs).

    Closing the generator cancels it; throwing :class:`~rotor_core.live.StopRun` into it ends it with what it has
    (``stopped=True``); ``ctx.interrupt`` lands inside work that runs long between two events (a harmonic-balance
    point), so a caller's Stop lands within about a second."""
    kind = kind_of(spec.kind)
    if not isinstance(spec, kind.spec):
        raise TypeError(f"run_study: a {spec.kind} study needs a {kind.spec.__name__}")
    spec.check(p)
    return kind.run(p, spec, ctx or Context())


def run_to_end(p: RotorParams, spec: Spec, ctx: Context | None = None, on_event=None) -> dict:
    """Run a study to its end and return its result dict (``on_event(event)`` sees each event on the way)."""
    result = None
    events = run_study(p, spec, ctx)
    try:
        for event in events:
            if on_event is not None:
                on_event(event)
            if isinstance(event, StudyDone):
                result = event.result
    finally:
        events.close()  # an exception on the way (Ctrl-C) cancels the cases still running
    return result


def finish(spec: Spec, p: RotorParams, rows: list, meta: dict, stopped: bool, t0: float) -> StudyDone:
    """The study's last event: every kind's result has the same keys."""
    wall = time.perf_counter() - t0
    result = dict(
        kind=spec.kind,
        spec=spec.to_dict(),
        rows=rows,
        meta=meta,
        assumptions=assumptions(p),
        assumption_text=assumption_text(p),
        params=p.values(),
        stopped=stopped,
        wall_s=wall,
    )
    return StudyDone(spec.kind, result, stopped, wall)
