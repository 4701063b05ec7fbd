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
    from ..report.html import cell_text, param_docs, shown_table, write_html

    _, _, layouts = _bk()
    kind = kind_of(result["kind"])
    rows = result["rows"]
    head = (
        f"<h1>rotor_core {html.escape(kind.title)}</h1><p>{html.escape(code_version())}, "
        f"{_dt.datetime.now().isoformat(timespec='seconds')}; assumptions: {html.escape(result['assumption_text'])}; "
        f"{len(rows)} points in {result['wall_s']:.1f} s" + (" (stopped early)" if result["stopped"] else "") + "</p>"
    )
    blocks = [div(head), *kind.figures(result)]
    cols, table = shown_table(*kind.report_table(result))  # motion in um, unbalance in g mm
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


def study_differences(a: dict, b: dict) -> list:
    """What differs between two studies' configurations: their parameters and machines
    (:func:`~rotor_core.model.diff.configuration_differences`), then their specs' fields (``study: NAME``)."""
    from ..analysis.compare import value_differences
    from ..model.diff import configuration_differences

    out = configuration_differences(a["params"], b["params"])
    return out + [dict(d, name=f"study: {d['name']}") for d in value_differences(a["spec"], b["spec"])]


def study_comparison(a: dict, b: dict) -> dict:
    """Two studies of one kind compared: what differs, and their report tables' B - A at the swept values both
    have (columns and rows)."""
    from ..analysis.compare import table_difference

    if a["kind"] != b["kind"]:
        raise ValueError(f"a {a['kind']} study and a {b['kind']} study cannot be compared point by point")
    kind = kind_of(a["kind"])
    (cols, rows_a), (_, rows_b) = kind.report_table(a), kind.report_table(b)
    dcols, drows = table_difference(cols, rows_a, rows_b)
    return dict(differences=study_differences(a, b), difference_columns=dcols, difference_rows=drows)


def study_comparison_report(a: dict, b: dict, path: str, label_a: str = "A", label_b: str = "B") -> dict:
    """Two studies of one kind as one offline report: B's figures with A's beneath in grey, what differs, B - A
    at the values both have; both results as JSON beside it."""
    from ..report.compare import comparison_report

    kind = kind_of(a["kind"])
    compared = study_comparison(a, b)
    return comparison_report(
        path,
        f"{kind.title}",
        label_a,
        label_b,
        (a["assumption_text"], b["assumption_text"]),
        compared["differences"],
        kind.figures(a),
        kind.figures(b),
        [("B - A at the values both studies have", *_shown_difference(compared))],
        dict(a=a, b=b, difference_columns=compared["difference_columns"], difference_rows=compared["difference_rows"]),
    )


def _shown_difference(compared: dict) -> tuple[list, list]:
    """The B - A table in the units the report shows (its columns are "NAME: B - A")."""
    from ..report.html import shown_column

    cols, rows = compared["difference_columns"], compared["difference_rows"]
    parts = [c.rsplit(": B - A", 1) for c in cols]
    scales = [shown_column(p[0])[1] for p in parts]
    heads = [shown_column(p[0])[0] + (": B - A" if len(p) > 1 else "") for p in parts]
    return heads, [[v * k if isinstance(v, float) else v for v, k in zip(r, scales)] for r in rows]
