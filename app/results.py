"""What the worker sends, into the session's state and Bokeh sources: a run's start, chunks,
spectra, modes and end, a batch's items, and a study's events (to its store).

A part of :class:`rotor_dashboard.session.DashboardSession` (one job a file; the session class puts them
together), written against the session's attributes."""

from __future__ import annotations

import time

import numpy as np

from rotor_core.live import RunChunk, RunDone, RunModes, RunSpectrum, RunStarted
from rotor_core.model.resolve import PAPER
from rotor_core.params import assumption_text
from rotor_core.report.figures import table_columns
from rotor_core.studies import StudyDone

from . import protocol as msg
from .session_settings import ORBIT_ROLLOVER, STUDY_EVENTS, WAVE_ROLLOVER
from .studies import StudyStore


class RunResults:
    def _dispatch(self, m) -> None:
        if isinstance(m, msg.Ready):
            if self.status.startswith("starting the worker"):
                self.status = "ready: move a slider or press Run"
            return
        if isinstance(m, msg.Cancelled):
            self.worker_cancelled_jobs.append(m.job)
        if getattr(m, "job", None) != self.job:
            return  # a dropped run's last words
        study = self.studies.get(self.active_study) if self.active_study else None
        if study is not None:
            self._dispatch_study(study, m)
            return
        if isinstance(m, msg.Event):
            handler = {
                RunStarted: self._on_started,
                RunSpectrum: self._on_spectrum,
                RunModes: self._on_modes,
                RunDone: self._on_done,
            }.get(type(m.event))
            if handler:
                handler(m.event)
        elif isinstance(m, msg.BatchItem):
            self._on_batch_item(m)
        elif isinstance(m, msg.BatchDone):
            self.running = False
            self._idle_since = time.perf_counter()
            self.progress = 100
            self.status = f"run {self.job}: comparison set done"
        elif isinstance(m, msg.Cancelled):
            if self.running:  # dropped without a final result (a run that had not started)
                self.running = False
                self._idle_since = time.perf_counter()
                self.status = f"run {self.job}: stopped at {self.progress}%"
        elif isinstance(m, msg.Failed):
            self.running = False
            self.alert_text = f"Simulation error: {m.text.splitlines()[0]}"
            self.status = f"run {self.job}: failed"

    def _dispatch_study(self, store: StudyStore, m) -> None:
        if isinstance(m, msg.Event) and isinstance(m.event, STUDY_EVENTS):
            store.on_event(m.event)
            if isinstance(m.event, StudyDone):
                self._idle_since = time.perf_counter()
        elif isinstance(m, msg.Failed):
            store.failed(m.text.splitlines()[0])
        elif isinstance(m, msg.Cancelled) and store.running:
            store.running = False
            store.status = f"study {store.job}: stopped after {store.points} points"

    def _on_started(self, e: RunStarted) -> None:
        from rotor_core.live import housing_text

        self.marks = dict(f_vc_hz=e.f_vc_hz, f_base_hz=e.f_base_hz)
        self.static_xy = (e.static_x_m, e.static_y_m)
        self.drawn_pp_m = None  # the drawn orbit's p-p, from the run's spectra
        self.measures_text = ""
        self.results_strip = dict(self.results_strip, motion=None, state="running")
        self.drawn_against = housing_text(e.node, self.rotor) if e.relative_to_housing else ""
        self.steady_from_s = e.steady_from_s
        # at a bearing node the orbit is relative to its outer ring: the clearance circle, centred where the
        # rings are concentric (the orbit is drawn about static equilibrium)
        c = _clearance_at(self.rotor, e.node)
        at_bearing = c is not None and e.relative_to_housing
        c = (c or 0.0) * 1e6
        self.clearance.data = (
            dict(x=[-e.static_x_m * 1e6], y=[-e.static_y_m * 1e6], r=[c]) if at_bearing else dict(x=[], y=[], r=[])
        )
        self.poincare.data = dict(x=[], y=[])
        self.peak_labels.data = dict(f=[], a=[], text=[])
        self.status = f"run {self.job}: running (dt {e.dt_s * 1e6:.1f} us, {e.n_steps} steps)"

    def _on_chunk(self, c: RunChunk) -> None:
        x0, y0 = self.static_xy
        xs = (np.asarray(c.x) - x0) * 1e6
        ys = (np.asarray(c.y) - y0) * 1e6
        steady = np.asarray(c.t) >= self.steady_from_s  # the orbit leaves the start-up transient out
        if steady.any():
            self.orbit.stream(dict(x=xs[steady], y=ys[steady]), rollover=ORBIT_ROLLOVER)
        self.wave.stream(dict(t=np.asarray(c.t), x=xs, y=ys), rollover=WAVE_ROLLOVER)
        self.chunks_received += 1
        if self.first_points_s is None and self._t_request is not None:
            self.first_points_s = time.perf_counter() - self._t_request
        self.progress = int(round(100 * min(c.progress, 1.0)))
        self.status = f"run {self.job}: t = {c.sim_t:.3f} s ({self.progress}%)"

    def _on_spectrum(self, s: RunSpectrum) -> None:
        self.drawn_pp_m = (s.pp_x_m, s.pp_y_m)
        self.spectrum.data = dict(f=np.asarray(s.f_hz), a_x=np.maximum(s.a_x_m, 1e-13), a_y=np.maximum(s.a_y_m, 1e-13))
        cols = table_columns(s.table)
        self.table_rows = [dict(zip(cols, row)) for row in zip(*cols.values())]
        self.spectrum_resolution_hz = s.resolution_hz
        labelled = _spread_labels(s.table, s.f_hz)
        self.peak_labels.data = dict(
            f=[r["freq_hz"] for r in labelled],
            a=[max(r["amplitude_m"], 1e-13) for r in labelled],
            text=[r["relation"] for r in labelled],
        )
        if s.poincare_x_m is not None:
            x0, y0 = self.static_xy
            self.poincare.data = dict(
                x=(np.asarray(s.poincare_x_m) - x0) * 1e6, y=(np.asarray(s.poincare_y_m) - y0) * 1e6
            )

    def _on_modes(self, e: RunModes) -> None:
        d = e.summary
        flexible = [(f, z, w) for f, z, w in zip(d["frequencies_hz"], d["damping_ratios"], d["whirl"]) if f > 1.0]
        freqs = ", ".join(f"{f:.1f} Hz ({w[0]}, zeta {z:.3f})" for f, z, w in flexible[:4])
        cc = d["closed_clearance"]
        unstable = cc["unstable_modes"]
        verdict = "stable" if d["stable"] else "UNSTABLE"
        cc_text = (
            "stable"
            if not unstable
            else "UNSTABLE: "
            + ", ".join(f"{u['whirl']} {u['freq_hz']:.1f} Hz zeta {u['damping_ratio']:.3f}" for u in unstable)
        )
        from rotor_core import paper

        if self.machine == PAPER:
            what = f"{d['ring_model']} ring, Rayleigh xi {100 * d['rayleigh_xi'][0]:.2g}%"
            paper_line = f" Paper: first natural frequency {paper.FIRST_NATURAL_HZ:g} Hz."
        else:
            what, paper_line = assumption_text(self.rotor.values()), ""
        first = flexible[0] if flexible else None
        self.results_strip = dict(
            self.results_strip,
            verdict=verdict,
            closed=("stable" if not unstable else "UNSTABLE"),
            first_mode=None if first is None else f"{first[0]:.1f} Hz ({first[2]}, zeta {first[1]:.3f})",
        )
        self.modes_text = (
            f"**Modes** ({what}, linearised about static equilibrium): {freqs}; {verdict}. With the clearance "
            f"closed (bearings {cc['bearing_stiffness_n_m']:.2g} N/m): {cc_text}.{paper_line}"
        )

    def _on_done(self, e: RunDone) -> None:
        self.running = False
        self._idle_since = time.perf_counter()
        self.progress = int(round(100 * e.progress))
        self.last_done = e
        self.last_result, self.last_result_job = e.result, self.job
        st = e.steady
        if e.stopped:
            t_end = float(e.result.t[-1]) if len(e.result.t) else 0.0
            self.status = f"run {self.job}: stopped at {self.progress}% (t = {t_end:.3f} s); its data can be exported"
        elif st.diverged:
            self.alert_text = st.divergence_reason or "diverged"
            self.status = f"run {self.job}: DIVERGED at t = {st.diverged_at_s:.3f} s"
            self.results_strip = dict(self.results_strip, motion=None, state=f"DIVERGED at {st.diverged_at_s:.3f} s")
        else:
            change = e.result.settle_change
            how = (
                "settled"
                if st.settled
                else (
                    f"not settled yet (last windows differ by {100 * change:.2g}%): run longer"
                    if np.isfinite(change)
                    else "too short to judge settling"
                )
            )
            self.status = f"run {self.job}: done, {how}"
            self.measures_text = _pp_text(st, self.drawn_pp_m, self.drawn_against)
            drawn = self.drawn_pp_m if self.drawn_pp_m is not None and self.drawn_against else None
            pp = drawn or (st.measures.get("pp_x_m"), st.measures.get("pp_y_m"))
            self.results_strip = dict(
                self.results_strip,
                motion=None if pp[1] is None else (pp[0] * 1e6, pp[1] * 1e6),
                reference=f"relative to {self.drawn_against}" if drawn else "absolute",
                node=st.node,
                state="settled" if st.settled else "not settled",
            )
            self.compare_run()
            bound = getattr(e.result, "bearing_bound", None)
            if bound is not None:
                from rotor_core.simulate import bound_text

                self.status += (
                    "; the bearings passed the divergence bound in the kept window (an overload)"
                    if bound["in_kept_window"]
                    else "; the bearings passed the divergence bound in the start-up transient"
                )
                self.alert_text = bound_text(bound, self.rotor.divergence_clearances)

    def _on_batch_item(self, d: msg.BatchItem) -> None:
        x = (np.asarray(d.x) - np.mean(d.x)) * 1e6
        y = (np.asarray(d.y) - np.mean(d.y)) * 1e6
        label = d.label + (f" (diverged at {d.diverged_at_s:.2f} s)" if d.diverged_at_s is not None else "")
        self._add_overlay(x, y, label)
        self.progress = int(100 * (d.index + 1) / d.count)
        self.status = f"run {self.job}: comparison {d.index + 1}/{d.count}"


#: the spectrum's peak labels: at most this many, none closer to a stronger labelled peak than this share of the
#: plotted frequency range (issue 38 item 7: the labels round f_base drew over each other)
MAX_PEAK_LABELS, LABEL_SPACING = 10, 0.025


def _spread_labels(table: list, f_hz) -> list:
    """The strongest explained peaks to label, strongest first, each at least LABEL_SPACING of the range from a
    stronger one already labelled."""
    f = np.asarray(f_hz, float)
    span = float(f.max() - f.min()) if f.size > 1 else 1.0
    out: list = []
    for r in sorted((r for r in table if r["relation"]), key=lambda r: -r["amplitude_m"]):
        if all(abs(r["freq_hz"] - q["freq_hz"]) >= LABEL_SPACING * span for q in out):
            out.append(r)
        if len(out) == MAX_PEAK_LABELS:
            break
    return out


def strip_html(strip: dict) -> str:
    """The results strip: the run's p-p at its node (its reference), settled or not, the stability verdicts and
    the first mode, each a computed value with its unit (an empty part is left out)."""
    import html

    cards = []
    motion = strip.get("motion")
    if motion is not None:
        where = f"node {strip.get('node')}, {strip.get('reference', '')}"
        cards.append((f"p-p y {motion[1]:.4g} um", f"x {motion[0]:.4g} um; {where}"))
    if strip.get("state"):
        cards.append((strip["state"], "the run"))
    if strip.get("verdict"):
        cards.append((strip["verdict"], f"about static equilibrium; clearance closed: {strip.get('closed', '?')}"))
    if strip.get("first_mode"):
        cards.append((strip["first_mode"], "first vibration mode"))
    if not cards:
        return ""
    return (
        "<div class='rotor-strip'>"
        + "".join(
            f"<div class='rotor-card'><b>{html.escape(head)}</b><br><small>{html.escape(sub)}</small></div>"
            for head, sub in cards
        )
        + "</div>"
    )


def _clearance_at(rotor, node: int) -> float | None:
    """The radial clearance of a ball bearing at ``node`` [m] (the orbit is drawn in it), None elsewhere."""
    from rotor_core.model.resolve import PAPER, resolve_model
    from rotor_core.model.schema import BallBearingLaw

    if rotor.model == PAPER:
        return rotor.clearance_m if node in (0, rotor.n_elements) else None
    return next(
        (
            b.law.clearance_m
            for b in resolve_model(rotor.model).bearings
            if b.node == node and isinstance(b.law, BallBearingLaw)
        ),
        None,
    )


def _pp_text(st, drawn_pp_m, against: str) -> str:
    """The run's p-p at its node [um]: the orbit as drawn (against its housing), absolute, and relative to the
    foundation (analysis.measures), each named for its reference."""
    m = st.measures
    if not m or m.get("pp_y_m") is None:
        return ""
    um = lambda v: f"{v * 1e6:.4g}"  # noqa: E731
    parts = []
    if drawn_pp_m is not None and against:
        parts.append(f"drawn, relative to {against}: x {um(drawn_pp_m[0])}, y {um(drawn_pp_m[1])}")
    parts.append(f"absolute: x {um(m['pp_x_m'])}, y {um(m['pp_y_m'])}")
    if m.get("pp_y_relative_to_base_m") is not None:
        parts.append(
            f"relative to the foundation: x {um(m['pp_x_relative_to_base_m'])}, y {um(m['pp_y_relative_to_base_m'])}"
        )
    return f"Node {st.node} p-p [um], after the start-up transient: " + "; ".join(parts) + "."
