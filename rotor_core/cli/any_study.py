"""``rotor-core study KIND``: any registered study of the engine (rotor_core.studies) with its spec's fields as
``--field NAME=VALUE``, the command each study view of the page shows (its rows the view's, to the last bit);
``--compare`` runs a second configuration B beside it and reports both and B - A. The named commands (``frc``,
``runup``, ``campbell``, ``bifurcation``) keep their own flags and texts."""

from __future__ import annotations

import copy

from .common import (
    EXIT_INCOMPLETE,
    EXIT_OK,
    BadInput,
    check_output,
    check_scheduler,
    confirm_cost,
    json_text,
    params_from,
    parse_setting,
    set_param,
    study_result,
)


def add_compare_flags(sp) -> None:
    sp.add_argument(
        "--compare",
        metavar="NAME|FILE",
        help="run a second configuration B on the same flags with this machine (a built-in or a model file; "
        "'paper' for the paper's) and report both, what differs and B - A",
    )
    sp.add_argument(
        "--compare-set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="B's parameter NAME set to VALUE (repeatable; with or without --compare)",
    )


def compared_params(args):
    """B's parameters for ``--compare``/``--compare-set`` (None: no comparison asked): the same flags as A's
    with B's machine, then each ``--compare-set``."""
    if not args.compare and not args.compare_set:
        return None
    b = copy.copy(args)
    if args.compare:
        b.model = args.compare
    q = params_from(b)
    for item in args.compare_set:
        try:
            name, value = parse_setting(item)
        except BadInput as e:
            raise BadInput(str(e).replace("--set", "--compare-set", 1)) from None
        set_param(q, name, value, f"--compare-set {name}")
    try:
        q.check()
    except ValueError as e:
        raise BadInput(f"--compare: {e}") from None
    return q


def compare_labels(args) -> tuple[str, str]:
    """A's and B's names in a comparison: the machine each runs, B's changed parameters after it."""
    from ..report.command_line import shown_model

    a = shown_model(args.model or "paper")
    b = shown_model(args.compare) if args.compare else a
    return a, ", ".join([b, *args.compare_set])


def differences_text(differences: list, limit: int = 30) -> list[str]:
    """What differs, a line each (``limit`` of them, and how many more)."""
    if not differences:
        return ["  nothing differs: the same parameters and machine"]
    lines = [f"  {d['name']}: A {d['a']!r}, B {d['b']!r}" for d in differences[:limit]]
    if len(differences) > limit:
        lines.append(f"  ... and {len(differences) - limit} more (--json or --report lists them all)")
    return lines


def study_command(args) -> int:
    from ..studies import KINDS, Context, kind_of, study_csv, study_report, study_spec
    from ..studies.snippet import field_value

    if args.kind not in KINDS:
        raise BadInput(f"study: unknown kind {args.kind[:40]!r}; one of {', '.join(sorted(KINDS))}")
    fields = {}
    for item in args.field:
        if "=" not in item:
            raise BadInput(f"--field: expected NAME=VALUE, got {item[:60]!r}")
        name, text = (part.strip() for part in item.split("=", 1))
        fields[name] = field_value(text)
    p = params_from(args)
    q = compared_params(args)
    try:
        spec = study_spec(args.kind, **fields)
    except (TypeError, ValueError) as e:  # an unknown field, a missing one, a bad value
        raise BadInput(f"study {args.kind}: {e}") from None
    check_output(args.out, ".csv", "--out")
    check_output(args.report, ".html", "--report")
    if args.scheduler:
        check_scheduler(args.scheduler)
    for params in (p, q) if q is not None else (p,):
        try:
            spec.check(params)
        except ValueError as e:
            raise BadInput(("--compare: " if params is q else "") + str(e)) from None
        confirm_cost(args, spec.estimated_steps(params), f"this {args.kind} study")
    ctx = Context(workers=args.workers, scheduler=args.scheduler)
    kind = kind_of(args.kind)
    result = study_result(args, p, spec, kind.name, ctx)
    other = study_result(args, q, spec, f"{kind.name} B", ctx) if q is not None else None
    if other is None:
        if args.out:
            from ..atomic import atomic_open

            with atomic_open(args.out, "w", newline="") as fh:
                fh.write(study_csv(result))
        if args.report:
            study_report(result, args.report)
        if args.json:
            print(json_text(result))
        else:
            print(f"{kind.title}: {kind.summary(result)}")
            print(f"assumptions: {result['assumption_text']}")
            stopped = " (stopped)" if result["stopped"] else ""
            print(f"{len(result['rows'])} points in {result['wall_s']:.1f} s{stopped}")
            for path in filter(None, (args.out, args.report)):
                print(f"wrote {path}")
    else:
        from ..studies.report import study_comparison, study_comparison_report

        compared = study_comparison(result, other)
        if args.out:
            raise BadInput("--out: with --compare, write --report (both studies and B - A) or --json")
        if args.report:
            study_comparison_report(result, other, args.report, *compare_labels(args))
        if args.json:
            print(json_text(dict(a=result, b=other, **compared)))
        else:
            print(f"{kind.title}, A and B")
            print(f"A: {kind.summary(result)}")
            print(f"B: {kind.summary(other)}")
            print("what differs:")
            print("\n".join(differences_text(compared["differences"])))
            cols, rows = compared["difference_columns"], compared["difference_rows"]
            print(f"B - A at the {len(rows)} values both have" + (":" if rows else " (none shared)"))
            for row in rows[:12]:
                print("  " + ", ".join(f"{c} {v:.4g}" for c, v in zip(cols, row) if v is not None))
            if args.report:
                print(f"wrote {args.report}")
    incomplete = any(r.get("converged") is False for res in (result, other) if res for r in res["rows"])
    return EXIT_INCOMPLETE if incomplete else EXIT_OK
