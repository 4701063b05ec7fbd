"""The Python API a notebook reads: a rotor, an operating point, an analysis, a typed result.

::

    import rotor_core as rc

    rotor = rc.load_rotor("docs/examples/blower.toml")  # a model file, a ROSS Rotor.save() file, a built-in
    op = rc.OperatingPoint(speed_rpm=3600, base=rc.sine(45.0, 1e-4))
    run = rotor.simulate(op, duration_s=0.5)  # a Run: .measures, .table (DataFrame), .figures(), .report(path)
    curve = rotor.study("frc", op, start=20, stop=120, n=21)  # a StudyResult: .rows, .table, .figures()

A result's figures are the Bokeh figures the offline report draws (``run.show()`` in a notebook after
``bokeh.io.output_notebook()``); its ``table`` is a pandas DataFrame (pandas is imported only there).

Why a layer here: the solvers still take the flat parameter set (:class:`~rotor_core.params.RotorParams`) that
the paper's sliders and flags use. This module is the one place a notebook user's rotor and operating point
become those parameters (:meth:`Rotor.params`), so a notebook never names a paper knob; a motion the single
sine cannot carry (several tones, a phase, a record, random motion, a shock) runs as a foundation environment,
and an analysis that takes the sine alone refuses it in one line.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from .base_motion import BaseTone, parse_tones
from .params import RotorParams

__all__ = [
    "CriticalsResult",
    "ModesResult",
    "OperatingPoint",
    "Rotor",
    "Run",
    "StudyResult",
    "load_rotor",
    "sine",
    "tones",
]


def sine(frequency_hz: float, amplitude_m: float, direction: str = "y", phase_deg: float = 0.0) -> BaseTone:
    """One foundation tone ``u_b = amplitude_m sin(2 pi frequency_hz t + phase)`` along ``direction``."""
    return parse_tones(f"{frequency_hz!r}:{amplitude_m!r}:{phase_deg!r}:{direction}")[0]


def tones(text: str, direction: str = "y") -> tuple[BaseTone, ...]:
    """Foundation tones written as the command line's ``--base-tones``: ``"f_hz:amplitude_m[:phase[:dir]],..."``."""
    return parse_tones(text, direction)


def _frame(columns: list[str], rows: list[list]):
    try:
        import pandas as pd
    except ImportError:  # pandas comes with the [app] and [notebook] extras, not with the solver
        raise ImportError(
            "a result's table is a pandas DataFrame: pip install pandas (or the [notebook] extra)"
        ) from None
    return pd.DataFrame(rows, columns=columns)


@dataclass(frozen=True)
class OperatingPoint:
    """Where a rotor runs: its speed [rpm], its unbalance [kg m] (at the model's unbalance station), the
    foundation's motion, and ``settings`` (any other parameter by its RotorParams name, for numerics such as
    ``dt_s``, ``imperfection_m`` or ``newmark_beta``; the knobs that describe the paper's machine are taken on
    the paper's machine only). ``None`` keeps the model file's ``[operating]`` value, or the default.

    ``base``: None (the file's sine, or none), ``"none"`` (a still foundation), a :func:`sine`, several tones
    (:func:`tones`, a tuple of them), or a motion description for random motion, a record or a shock, the keys of
    :func:`rotor_core.environment.motion_from_spec` (``{"psd_path": "profile.csv", "seed": 1}``,
    ``{"shock": "half-sine:20:11"}``, ``{"record_path": "accel.csv"}``)."""

    speed_rpm: float | None = None
    unbalance_kgm: float | None = None
    base: object = None
    settings: Mapping = field(default_factory=dict)

    def sine_knobs(self) -> dict | None:
        """The motion as the single sine's knobs, or None where it is not one zero-phase tone (nor kept or off)."""
        base = self.base
        if base is None:
            return {}
        if isinstance(base, str) and base.strip().lower() == "none":
            return dict(base_amplitude_m=0.0)
        if isinstance(base, BaseTone):
            base = (base,)
        if isinstance(base, tuple) and len(base) == 1 and isinstance(base[0], BaseTone) and base[0].phase_deg == 0:
            t = base[0]
            return dict(base_frequency_hz=t.frequency_hz, base_amplitude_m=t.amplitude_m, base_direction=t.direction)
        return None

    def motion(self) -> dict:
        """The motion as a foundation-environment description (for what the single sine cannot carry)."""
        base = self.base
        if isinstance(base, BaseTone):
            base = (base,)
        if isinstance(base, str):
            base = parse_tones(base)
        if isinstance(base, tuple) and base and all(isinstance(t, BaseTone) for t in base):
            return dict(
                tones=",".join(f"{t.frequency_hz!r}:{t.amplitude_m!r}:{t.phase_deg!r}:{t.direction}" for t in base)
            )
        if isinstance(base, Mapping):
            return dict(base)
        raise TypeError(
            "OperatingPoint.base: a sine(...), tones(...), 'none' or a motion description dict, got "
            + type(base).__name__
        )

    def describe(self) -> str:
        parts = []
        if self.speed_rpm is not None:
            parts.append(f"{self.speed_rpm:g} rpm")
        if self.unbalance_kgm is not None:
            parts.append(f"unbalance {self.unbalance_kgm:g} kg m")
        knobs = self.sine_knobs()
        if knobs is None:
            parts.append(f"foundation {self.motion()}")
        elif knobs.get("base_amplitude_m") == 0.0:
            parts.append("still foundation")
        elif knobs:
            parts.append(f"foundation sine {knobs['base_amplitude_m']:g} m at {knobs['base_frequency_hz']:g} Hz")
        parts += [f"{k} = {v!r}" for k, v in self.settings.items()]
        return ", ".join(parts) or "the model's operating point"


class _Shown:
    """What every result shows: its figures as one Bokeh column, shown inline in a notebook."""

    def figures(self) -> list:
        raise NotImplementedError

    def layout(self):
        from bokeh.layouts import column

        return column(*self.figures())

    def show(self) -> None:
        """Show the figures (in a notebook after ``bokeh.io.output_notebook()``, else in a browser tab)."""
        from bokeh.io import show

        show(self.layout())


@dataclass
class Run(_Shown):
    """One time simulation: its record (:class:`~rotor_core.results.SimulationResult`), its steady state at the
    node (:class:`~rotor_core.analysis.SteadyState`), and for a foundation environment that run's summary."""

    result: object
    steady: object
    environment: dict | None = None

    @property
    def node(self) -> int:
        return self.steady.node

    @property
    def measures(self) -> dict:
        """The node's p-p, RMS and peak, each named for its reference (:mod:`rotor_core.analysis.measures`)."""
        return dict(self.steady.measures)

    @property
    def summary(self) -> dict:
        """What ``simulate --json`` prints for this run (a foundation environment's summary beside it)."""
        out = self.steady.to_dict()
        if self.environment is not None:
            out["environment"] = self.environment
        return out

    @property
    def table(self):
        """The combination-resonance table: each spectral line with its m f_base + n f_vc + k f_rot."""
        rows = self.steady.combination_table
        cols = list(rows[0]) if rows else ["freq_hz", "amplitude_m", "direction", "relation"]
        return _frame(cols, [[r.get(c) for c in cols] for r in rows])

    @property
    def bearings(self):
        """Each recorded bearing node's p-p [m]."""
        cols = ["node", "pp_x_m", "pp_y_m"]
        return _frame(cols, [[b[c] for c in cols] for b in self.steady.bearings])

    def history(self):
        """The recorded signals after the lead-in: ``t_s`` and one column a DOF [m]."""
        r = self.result
        import numpy as np

        cols = ["t_s", *r.dof_names]
        return _frame(cols, np.column_stack([r.t, r.values]).tolist())

    def figures(self) -> list:
        from .report.html import run_figures

        return run_figures(self.result, self.steady, self.environment)

    def report(self, path: str) -> dict:
        """The offline HTML report (and its data as JSON beside it); their paths."""
        from .report import run_report

        return run_report(self.result, str(path), self.steady, environment=self.environment)

    def save(self, path: str) -> None:
        """The record as NPZ (what ``simulate --out`` writes)."""
        self.result.save(str(path))

    def __repr__(self) -> str:
        s = self.steady
        if s.diverged:
            return f"Run(node {s.node}: diverged at {s.diverged_at_s:.4g} s, growth {s.growth_rate_1_s} 1/s)"
        m = s.measures
        return (
            f"Run(node {s.node}: p-p x {m['pp_x_m'] * 1e6:.4g} um, y {m['pp_y_m'] * 1e6:.4g} um; "
            f"{'settled' if s.settled else 'not settled'} after {s.discard_s:.3g} s)"
        )


@dataclass
class StudyResult(_Shown):
    """A study's result (every kind the engine registers): its rows, meta and assumptions, its kind's table,
    summary and report figures."""

    data: dict

    @property
    def kind(self) -> str:
        return self.data["kind"]

    @property
    def rows(self) -> list[dict]:
        return self.data["rows"]

    @property
    def meta(self) -> dict:
        return self.data["meta"]

    @property
    def assumptions(self) -> str:
        return self.data["assumption_text"]

    @property
    def summary(self) -> str:
        from .studies import kind_of

        return kind_of(self.kind).summary(self.data)

    @property
    def table(self):
        from .studies import study_table

        cols, rows = study_table(self.data)
        return _frame(cols, rows)

    @property
    def snippet(self) -> str:
        """This API's code that runs the study again (its parameters to the last bit)."""
        from .studies.snippet import result_snippet

        return result_snippet(self.data)

    def figures(self) -> list:
        from .studies import kind_of

        return kind_of(self.kind).figures(self.data)

    def report(self, path: str) -> dict:
        from .studies import study_report

        return study_report(self.data, str(path))

    def to_csv(self, path: str) -> None:
        from .atomic import atomic_open
        from .studies import study_csv

        with atomic_open(str(path), "w", encoding="utf-8") as fh:
            fh.write(study_csv(self.data))

    def __repr__(self) -> str:
        return f"StudyResult({self.kind}: {self.summary})"


@dataclass
class ModesResult(_Shown):
    """The damped modes about the static equilibrium at one speed (:class:`~rotor_core.modal.Modes`), with
    the system and linearisation their shapes are read from."""

    modes: object
    system: object = None
    lin: object = None
    params: object = None

    @property
    def table(self):
        m = self.modes
        cols = ["frequency_hz", "damping_ratio", "whirl", "growth_rate_1_s"]
        rows = [
            [float(f), float(z), w, float(lam.real)]
            for f, z, w, lam in zip(m.frequencies_hz, m.damping_ratios, m.whirl, m.eigenvalues)
        ]
        return _frame(cols, rows)

    @property
    def stable(self) -> bool:
        return self.modes.stable

    def shapes(self, n: int = 6) -> list[dict]:
        """The first ``n`` vibration modes' shapes (:func:`rotor_core.analysis.mode_shapes.mode_shape`)."""
        from .analysis.mode_shapes import vibrating_shapes

        return vibrating_shapes(self.system, self.lin, self.modes, n)

    def figures(self, n: int = 6) -> list:
        """The first ``n`` vibration modes' shapes along the shaft, the bearing stations marked."""
        from .report.figures import mode_shape_plot

        z = self.system.shaft.node_z_m
        stations = [float(z[node]) for _, node in self.system.stations]
        return [mode_shape_plot(sh, stations) for sh in self.shapes(n)]

    def report(self, path: str, n: int = 6) -> dict:
        """The offline report ``modes --report`` writes: the shapes, the table."""
        from .report.html import modes_report

        return modes_report(self.params, self.system, self.modes, self.shapes(n), str(path))

    def __repr__(self) -> str:
        m = self.modes
        return (
            f"ModesResult({len(m.frequencies_hz)} modes at {m.speed_rpm:g} rpm, {'stable' if m.stable else 'UNSTABLE'})"
        )


@dataclass
class CriticalsResult(_Shown):
    """Each forward 1X critical speed against an operating band: amplification factor (half-power), separation
    margin and the margin API 617 requires, and the clearance check at each ball bearing
    (:func:`rotor_core.frequency.unbalance_response.critical_speeds`)."""

    data: dict

    @property
    def rows(self) -> list[dict]:
        return self.data["criticals"]

    @property
    def table(self):
        cols = ["speed_rpm", "mode_hz", "damping_ratio", "amplification_factor", "separation_margin_pct"]
        cols += ["required_margin_pct", "passes", "af_method", "node"]
        return _frame(cols, [[r.get(c) for c in cols] for r in self.rows])

    def figures(self) -> list:
        return []

    def __repr__(self) -> str:
        failing = [r for r in self.rows if not r["passes"]]
        return f"CriticalsResult({len(self.rows)} criticals, {len(failing)} failing the margin)"


class Rotor:
    """A rotor to analyse: ``source`` is a model file or a ROSS ``Rotor.save()`` file (TOML), a built-in
    model's name, or ``"paper"`` (the paper's machine from the parameters of ``preset``)."""

    def __init__(self, source: str | Path = "paper", preset: str = "paper") -> None:
        from .model.builtin import NAMES
        from .model.resolve import PAPER, resolve_model

        self.source = str(source)
        self.preset = preset
        if self.source != PAPER and self.source not in NAMES and not Path(self.source).is_file():
            raise FileNotFoundError(f"load_rotor: {self.source!r} is not a file, nor 'paper' or a built-in model")
        if self.source == PAPER:
            from .model.paper import paper_model

            self.model = paper_model(RotorParams.preset(preset))
        else:
            self.model = resolve_model(self.source)

    @property
    def is_paper(self) -> bool:
        return self.source == "paper"

    @property
    def stations(self) -> dict[str, int]:
        """Each named station's shaft node (bearings, ``disk NAME``, ``coupling NAME``, ``node K``)."""
        return self.model.named_nodes()

    def params(self, op: OperatingPoint | None = None) -> RotorParams:
        """The solvers' parameters for this rotor at ``op`` (the adapter to the flat parameter set)."""
        from .model.resolve import MODEL_KNOBS, bind_model

        op = op or OperatingPoint()
        p = RotorParams.preset(self.preset)
        bind_model(p, self.source)
        paper_knobs = sorted(set(op.settings) & MODEL_KNOBS)
        if paper_knobs and not self.is_paper:
            raise ValueError(
                f"settings {', '.join(paper_knobs)}: describe the paper's machine; {self.model.name!r} states them "
                "in its file"
            )
        values = dict(op.settings)
        if op.speed_rpm is not None:
            values["speed_rpm"] = float(op.speed_rpm)
        if op.unbalance_kgm is not None:
            values["unbalance_kgm"] = float(op.unbalance_kgm)
        sine_knobs = op.sine_knobs()
        values.update(sine_knobs if sine_knobs is not None else dict(base_amplitude_m=0.0))
        p.param.update(**values)
        p.check()
        return p

    def node(self, station: int | str | None = None) -> int:
        """A shaft node: None (the middle node), an index, or a station's name (:attr:`stations`)."""
        if station is None:
            return (self.model.n_nodes - 1) // 2  # RotorParams.middle_node: n_elements // 2
        if isinstance(station, str):
            if station not in self.stations:
                named = [k for k in self.stations if not k.startswith("node ")]
                raise ValueError(f"station {station!r}: not one of {', '.join(map(repr, named))} or 'node K'")
            return self.stations[station]
        if not 0 <= int(station) < self.model.n_nodes:
            raise ValueError(f"node {station}: outside 0..{self.model.n_nodes - 1}")
        return int(station)

    def modes(self, op: OperatingPoint | None = None) -> ModesResult:
        """The damped modes about the static equilibrium at ``op``'s speed."""
        from .assembly import build_system
        from .modal import linearise, modes_at

        p = self.params(op)
        system = build_system(p)
        lin = linearise(system)
        return ModesResult(modes_at(system, p.speed_rpm, lin), system, lin, p)

    def criticals(
        self,
        op: OperatingPoint | None = None,
        band_rpm: tuple[float, float] | None = None,
        to_rpm: float | None = None,
        unbalance_kgm: float | None = None,
        grade_mm_s: float | None = None,
    ) -> CriticalsResult:
        """The forward 1X criticals up to ``to_rpm`` (default 1.5 times the band's top) against ``band_rpm``
        (default the model's [operating] band), with the unbalance ``unbalance_kgm`` or ISO 21940-11 grade
        ``grade_mm_s`` at each mode's antinode (neither: API 617's standard unbalance), as ``criticals`` does."""
        from .analysis.margins import STANDARD
        from .assembly import build_system
        from .frequency.unbalance_response import critical_speeds

        band = band_rpm or self.model.operating.band_rpm
        if band is None:
            raise ValueError("criticals: give band_rpm=(MIN, MAX) (the model states no [operating] band_rpm)")
        lo, hi = float(band[0]), float(band[1])
        if not 0 < lo < hi:
            raise ValueError(f"criticals: band_rpm {band!r} must satisfy 0 < MIN < MAX")
        if unbalance_kgm is not None and grade_mm_s is not None:
            raise ValueError("criticals: unbalance_kgm and grade_mm_s both give the unbalance: give one")
        p = self.params(op)
        top = 1.5 * hi if to_rpm is None else float(to_rpm)
        out = critical_speeds(p, build_system(p), (lo, hi), top, unbalance_kgm, grade_mm_s)
        return CriticalsResult(dict(out, standard=STANDARD, to_rpm=top))

    def simulate(
        self,
        op: OperatingPoint | None = None,
        duration_s: float = 0.5,
        discard_s: float | str = "auto",
        node: int | str | None = None,
        progress=None,
    ) -> Run:
        """A time simulation from the static equilibrium: ``discard_s`` of lead-in ("auto": until the response
        settles, window by window, for a sine or tones; 0.5 s for random motion; none for a record or a
        shock), then ``duration_s`` analysed at ``node`` (None: the middle node; a station's name)."""
        from .analysis import steady_state

        op = op or OperatingPoint()
        p = self.params(op)
        at = self.node(node)
        if op.sine_knobs() is not None:
            from .assembly import build_system
            from .environment import record_names
            from .model.resolve import bearing_nodes
            from .simulate import Simulation

            system = build_system(p)
            sim = Simulation(p, record=record_names(system, at, bearing_nodes(p.values())), node=at, system=system)
            result = sim.run(duration_s=duration_s, discard_s=discard_s, progress=progress)
            return Run(result, steady_state(result))
        from .environment import environment_simulation, run_environment, summarise

        motion = op.motion()
        if discard_s == "auto" and any(motion.get(k) for k in ("psd_path", "psd_csv", "record_path", "shock")):
            discard_s = 0.5 if (motion.get("psd_path") or motion.get("psd_csv")) else 0.0
        lead_in = 0.0 if discard_s == "auto" else float(discard_s)
        sim, table, duration = environment_simulation(p, motion, duration_s, lead_in, at)
        record = run_environment(sim, duration, discard_s, progress=progress)
        environment = summarise(record, sim, table)
        result = record.to_result(sim)
        return Run(result, steady_state(result), environment)

    def study(self, kind: str, op: OperatingPoint | None = None, workers: int | None = 1, **fields) -> StudyResult:
        """Any registered study (``rotor_core.studies.KINDS``: frc, response, runup, campbell, bifurcation,
        environment) with its spec's fields (``start``, ``stop``, ``n``, ...); ``workers``: 1 runs its cases in
        this process, None on every core."""
        from .studies import Context, run_to_end, study_spec

        op = op or OperatingPoint()
        if op.sine_knobs() is None:
            if kind != "environment":
                raise ValueError(
                    f"the {kind} study takes the foundation's single sine; this operating point's motion is "
                    f"{op.motion()} (run it with simulate, or the environment study)"
                )
            fields.setdefault("motion", op.motion())
        p = self.params(op)
        return StudyResult(run_to_end(p, study_spec(kind, **fields), Context(workers=workers)))

    def drawing(self):
        """The rotor drawn as the report draws it (a Bokeh figure)."""
        from .report.figures import rotor_drawing

        return rotor_drawing(self.model)

    def __repr__(self) -> str:
        m = self.model
        return (
            f"Rotor({m.name!r}, {m.n_nodes} nodes, {len(m.bearings)} bearings, {len(m.disks)} disks, "
            f"digest {m.digest()})"
        )


def load_rotor(source: str | Path = "paper", preset: str = "paper") -> Rotor:
    """A :class:`Rotor` from a model file, a ROSS ``Rotor.save()`` file, a built-in model's name or "paper"."""
    return Rotor(source, preset)
