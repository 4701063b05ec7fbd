"""The run-up view: a speed ramp with unbalance, its amplitude envelope against speed and the cascade of spectra
with the 1X and VC (B_N x speed) lines and the Campbell crossings."""

from __future__ import annotations

import param

from rotor_core.report import study_figures as sf

from . import motion as mo
from .base import KindView, register


@register
class RunupView(mo.OnTop, KindView):
    kind = "runup"
    view_name = "run-up"
    title = "Run-up (the paper's Figs. 7, 8)"
    help = (
        "A speed ramp with unbalance: the amplitude envelope against speed, and the cascade of spectra with the "
        "1X and VC (B_N x speed) lines; triangles and circles mark where the Campbell diagram crosses them. A "
        "foundation motion (tones, random, a shock at t = 0) may shake it; the amplitudes are then measured from "
        "the foundation."
    )
    fields = {
        "start": "From [rpm]",
        "stop": "To [rpm]",
        "n": "Frames",
        "accel_rad_s2": "Acceleration [rad/s^2]",
        "unbalance_g_mm": "Unbalance [g mm]",
        "with_base_excitation": "With the base excitation",
        **mo.FIELDS,
    }
    defaults = {"start": 0.0, "stop": 10000.0, "n": 50}
    widgets = mo.WIDGETS
    motion_kinds = (mo.NONE, "tones", "random", "shock")  # a shock at t = 0

    def parameters(self) -> dict:
        return dict(
            accel_rad_s2=param.Number(200.0, bounds=(1e-3, 1e5), doc="Run-up acceleration [rad/s^2]"),
            unbalance_g_mm=param.Number(10.0, bounds=(0.0, 1e6), doc="Run-up unbalance [g mm] (paper: 10)"),
            with_base_excitation=param.Boolean(False, doc="Run-up with the base excitation (the paper's have none)"),
            **self.motion_parameters(),
        )

    def form(self, store) -> dict:
        return dict(
            accel_rad_s2=float(store.accel_rad_s2),
            unbalance_kgm=float(store.unbalance_g_mm) * 1e-6,  # typed in g mm
            with_base_excitation=bool(store.with_base_excitation),
            motion=mo.described(store),
        )

    def sources(self) -> dict:
        return {
            "src": ("source", sf.cascade_columns([])),
            "env_src": ("envelope", sf.envelope_columns([], [])),
            "lines_src": ("lines", sf.order_line_columns(0.0, 0.0, 1.0)),
            "cross_src": ("crossings", sf.crossing_columns([])),
        }

    def started(self, store, e) -> None:
        spec = store.spec()
        store.lines_src.data = sf.order_line_columns(spec.start, spec.stop, e.meta["b_n"])
        store.cross_src.data = sf.crossing_columns(e.meta["crossings"])

    def points(self, store, e) -> None:
        store.src.stream(sf.cascade_columns(e.rows))
        for r in e.rows:
            store.env_src.stream(sf.envelope_columns(r["env_speed_rpm"], r["env_amp_y_m"]))

    def done(self, store, e) -> None:
        env = store.meta["envelope"]
        store.env_src.data = sf.envelope_columns(env["speed_rpm"], env["amp_y_m"])
        store.src.data = sf.cascade_columns(e.result["rows"])  # in full and in order

    def figures(self, view) -> list:
        s = view.store
        env, cas = sf.runup_plots(s.env_src, s.src, s.lines_src, s.cross_src, 1000.0, sizing_mode="stretch_width")

        def cascade_range(event) -> None:
            f_max = s.meta.get("f_max_hz")
            if f_max:
                cas.y_range.end = f_max

        s.param.watch(cascade_range, ["points"])
        return [env, cas]
