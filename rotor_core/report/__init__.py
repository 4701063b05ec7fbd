"""Static, fully offline reports: :func:`studies_report` (the paper's studies) and :func:`run_report` (one run).

``figures`` holds the Bokeh figure functions (the dashboard draws with the same ones), ``sections`` the
paper-versus-model sections whose sentences are computed from the data, ``html`` the writer.
"""

from .html import code_version, jsonable, run_report, studies_report

__all__ = ["code_version", "jsonable", "run_report", "studies_report"]
