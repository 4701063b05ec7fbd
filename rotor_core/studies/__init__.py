"""Studies: one engine for every study kind, and the paper's figures.

- :mod:`.engine`: the registry of kinds (``KINDS``, ``register``), typed specs (``study_spec``), one generator per
  study (``run_study``) and where its cases run (``Context``: this process, local processes or Dask).
- one module per kind, each its spec, its generator, its export table, summary sentence and report figures:
  :mod:`.response` (frequency response), :mod:`.runup`, :mod:`.campbell`, :mod:`.bifurcation`,
  :mod:`.environment`, :mod:`.frc` (the harmonic-balance curve, ``rotor-core frc``), :mod:`.ring_design` (the
  rings' stiffness and loss factor searched, ``rotor-core design-rings``).
- :mod:`.events` (what a study yields), :mod:`.export` (CSV, NPZ), :mod:`.report` (one study's offline report).
- :mod:`.paper`: the paper's figures and table as named studies (``rotor-core reproduce``).

The CLI, the offline report and the dashboard's worker all run studies through :func:`run_study`.
"""

from . import bifurcation, campbell, criticals, environment, frc, response, ring_design, runup  # noqa: F401  (registers)
from .engine import KINDS, Context, StudyKind, kind_of, register, run_study, run_to_end, spec_fields, study_spec
from .events import StudyCurve, StudyDone, StudyPoint, StudyStarted, StudyTick
from .export import study_csv, study_npz, study_table
from .report import study_report
from .spec import MAX_POINTS, Spec

__all__ = [
    "KINDS",
    "MAX_POINTS",
    "Context",
    "Spec",
    "StudyCurve",
    "StudyDone",
    "StudyKind",
    "StudyPoint",
    "StudyStarted",
    "StudyTick",
    "kind_of",
    "register",
    "run_study",
    "run_to_end",
    "spec_fields",
    "study_csv",
    "study_npz",
    "study_report",
    "study_spec",
    "study_table",
]
