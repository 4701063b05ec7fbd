"""The dashboard session's limits and the names a shared link carries (one place, read by the session's parts)."""

from __future__ import annotations

import numpy as np

from rotor_core.live import RunChunk
from rotor_core.params import live_params
from rotor_core.studies import StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick

# Changing any of these starts a new run (latest wins); the rest are set in the advanced section.
LIVE_PARAMS = live_params()
#: the operating point a preset switch keeps (the preset changes the model, not where it runs)
OPERATING_POINT = ("speed_rpm", "base_frequency_hz", "base_amplitude_m", "base_direction", "unbalance_kgm")
#: the first view: the paper's machine at its operating point, shaken at 100 Hz, 0.2 mm
#: the longest value (and name) a link's query may hold: longer ones are refused before they are parsed
MAX_LINK_VALUE = 200
FIRST_VIEW = dict(speed_rpm=4200.0, base_frequency_hz=100.0, base_amplitude_m=2e-4)
#: session settings a shared link carries besides the live parameters
SHARED_SESSION = ("machine", "preset", "run_seconds", "orbit_node", "view")
STUDY_EVENTS = (StudyStarted, StudyPoint, StudyCurve, StudyTick, StudyDone)
#: a study view's settings a shared link carries (as ``<kind>.<name>``), beside its kind's own (KindView.shared)
SHARED_STUDY = ("start", "stop", "n", "duration_s", "max_discard_s")
#: an uploaded foundation record above this is refused (the page's upload limit)
MAX_RECORD_BYTES = 100_000
#: a record's samples in the page (the command line takes 2,000,000): read again on the server's loop when its
#: study starts, so a 100 kB archive of zeros may not be two million rows there
MAX_RECORD_ROWS = 200_000
#: the dashboard refuses a run above this many time steps (about a minute of one core at 3 us a step); the CLI
#: runs more with --yes
MAX_RUN_STEPS = 2e7
#: an uploaded parameters file above this is refused (one is ~3 kB); the page says so beside the upload box, and
#: the browser's upload box refuses a larger file before sending it
MAX_UPLOAD_BYTES = 100_000
#: every serving command's --websocket-max-message-size (the README's, scripts/serve.sh's, the tests'): the
#: largest message the server takes from a browser. An upload at MAX_UPLOAD_BYTES is one message of about 4/3 of
#: it (base64); Bokeh's default, 20 MB, let any client push 20 MB messages at the server.
WEBSOCKET_MAX_MESSAGE_BYTES = 1_000_000
EXPORT_TIMEOUT_S = 120.0  # an export the worker has not written by then is reported as failed
ORBIT_ROLLOVER = 6000
WAVE_ROLLOVER = 4000
OVERLAY_COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]


def shared_fields(kind: str) -> tuple:
    """What a link carries of a study view's settings."""
    from .kinds import kind_view

    return SHARED_STUDY + kind_view(kind).shared_fields()


def shown_value(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float)) and not isinstance(v, bool) else str(v)


def merge_chunks(chunks: list[RunChunk]) -> RunChunk:
    last = chunks[-1]
    return RunChunk(
        *(np.concatenate([getattr(c, k) for c in chunks]) for k in ("t", "x", "y")), last.progress, last.sim_t
    )
