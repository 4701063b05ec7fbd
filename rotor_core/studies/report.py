"""One study's offline report: what it ran and on what assumptions, its kind's figures (``StudyKind.figures``)
and table (``StudyKind.report_table``), its parameters; the study as JSON beside it."""

from __future__ import annotations

import datetime as _dt
import html
import json
import os

from ..atomic import atomic_open
from .engine import kind_of

#: the most table rows the report shows (the CSV export has them all)
REPORT_ROWS = 500


def study_report(result: dict, path: str) -> dict:
    """Write the study ``result`` (a StudyDone's) as offline HTML at ``path`` and JSON beside it; their paths."""
    from ..report import code_version, jsonable
    from ..report import sections as sec
    from ..report.figures import _bk, div
    from ..report.html import cell_text, param_docs, write_html

    _, _, layouts = _bk()
    kind = kind_of(result["kind"])
    rows = result["rows"]
    head = (
        f"<h1>rotor_core {html.escape(kind.title)}</h1><p>{html.escape(code_version())}, "
        f"{_dt.datetime.now().isoformat(timespec='seconds')}; assumptions: {html.escape(result['assumption_text'])}; "
        f"{len(rows)} points in {result['wall_s']:.1f} s" + (" (stopped early)" if result["stopped"] else "") + "</p>"
    )
    blocks = [div(head), *kind.figures(result)]
    cols, table = kind.report_table(result)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(cell_text(v))}</td>" for v in row) + "</tr>" for row in table[:REPORT_ROWS]
    )
    heads = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    blocks.append(div(f"<h3>Points</h3><table border=1 cellpadding=3><tr>{heads}</tr>{body}</table>"))
    from .snippet import result_snippet

    snippet = html.escape(result_snippet(result))
    blocks.append(div(f"<h3>Reproduce in Python</h3><pre class='snippet'>{snippet}</pre>"))
    blocks.append(sec.params_block(result["params"], param_docs(), "Parameters"))
    write_html(layouts.column(*blocks), path, f"rotor_core {kind.name} study")
    data_path = os.path.splitext(path)[0] + ".json"
    with atomic_open(data_path) as fh:
        json.dump(jsonable(dict(result, version=code_version())), fh)
    return dict(html=path, data=data_path)
