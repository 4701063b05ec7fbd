"""What every command shares: bad input (one line, exit 2), the parameters from flags, the checks of
paths, costs and durations, the progress bar on a terminal, and running a study of the engine to its end.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Never

import param

from ..params import FIELDS, MAX_PARAMS_TEXT, RotorParams, flag_params

#: sweep flags: the parameter flags of every command, but the time step (a sweep sets it per case)
SWEEP_ALIASES = {flag: name for flag, name in flag_params().items() if flag != "--dt"}


EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_DIVERGED = 0, 1, 2, 3
EXIT_INCOMPLETE = 4  # a curve ran, but some of its points have no answer (the harmonic balance did not converge)


def plain_json(obj, default=float):
    """``obj`` as standard JSON's types, every float at full precision: NaN and infinities (a verdict's unknown
    frequency, a rate not computed) become null, since JSON has no such numbers and JavaScript's ``JSON.parse``
    refuses Python's ``NaN``; numpy scalars and arrays become numbers and lists; anything else goes through
    ``default`` first (``float``, or ``str`` for a sweep's labels)."""
    import numpy as np

    if isinstance(obj, dict):
        return {str(k): plain_json(v, default) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain_json(v, default) for v in obj]
    if isinstance(obj, np.ndarray):
        return plain_json(obj.tolist(), default)
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if obj is None or isinstance(obj, str):
        return obj
    return plain_json(default(obj), default)


def json_text(obj, default=float) -> str:
    """The command line's JSON (printed or written): standard JSON, :func:`plain_json`'s conversion."""
    return json.dumps(plain_json(obj, default), allow_nan=False)


class BadInput(Exception):
    """A user input error: printed as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    def error(self, message) -> Never:  # one line, no usage dump
        raise BadInput(f"{self.prog}: {message}")


def _range_text(p: RotorParams, name: str) -> str:
    lo, hi = p.param[name].bounds
    return f"[{lo:g}, {hi:g}]"


def set_param(p: RotorParams, name: str, value, flag: str) -> None:
    """Set one parameter, turning any rejection into a one-line BadInput naming the flag and its range."""
    par = p.param[name]
    if isinstance(value, float) and not math.isfinite(value):
        raise BadInput(f"{flag}: must be a finite number, got {value}")
    bounds = getattr(par, "bounds", None)
    if bounds is not None and value is not None:
        lo, hi = bounds
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise BadInput(
                f"{flag}: {value:g} is outside the allowed range {_range_text(p, name)} ({par.doc.split('.')[0]})"
            )
    try:
        setattr(p, name, value)
    except ValueError as e:
        raise BadInput(f"{flag}: {e}") from None


def add_flag(sp, name: str, **kw) -> None:
    """An argparse option for parameter ``name``, its flag, help and type from its one declaration."""
    f = FIELDS[name]
    par = RotorParams.param[name]
    if hasattr(par, "objects") and not isinstance(par.objects, dict) and par.objects:
        kw.setdefault("choices", list(par.objects))
    elif name == "n_elements":
        kw.setdefault("type", int)
    else:
        kw.setdefault("type", float)
    kw.setdefault("help", f.help(RotorParams, name))
    sp.add_argument(f.flag, dest=name, **kw)


def add_common(sp, speed=True) -> None:
    sp.add_argument(
        "--preset", default="paper", choices=sorted(RotorParams.PRESETS), help="parameter preset (default: paper)"
    )
    add_model(sp)
    if speed:
        add_flag(sp, "speed_rpm")
    add_flag(sp, "n_elements")
    add_flag(sp, "ring_model")
    add_flag(sp, "loss_factor")
    sp.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other RotorParams parameter, e.g. --set rayleigh_xi1=0.02 (repeatable; 'none' for a "
        "derived default such as b_n)",
    )
    sp.add_argument(
        "--params", metavar="FILE.json", help="start from parameters saved as JSON (the dashboard's download)"
    )
    sp.add_argument("--json", action="store_true", help="print JSON instead of text")


def add_model(sp) -> None:
    from ..model.builtin import NAMES

    sp.add_argument(
        "--model",
        metavar="NAME|FILE",
        help=f"the machine: {', '.join(NAMES)} (built in), or a model file or ROSS Rotor.save() file (TOML); "
        "default: paper, from the preset and its knobs",
    )


def _bind_model(p: RotorParams, args) -> None:
    """Set the machine --model names; a paper knob given beside another model is refused (the file gives it)."""
    from ..model.resolve import MODEL_KNOBS

    spec = getattr(args, "model", None)
    if spec is None:
        return
    given = [f for f, name in flag_params().items() if name in MODEL_KNOBS and getattr(args, name, None) is not None]
    given += [
        f"--set {item.split('=', 1)[0].strip()}"
        for item in getattr(args, "set", None) or []
        if item.split("=", 1)[0].strip() in MODEL_KNOBS
    ]
    bind_to(p, spec, given)


def bind_to(p: RotorParams, spec: str, paper_knobs: list[str]) -> RotorParams:
    """``p`` bound to the machine ``spec`` (a built-in name or a file, checked here); ``paper_knobs``: the paper's
    knobs the command line also gave, refused beside any other machine."""
    from ..model.builtin import NAMES
    from ..model.resolve import PAPER, bind_model

    if spec == "":
        raise BadInput("--model: empty; give a built-in name or a file")
    if spec != PAPER:
        if paper_knobs:
            raise BadInput(
                f"{paper_knobs[0]}: describes the paper's machine; with --model {spec} the model file gives it (edit "
                "the file, or write one that extends it)"
            )
        if spec not in NAMES:
            _check_input_file(spec, "--model")
    try:
        return bind_model(p, spec)
    except ValueError as e:
        raise BadInput(f"--model: {e}") from None


def parse_setting(item: str):
    """'NAME=VALUE' for --set: (name, value typed as the parameter takes it; 'none' for a derived default)."""
    if "=" not in item:
        raise BadInput(f"--set: expected NAME=VALUE, got {item!r}")
    name, text = (part.strip() for part in item.split("=", 1))
    if name not in RotorParams.param or name == "name":
        raise BadInput(f"--set: unknown parameter {name!r}")
    par = RotorParams.param[name]
    if text.lower() == "none" and getattr(par, "allow_None", False):
        return name, None
    if isinstance(par, param.Selector):
        return name, text
    try:
        value = float(text)
    except ValueError:
        raise BadInput(f"--set {name}: must be a number, got {text!r}") from None
    if isinstance(par, param.Integer):
        if not value.is_integer():
            raise BadInput(f"--set {name}: takes whole numbers, got {text!r}")
        return name, int(value)
    return name, value


def params_from(args) -> RotorParams:
    p = RotorParams.preset(args.preset)
    if getattr(args, "params", None):
        _check_input_file(args.params, "--params")
        try:
            with open(args.params, encoding="utf-8", errors="replace") as fh:
                p = RotorParams.from_json(fh.read(MAX_PARAMS_TEXT + 1))
        except OSError as e:
            raise BadInput(f"--params: cannot read {args.params!r}: {e.strerror}") from None
        except ValueError as e:
            raise BadInput(f"--params: {e}") from None
    _bind_model(p, args)
    for flag, name in flag_params().items():
        value = getattr(args, name, None)
        if value is not None:
            set_param(p, name, value, flag)
    for item in getattr(args, "set", None) or []:
        name, value = parse_setting(item)
        set_param(p, name, value, f"--set {name}")
    try:
        p.check()
    except ValueError as e:
        raise BadInput(str(e)) from None
    return p


def parse_node(text: str, p: RotorParams) -> int:
    """--node: 'mid', a node's index, or on a model a station's name ('fan drive end', 'disk impeller',
    'coupling c1': RotorModel.named_nodes)."""
    if text == "mid":
        return p.middle_node
    named = {}
    if p.model != "paper":
        from ..model.resolve import resolve_model

        named = resolve_model(p.model).named_nodes()
        if text in named:
            return named[text]
    try:
        node = int(text)
    except ValueError:
        stations = [k for k in named if not k.startswith("node ")]
        also = f", or a station: {', '.join(repr(k) for k in stations[:12])}" if stations else ""
        raise BadInput(f"--node: must be 'mid' or an integer in [0, {p.n_elements}]{also}; got {text[:60]!r}") from None
    if not 0 <= node <= p.n_elements:
        raise BadInput(f"--node: {node} is outside the allowed range [0, {p.n_elements}]")
    return node


def study_result(args, p: RotorParams, spec, desc: str, ctx=None, bar=None) -> dict:
    """Run one study of the engine (rotor_core.studies) to its end, its progress on a bar on a terminal (``bar``,
    or a new one); its result. A ValueError from its checks is refused as bad input (one line)."""
    from ..studies import StudyPoint, run_to_end

    try:
        spec.check(p)
    except ValueError as e:
        raise BadInput(str(e)) from None
    bar = bar or progress_bar(args, desc)
    # piped or redirected (no terminal for a bar): one line a point on stderr, so a long study shows it is alive
    lines = bar is None and not getattr(args, "no_progress", False) and not sys.stderr.isatty()
    t0 = time.perf_counter()
    first: list = []  # (points, seconds) at the first point: what the rest's pace is measured from

    def seen(e) -> None:
        if bar and isinstance(e, StudyPoint):
            bar.update_to(e.done / max(e.total, 1))
        elif lines and isinstance(e, StudyPoint) and e.rows:
            said = "; ".join(point_text(r) for r in e.rows[:3]) + ("; ..." if len(e.rows) > 3 else "")
            now = time.perf_counter() - t0
            print(
                f"{desc}: {e.done}/{e.total} after {now:.1f} s: {said}{to_go_text(first, e.done, e.total, now)}",
                file=sys.stderr,
            )

    try:
        return run_to_end(p, spec, ctx, on_event=seen)
    finally:
        if bar:
            bar.close()


def to_go_text(first: list, done: int, total: int, now_s: float) -> str:
    """ ", about N s to go" from the pace of the points after the first (the first holds a curve's solve from
    rest, up to a hundred later points' cost), or "" at the first point (which it records in ``first``)."""
    if not first:
        first.append((done, now_s))
        return ""
    done0, t_first = first[0]
    if done <= done0 or done >= total:
        return ""
    left = (now_s - t_first) / (done - done0) * (total - done)
    return f"; about {left:.0f} s to go" if left < 600 else f"; about {left / 60:.0f} min to go"


def point_text(row: dict) -> str:
    """A study point in a few words for a progress line: its swept value, and whether it converged, its
    verdict or status."""
    key, value = next(iter(row.items()))
    head = f"{key} {value:.6g}" if isinstance(value, (int, float)) and not isinstance(value, bool) else f"{key} {value}"
    if row.get("converged") is False:
        return f"{head} NOT CONVERGED (residual {row.get('residual', float('nan')):.2g})"
    if "stable" in row:
        verdict = {True: "stable", False: "UNSTABLE", None: "no verdict"}.get(row["stable"], str(row["stable"]))
        return f"{head} {verdict}"
    return f"{head} {row['status']}" if "status" in row else head


def progress_bar(args, desc):
    """A tqdm bar on stderr when it is a terminal and JSON is not asked for."""
    if getattr(args, "json", False) or getattr(args, "no_progress", False) or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    bar = tqdm(total=100, desc=desc, unit="%")
    bar.update_to = lambda fraction: bar.update(round(100 * fraction) - bar.n)
    return bar


#: a run or sweep estimated above this many time steps asks for --yes (about 10 min on one core at 3 us a step)
LARGE_STEPS = 2e8


SECONDS_PER_STEP = 3e-6  # the paper model's cost per step on one core (benchmarks/bench_solver.py)


def confirm_cost(args, steps: float, what: str) -> None:
    """Refuse large work unless --yes: print the estimate (steps and time on one core) and exit 2."""
    if steps > LARGE_STEPS and not getattr(args, "yes", False):
        minutes = steps * SECONDS_PER_STEP / 60
        raise BadInput(
            f"{what} is estimated at {steps:.3g} time steps, about {minutes:.3g} min on one core; pass --yes to run it"
        )


#: springs at the shaft's ends above this [N/m] leave the shaft's stiffness (~1e8 N/m) below double precision's
#: resolution of the matrix: the first mode came out 0 Hz at 1e20 (fine at 1e18), every one at 1e25
MAX_END_STIFFNESS = 1e16


#: a steady window or a run-up window must span at least this many time steps
MIN_WINDOW_STEPS = 20


CHECK_DURATION_S = 1.0  # frc --check: the twin runs' length (a rate of 2 1/s changes the distance e^2 in it)


#: a run-up's envelope has at most this many windows
MAX_RUNUP_WINDOWS = 1e5


#: the run-up study's frames on the command line [s]: its progress steps, each simulated second (the envelope
#: is the whole run's)
RUNUP_FRAME_S = 1.0


def check_output(path: str | None, ext: str, flag: str) -> None:
    """An output file's name and folder, checked before any work: the folder exists and is writable, and the name
    is not a link, a pipe or a device (the file is written beside it and renamed over it when complete)."""
    if path is None:
        return
    if not path.strip():
        raise BadInput(f"{flag}: an empty file name")
    if os.path.islink(path):
        raise BadInput(f"{flag}: {path!r} is a symbolic link; name the file itself")
    if os.path.exists(path) and not os.path.isdir(path) and not os.path.isfile(path):
        raise BadInput(f"{flag}: {path!r} is not a regular file (a pipe or a device)")
    if not path.endswith(ext):
        raise BadInput(f"{flag}: must name a {ext} file, got {path!r}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise BadInput(f"{flag}: the folder {folder!r} does not exist")
    if os.path.isdir(path):
        raise BadInput(f"{flag}: {path!r} is a folder")
    check_writable(folder, flag)


def _check_input_file(path: str, flag: str) -> None:
    """An input file that exists and is a regular file: a pipe or a device would block or never end."""
    if not os.path.exists(path):
        raise BadInput(f"{flag}: {path!r} does not exist")
    if not os.path.isfile(path):
        raise BadInput(f"{flag}: {path!r} is not a regular file")


def check_writable(folder: str, flag: str) -> None:
    """Create and remove a file there: permissions alone do not tell (root passes os.access on /proc)."""
    import tempfile

    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".rotor-core-write-test-"):
            pass
    except OSError as e:
        raise BadInput(f"{flag}: cannot write in {folder!r} ({e.strerror})") from None


def check_pdf_printer() -> None:
    from ..report.pdf import find_chromium

    if find_chromium() is None:
        raise BadInput("--pdf: needs Chromium (apt-get install chromium, or set ROTOR_CHROMIUM to its path)")


def check_scheduler(address: str) -> None:
    from ..cases import check_scheduler, plain_scheduler_warning

    try:
        check_scheduler(address)
    except ValueError as e:
        raise BadInput(f"--{e}") from None
    warning = plain_scheduler_warning(address)
    if warning:
        print(warning, file=sys.stderr)


def check_duration(duration: float) -> None:
    if not (math.isfinite(duration) and 0 < duration <= 100):
        raise BadInput(f"--duration: {duration:g} is outside the allowed range (0, 100] s")


def float_or_bad(text: str, flag: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise BadInput(f"{flag}: must be 'auto' or seconds in [0, 100], got {text!r}") from None
    if not (math.isfinite(v) and 0 <= v <= 100):
        raise BadInput(f"{flag}: {v:g} is outside the allowed range [0, 100] s")
    return v
