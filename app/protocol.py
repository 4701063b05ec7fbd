"""The messages between a dashboard session (server side) and its worker process, as dataclasses.

Session -> worker: :class:`Run`, :class:`Study`, :class:`Batch`, :class:`Cancel`, :class:`ExportRequest`, :class:`Stop`.
Worker -> session: :class:`Ready` once, then per job :class:`Event` (a :mod:`rotor_core.live` event:
RunStarted, RunChunk, RunSpectrum, RunModes, RunDone, or a
:mod:`rotor_core.studies` event), :class:`BatchItem`, :class:`BatchDone`,
:class:`Cancelled`, :class:`Failed`, and :class:`Exported` answering an :class:`ExportRequest`.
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
    """A study (:mod:`rotor_core.studies`): its events come back as :class:`Event`, like a run's."""

    job: int
    params: dict  # RotorParams.values()
    spec: dict  # the kind's spec fields with its kind (rotor_core.studies.Spec.to_dict)
    workers: int = 1  # processes for its cases (1: in the worker itself)
    scheduler: str | None = None  # a Dask scheduler address: the cases run there


@dataclass
class Cancel:
    job: int


@dataclass
class ExportRequest:
    """Write the last finished run's (or study's) file at ``path``: the worker holds the result, so the server's
    process only waits on the pipe (formatting a 35 MB CSV on a server thread held /liveness 2.6 s)."""

    token: str
    kind: str  # "csv", "npz", "report" or "compare" (A's and B's report)
    path: str  # written whole or not at all (rotor_core.atomic)
    job: int  # the run's (or study's) job: the worker writes only the result of that job
    study: str | None = None  # a study kind: that study's result; None: the run's
    source: object = None  # the result itself, when the worker said it does not hold that job's (a new worker)
    pinned: object = None  # kind "compare": the result pinned as A (B is the job's)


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
class Exported:
    token: str
    missing: bool = False  # the worker does not hold that job's result (ask again with ``source``)
    error: str = ""  # the file could not be written: why
