"""The messages between a dashboard session (server side) and its worker process, as dataclasses.

Session -> worker: :class:`Run`, :class:`Study`, :class:`Batch`, :class:`Cancel`, :class:`ReportRequest`, :class:`Stop`.
Worker -> session: :class:`Ready` once, then per job :class:`Event` (a :mod:`rotor_core.live` event:
RunStarted, RunChunk, RunSpectrum, RunModes, RunDone, or a
:mod:`rotor_core.live_studies` event), :class:`BatchItem`, :class:`BatchDone`,
:class:`Cancelled`, :class:`Failed`, and :class:`Report` answering a :class:`ReportRequest`.
Everything crosses the pipe pickled; a new message is a new dataclass here and a handler in the session.
"""

from __future__ import annotations

from dataclasses import dataclass, field

# ---------------------------------------------------------------------------------------------- to the worker


@dataclass
class Run:
    job: int
    params: dict  # RotorParams.values()
    options: dict = field(default_factory=dict)  # rotor_core.live.RunOptions fields


@dataclass
class Batch:
    """Several short runs in sequence (the paper's Fig. 10 set): their final orbits, for overlays."""

    job: int
    items: list  # [(label, params dict)]
    run_s: float = 1.0
    window_s: float = 0.2


@dataclass
class Study:
    """A study (:mod:`rotor_core.live_studies`): its events come back as :class:`Event`, like a run's."""

    job: int
    params: dict  # RotorParams.values()
    spec: dict  # rotor_core.live_studies.StudySpec fields
    workers: int = 1  # processes for its cases (1: in the worker itself)
    scheduler: str | None = None  # a Dask scheduler address: the cases run there


@dataclass
class Cancel:
    job: int


@dataclass
class ReportRequest:
    token: str
    study: str | None = None  # a study kind: that study's last result; None: the last run


@dataclass
class Stop:
    pass


# ---------------------------------------------------------------------------------------------- from the worker


@dataclass
class Ready:
    pid: int


@dataclass
class Event:
    job: int
    event: object  # a rotor_core.live event


@dataclass
class BatchItem:
    job: int
    label: str
    x: object  # array [m]
    y: object
    index: int
    count: int
    diverged_at_s: float | None  # None: bounded


@dataclass
class BatchDone:
    job: int


@dataclass
class Cancelled:
    job: int


@dataclass
class Failed:
    job: int
    text: str


@dataclass
class Report:
    token: str
    html: bytes | None  # None: no finished run to report, or it could not be made (error says why)
    error: str = ""
