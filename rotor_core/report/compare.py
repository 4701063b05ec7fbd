"""A/B comparison in figures and reports (issue 38 item 3): result A drawn in grey beneath B in each of B's
figures, and an offline report with both, what differs between them and B - A.

:func:`overlay` copies every glyph of one figure onto another (a new source holding the same data, the glyph
restyled); the page pins a result by overlaying its live figures' data, the report by overlaying the figures
drawn from A's result onto B's. Figures are paired by title, then by position."""

from __future__ import annotations

import datetime as _dt
import html
import os

from .figures import _bk, div

#: how A is drawn beneath B
PINNED_COLOR = "#8c8c8c"
PINNED_ALPHA = 0.55
_COLOR_PROPS = ("line_color", "fill_color", "color", "hatch_color")
_ALPHA_PROPS = ("line_alpha", "fill_alpha")


def plots(block) -> list:
    """The figures inside a Bokeh layout (a figure, a row or column, a grid), in order."""
    _, models, _ = _bk()
    if isinstance(block, models.Plot):
        return [block]
    children = getattr(block, "children", None)
    if children is None:
        return []
    out = []
    for child in children:
        out += plots(child[0] if isinstance(child, tuple) else child)
    return out


def overlay(target, pinned, label: str = "A", sources=None) -> list:
    """Draw ``pinned``'s glyphs on ``target`` beneath its own, grey (their data copied into new sources: the
    pinned figure may change afterwards); a legend entry ``label`` where ``target`` has a legend; ``sources``:
    only the glyphs drawn from these. The renderers added (named "pinned", to remove them again); a pinned
    figure's own pinned renderers are not copied."""
    _, models, _ = _bk()
    added = []
    for r in pinned.renderers:
        if not isinstance(r, models.GlyphRenderer) or not isinstance(r.data_source, models.ColumnDataSource):
            continue
        if r.name == "pinned" or (sources is not None and r.data_source not in sources):
            continue
        glyph = r.glyph.clone()
        for prop in _COLOR_PROPS:
            if prop in glyph.properties() and getattr(glyph, prop) is not None:
                setattr(glyph, prop, PINNED_COLOR)
        for prop in _ALPHA_PROPS:
            if prop in glyph.properties():
                value = getattr(glyph, prop)
                setattr(glyph, prop, PINNED_ALPHA * value if isinstance(value, (int, float)) else PINNED_ALPHA)
        data = {k: list(v) for k, v in r.data_source.data.items()}
        added.append(models.GlyphRenderer(data_source=models.ColumnDataSource(data), glyph=glyph, name="pinned"))
    target.renderers = added + list(target.renderers)
    legends = [x for x in target.center + target.right if isinstance(x, models.Legend)]
    if added and legends:
        legends[0].items = [models.LegendItem(label=label, renderers=[added[0]]), *legends[0].items]
    return added


def overlay_blocks(blocks_b: list, blocks_a: list, label: str = "A") -> int:
    """Overlay each figure of the layouts ``blocks_a`` on the figure of ``blocks_b`` with the same title (else at
    the same position, where both have as many figures); the number of figures overlaid."""
    figs_b = [f for b in blocks_b for f in plots(b)]
    figs_a = [f for b in blocks_a for f in plots(b)]
    by_title: dict = {}
    for f in figs_a:
        by_title.setdefault(f.title.text if f.title is not None else "", []).append(f)
    done = 0
    for i, fb in enumerate(figs_b):
        same = by_title.get(fb.title.text if fb.title is not None else "")
        fa = same.pop(0) if same else (figs_a[i] if len(figs_a) == len(figs_b) else None)
        if fa is not None:
            overlay(fb, fa, label)
            done += 1
    return done


def _cell(v) -> str:
    from .html import cell_text

    return html.escape(cell_text(v))


def table_html(cols: list, rows: list, title: str, limit: int = 400) -> str:
    heads = "".join(f"<th>{html.escape(str(c))}</th>" for c in cols)
    body = "".join("<tr>" + "".join(f"<td>{_cell(v)}</td>" for v in row) + "</tr>" for row in rows[:limit])
    more = f"<p>{len(rows) - limit} more rows in the JSON beside this report</p>" if len(rows) > limit else ""
    table = f"<table border=1 cellpadding=3 style='font-size:9pt'><tr>{heads}</tr>{body}</table>"
    return f"<h3>{html.escape(title)}</h3>{table}{more}"


def differences_html(differences: list, label_a: str, label_b: str) -> str:
    """The configurations' differences as a table (or the sentence that there are none)."""
    if not differences:
        return "<h3>What differs</h3><p>The two configurations have the same parameters and machine.</p>"
    rows = [[d["name"], d["a"], d["b"]] for d in differences]
    return table_html(["parameter", f"A: {label_a}", f"B: {label_b}"], rows, f"What differs ({len(rows)})")


def comparison_report(
    path: str,
    title: str,
    label_a: str,
    label_b: str,
    assumptions: tuple[str, str],
    differences: list,
    blocks_a: list,
    blocks_b: list,
    tables: list,
    data: dict,
    head_extra: tuple = (),
) -> dict:
    """Write the comparison of A and B as offline HTML at ``path`` (JSON ``data`` beside it): what each rests
    on, what differs, ``tables`` (``(title, cols, rows)``: measures, B - A), then B's figures with A's beneath
    (``blocks_*``: the layouts each result's own report draws); ``head_extra``: layouts shown before the figures
    (both machines' drawings). The written paths."""
    import json

    from ..atomic import atomic_open
    from .html import code_version, jsonable, write_html

    _, _, layouts = _bk()
    overlaid = overlay_blocks(blocks_b, blocks_a, f"A: {label_a}")
    head = (
        f"<h1>rotor_core comparison: {html.escape(title)}</h1><p>{html.escape(code_version())}, "
        f"{_dt.datetime.now().isoformat(timespec='seconds')}</p>"
        f"<p><b>A</b> ({html.escape(label_a)}), drawn grey beneath B in {overlaid} figures; assumptions: "
        f"{html.escape(assumptions[0])}</p><p><b>B</b> ({html.escape(label_b)}); assumptions: "
        f"{html.escape(assumptions[1])}</p>"
    )
    blocks = [div(head), div(differences_html(differences, label_a, label_b))]
    blocks += [div(table_html(cols, rows, t)) for t, cols, rows in tables if cols]
    blocks += [*head_extra, *blocks_b]
    write_html(layouts.column(*blocks), path, f"rotor_core comparison: {title}")
    data_path = os.path.splitext(path)[0] + ".json"
    with atomic_open(data_path) as fh:
        json.dump(jsonable(dict(data, differences=differences, version=code_version())), fh)
    return dict(html=path, data=data_path)


def run_comparison_report(
    path: str, result_a, steady_a, result_b, steady_b, measures: list, differences: list, labels=("A", "B")
) -> dict:
    """Two runs as one offline report (``simulate --compare``, the page's pinned run): B's orbit, waveforms and
    spectra with A's beneath in grey, both machines drawn where they differ, what differs, and the measures as A,
    B and B - A (``measures``: :func:`~rotor_core.analysis.compare.measure_rows`)."""
    from ..params import assumption_text
    from .html import run_figures

    blocks = []
    for result, steady in ((result_a, steady_a), (result_b, steady_b)):
        figs = run_figures(result, steady)
        drawn = result.params.get("model", "paper") != "paper"
        blocks.append((figs[:1] if drawn else [], figs[1:] if drawn else figs))
    (drawing_a, figs_a), (drawing_b, figs_b) = blocks
    same_machine = result_a.params.get("model") == result_b.params.get("model")
    drawings = drawing_b if same_machine else [d for pair in zip(("A", "B"), (drawing_a, drawing_b)) for d in pair[1]]
    from .html import shown_column

    rows = []
    for m in measures:  # motion in um (the JSON beside keeps SI)
        name, k = shown_column(m["name"])
        rows.append([name, m["a"] * k, m["b"] * k, m["difference"] * k])
    summary = lambda s: {k: v for k, v in s.to_dict().items() if not isinstance(v, (list, dict))}  # noqa: E731
    return comparison_report(
        path,
        "two runs",
        labels[0],
        labels[1],
        (assumption_text(result_a.params), assumption_text(result_b.params)),
        differences,
        figs_a,
        figs_b,
        [("Measures at the node: A, B and B - A", ["measure", "A", "B", "B - A"], rows)],
        dict(
            a=dict(summary=summary(steady_a), params=result_a.params),
            b=dict(summary=summary(steady_b), params=result_b.params),
            measures=measures,
        ),
        head_extra=tuple(drawings),
    )
