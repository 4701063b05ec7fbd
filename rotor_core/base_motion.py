"""Foundation motion of any kind: tones, a recorded acceleration history, stationary random motion from an
acceleration PSD, and shock pulses (issue 20).

Every kind becomes one :class:`BaseMotion`: a list of tones (closed form, evaluated by the time-step kernel
at each step, as the single sine always was) plus at most one *sampled* part, the foundation's displacement
and velocity [m, m/s] along X and Y on the integrator's own time grid (sample j at t = j dt). The foundation
acts on each support through its spring and damper, so the support forcing is ``k u_b(t) + c u_b'(t)``
(:meth:`~rotor_core.elements.support.Support.base_gains`); only displacement and velocity are needed, never
acceleration (which is kept for the input's PSD, H1 and the shock response spectrum).

Conventions, stated once:

* A tone ``f:A:phase`` is ``u_b = A sin(2 pi f t + phase)`` along its direction; with phase 0 it is the
  paper's sine, bit for bit.
* A record's acceleration is resampled to the step by a cubic spline (after a zero-phase 8th-order
  Butterworth low-pass at 0.8 x the step's Nyquist frequency when the record's own Nyquist frequency is above
  it), then integrated by the trapezoid rule; the drift removal is: the mean of the acceleration removed, a
  least-squares line removed from the velocity, the mean removed from the displacement
  (:data:`DRIFT_REMOVAL`). A record is not periodic: a run may not outlast it.
* Random motion from a one-sided acceleration PSD G(f) [g^2/Hz or (m/s^2)^2/Hz], log-log interpolated between
  the table's points and zero outside them, is synthesised by the spectral representation (Shinozuka): one
  cosine per frequency line k/T of the record length T, amplitude sqrt(2 G df), phase uniform from the stated
  seed, summed by an inverse real FFT. Its displacement and velocity are the same sum divided by
  -(2 pi f)^2 and multiplied by i 2 pi f: exact, with no drift. The record is periodic in T (runs longer
  than T repeat it). X and Y, when both are shaken, are independent realisations (seed and seed + 1).
* A shock is a half-sine ``a = A sin(pi t / T)`` or haversine ``a = A sin^2(pi t / T)`` acceleration pulse
  of peak A and duration T from rest, integrated in closed form; after the pulse the foundation moves on at the
  pulse's velocity change (as a free-falling test table does: the machine follows it through its supports).
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

G_M_S2 = 9.80665  # standard gravity: the "g" of acceleration files and PSD tables [m/s^2]
DRIFT_REMOVAL = (
    "acceleration mean removed; velocity: least-squares line removed; displacement: mean removed (time averages "
    "and the fit weighted by the trapezoid rule; trapezoid integration of the spline-resampled acceleration)"
)
SYNTHESIS = "spectral representation (Shinozuka): one cosine per line k/T, amplitude sqrt(2 G df), uniform random phase"
MAX_FILE_BYTES = 50_000_000  # a record above this is refused before it is read
#: a record's rows (samples) above this are refused from the file's own headers, before anything is inflated:
#: 100 s at 20 kHz. A compressed NPZ of 49 million zeros is 96 kB; read whole, it took 32 s and 5.4 GB.
MAX_RECORD_ROWS = 2_000_000
#: the largest acceleration PSD value taken: 1e4 g^2/Hz, orders above any test standard's (helicopter profiles
#: reach about 0.1 g^2/Hz); 1e300 ran into an IndexError deep in the synthesis
MAX_PSD_M2_S4_HZ = 1e4 * G_M_S2**2
_NPZ_MEMBERS = 3
MAX_TONES = 64  # tones in one motion (each is a term of every time step)  # time_s and at most two acceleration columns
MAX_SAMPLES = 20_000_000  # sampled foundation motion on the time grid (X and Y, displacement and velocity)
AXES = {"x": (1.0, 0.0), "y": (0.0, 1.0), "xy": (1.0, 1.0)}


class MotionError(ValueError):
    """A base-motion input that cannot be used, said in one line naming the file, row or field."""


# ------------------------------------------------------------------------------------------------------ tones
@dataclass(frozen=True)
class BaseTone:
    """``u_b = amplitude_m sin(2 pi frequency_hz t + phase)`` along ``direction`` ("x", "y" or "xy")."""

    frequency_hz: float
    amplitude_m: float
    phase_deg: float = 0.0
    direction: str = "y"

    def to_dict(self) -> dict:
        return {
            "frequency_hz": self.frequency_hz,
            "amplitude_m": self.amplitude_m,
            "phase_deg": self.phase_deg,
            "direction": self.direction,
        }


def parse_tones(text: str, direction: str = "y") -> tuple[BaseTone, ...]:
    """``"f_hz:amplitude_m[:phase_deg[:direction]],..."`` -> tones (``direction`` for those not naming one)."""
    text = str(text)
    if len(text) > 10_000 or text.count(",") >= MAX_TONES:
        raise MotionError(f"--base-tones: {len(text):,} characters; at most {MAX_TONES} tones are taken")
    tones = []
    for k, item in enumerate(t.strip() for t in text.split(",")):
        where = f"--base-tones item {k + 1} ({item[:40]!r})"
        parts = item.split(":")
        if not 2 <= len(parts) <= 4:
            raise MotionError(f"{where}: write f_hz:amplitude_m[:phase_deg[:x|y|xy]]")
        try:
            f, a = float(parts[0]), float(parts[1])
            ph = float(parts[2]) if len(parts) > 2 and parts[2] else 0.0
        except ValueError:
            raise MotionError(f"{where}: frequency, amplitude and phase must be numbers") from None
        d = parts[3].strip().lower() if len(parts) > 3 else direction
        if not (math.isfinite(f) and 0.0 < f <= 1e4):
            raise MotionError(f"{where}: frequency must be in (0, 1e4] Hz")
        if not (math.isfinite(a) and 0.0 <= a <= 0.05):
            raise MotionError(f"{where}: amplitude must be in [0, 0.05] m")
        if not math.isfinite(ph):
            raise MotionError(f"{where}: phase must be finite")
        if d not in AXES:
            raise MotionError(f"{where}: direction must be x, y or xy")
        tones.append(BaseTone(f, a, ph, d))
    if not tones:
        raise MotionError("--base-tones: no tone given")
    return tuple(tones)


# -------------------------------------------------------------------------------------------- sampled motion
@dataclass(frozen=True)
class SampledMotion:
    """Foundation motion on a uniform grid, sample j at t = j dt_s: displacement, velocity, acceleration
    [m, m/s, m/s^2], each (n, 2) for (X, Y). ``periodic``: the motion repeats with period n dt_s."""

    dt_s: float
    displacement: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    periodic: bool
    facts: dict = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return self.displacement.shape[0] * self.dt_s


@dataclass(frozen=True)
class BaseMotion:
    """The foundation's motion, applied to every support: ``tones`` plus an optional ``sampled`` part.

    ``kind``: "tones", "record", "random" or "shock"; ``facts``: what a result must state about it (method,
    seed, drift removal, source file and its digest, the table, ...)."""

    kind: str
    tones: tuple[BaseTone, ...] = ()
    sampled: SampledMotion | None = None
    facts: dict = field(default_factory=dict)

    @property
    def top_frequency_hz(self) -> float:
        """The highest frequency the time step must resolve [Hz]: the tones', a PSD table's top, 10 / a shock
        pulse's duration; a record is resampled to the step instead (its content above 0.8 x the step's Nyquist
        frequency removed, stated in its facts)."""
        top = max((t.frequency_hz for t in self.tones), default=0.0)
        return max(top, float(self.facts.get("top_frequency_hz", 0.0)))

    @property
    def axes_used(self) -> tuple[bool, bool]:
        used = [False, False]
        for t in self.tones:
            for i, w in enumerate(AXES[t.direction]):
                used[i] |= w != 0.0 and t.amplitude_m != 0.0
        if self.sampled is not None:
            for i in range(2):
                used[i] |= bool(np.any(self.sampled.displacement[:, i] != 0.0))
        return used[0], used[1]

    def _tones_at(self, t: np.ndarray, order: int) -> np.ndarray:
        out = np.zeros((t.shape[0], 2))
        for tone in self.tones:
            w = 2 * np.pi * tone.frequency_hz
            arg = w * t + np.deg2rad(tone.phase_deg)
            wave = (np.sin(arg), w * np.cos(arg), -w * w * np.sin(arg))[order]
            out += tone.amplitude_m * wave[:, None] * np.array(AXES[tone.direction])[None, :]
        return out

    def _sampled_at(self, t: np.ndarray, which: str) -> np.ndarray:
        s = self.sampled
        if s is None:
            return np.zeros((t.shape[0], 2))
        j = np.rint(t / s.dt_s).astype(np.int64)
        n = s.displacement.shape[0]
        j = j % n if s.periodic else np.clip(j, 0, n - 1)
        return getattr(s, which)[j]

    def displacement(self, t) -> np.ndarray:
        """(n, 2) foundation displacement [m] at times t on the sampled part's grid (or any time, tones only)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self._tones_at(t, 0) + self._sampled_at(t, "displacement")

    def velocity(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self._tones_at(t, 1) + self._sampled_at(t, "velocity")

    def acceleration(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return self._tones_at(t, 2) + self._sampled_at(t, "acceleration")

    def travel_m(self) -> float:
        """The farthest the foundation goes from its start along any axis [m]: the sampled part's largest |u_b|
        plus every tone's amplitude (a bound, reached or not)."""
        out = sum(t.amplitude_m for t in self.tones)
        if self.sampled is not None and self.sampled.displacement.size:
            out += float(np.max(np.abs(self.sampled.displacement)))
        return out

    def lasts_s(self) -> float | None:
        """How long the motion is defined [s]: None for tones and periodic records (forever)."""
        if self.sampled is None or self.sampled.periodic:
            return None
        return self.sampled.duration_s

    def to_dict(self) -> dict:
        out = {"kind": self.kind, "tones": [t.to_dict() for t in self.tones], **self.facts}
        if self.sampled is not None:
            out.update(
                sampled_dt_s=self.sampled.dt_s,
                sampled_duration_s=self.sampled.duration_s,
                periodic=self.sampled.periodic,
                **self.sampled.facts,
            )
        return out


def tones_motion(tones: tuple[BaseTone, ...]) -> BaseMotion:
    return BaseMotion("tones", tuple(tones))


def with_sine(motion: BaseMotion, amplitude_m: float, frequency_hz: float, direction: str) -> BaseMotion:
    """``motion`` with the sine ``amplitude_m sin(2 pi frequency_hz t)`` along ``direction`` as its first tone:
    one foundation motion where a study sweeps a sine and the motion rides on it (issue 34 item 2). With no sine
    (amplitude 0) the motion is returned as it is."""
    if amplitude_m <= 0:
        return motion
    facts = dict(motion.facts, swept_sine=dict(frequency_hz=frequency_hz, amplitude_m=amplitude_m))
    sine = BaseTone(float(frequency_hz), float(amplitude_m), 0.0, direction)
    return BaseMotion(motion.kind, (sine, *motion.tones), motion.sampled, facts)


def time_step_for(params, motion: BaseMotion | None) -> float:
    """The integration step [s] of ``params`` with ``motion`` as the foundation's: the paper's rule
    (1/steps_per_period of the fastest excitation period, capped at max_dt_s) with the motion's top frequency
    among the excitations, unless ``params.dt_s`` is set."""
    dt = params.time_step()
    if params.dt_s is not None or motion is None or motion.top_frequency_hz <= 0:
        return dt
    return min(dt, 1.0 / (params.steps_per_period * motion.top_frequency_hz))


def _check_grid(n: int, what: str) -> None:
    if n * 6 > MAX_SAMPLES:
        raise MotionError(
            f"{what}: {n:,} time steps of sampled foundation motion is above the {MAX_SAMPLES // 6:,} this tool "
            "holds in memory; shorten it or coarsen the time step"
        )


# --------------------------------------------------------------------------------------------------- records
_UNIT = {"m_s2": 1.0, "g": G_M_S2}
_ACCEL_COLUMN = re.compile(r"^accel(?:_(x|y))?_(m_s2|g)$")


def _columns_of(names: list[str], where: str, direction: str) -> tuple[int, dict[int, tuple[int, float]]]:
    """(time column, {axis: (column, unit factor)}) from a header."""
    names = [n.strip().lower() for n in names]
    if "time_s" not in names:
        raise MotionError(f"{where}: no 'time_s' column (columns: {', '.join(names) or 'none'})")
    axes: dict[int, tuple[int, float]] = {}
    for c, name in enumerate(names):
        if name == "time_s":
            continue
        m = _ACCEL_COLUMN.match(name)
        if not m:
            raise MotionError(
                f"{where}: column {name!r} is not time_s or accel[_x|_y]_<unit> with unit m_s2 or g "
                "(acceleration in m/s^2 or in g)"
            )
        targets = [{"x": 0, "y": 1}[m.group(1)]] if m.group(1) else [i for i, w in enumerate(AXES[direction]) if w]
        for axis in targets:
            if axis in axes:
                raise MotionError(f"{where}: two columns give the {'xy'[axis]} acceleration")
            axes[axis] = (c, _UNIT[m.group(2)])
    if not axes:
        raise MotionError(f"{where}: no acceleration column (accel_x_g, accel_y_m_s2, accel_g, ...)")
    return names.index("time_s"), axes


def _read_table(path: Path, where: str) -> tuple[list[str], np.ndarray, _RowNames]:
    """(header, rows as floats, each row's name: "line N" of a CSV, "row k" of an NPZ) of a CSV or NPZ file."""
    if not path.is_file():
        raise MotionError(f"{where}: no such file")
    if path.stat().st_size > MAX_FILE_BYTES:
        raise MotionError(f"{where}: {path.stat().st_size:,} bytes is above the {MAX_FILE_BYTES:,} accepted")
    if path.suffix.lower() != ".npz":
        try:
            return csv_table(path.read_text(encoding="utf-8"), where)
        except UnicodeDecodeError:
            raise MotionError(f"{where}: not UTF-8 text") from None
    return npz_table(path.read_bytes(), where)


def npz_table(data: bytes, where: str, max_rows: int | None = None) -> tuple[list[str], np.ndarray, _RowNames]:
    """(names, rows as floats, row names) of an NPZ archive of 1-D numeric arrays, each member's declared shape
    and dtype checked from its ``.npy`` header (and its declared inflated size from the zip directory) before
    anything is inflated: at most ``max_rows`` (:data:`MAX_RECORD_ROWS`) rows and three arrays."""
    import zipfile

    max_rows = MAX_RECORD_ROWS if max_rows is None else max_rows
    import zlib

    try:
        with zipfile.ZipFile(io.BytesIO(data)) as archive:
            members = archive.infolist()
            if len(members) > _NPZ_MEMBERS:
                raise MotionError(
                    f"{where}: {len(members)} arrays; a record has time_s and at most two acceleration columns"
                )
            names, cols = [], []
            for info in members:
                name = info.filename.removesuffix(".npy")
                limit = max_rows * 16 + 4096  # the largest dtype taken, with its header
                if info.file_size > limit:
                    raise MotionError(
                        f"{where}: array {name[:40]!r} inflates to {info.file_size:,} bytes, above the "
                        f"{limit:,} bytes that {max_rows:,} samples take"
                    )
                with archive.open(info) as fh:
                    shape, dtype = _npy_header(fh, where, name)
                    rows = math.prod(shape)
                    if rows > max_rows:
                        raise MotionError(
                            f"{where}: array {name[:40]!r} holds {rows:,} samples, above the {max_rows:,} a record "
                            "may have here"
                        )
                    raw = fh.read(rows * dtype.itemsize)
                if len(raw) != rows * dtype.itemsize:
                    raise MotionError(f"{where}: array {name[:40]!r} is shorter than its header says")
                names.append(name)
                cols.append(np.frombuffer(raw, dtype=dtype).astype(float))
    except MotionError:
        raise
    except (zipfile.BadZipFile, OSError, ValueError, EOFError, zlib.error) as e:
        raise MotionError(f"{where}: not a readable NPZ file of numeric arrays ({str(e)[:80]})") from None
    if len({c.shape[0] for c in cols}) > 1:
        sizes = ", ".join(f"{n[:40]} {c.shape[0]}" for n, c in zip(names, cols))
        raise MotionError(f"{where}: arrays of different lengths ({sizes})")
    table = np.column_stack(cols) if cols else np.zeros((0, 0))
    row_names = _RowNames("row")
    return names, _finite(table, row_names, where), row_names


def _npy_header(fh, where: str, name: str) -> tuple[tuple[int, ...], np.dtype]:
    """A ``.npy`` member's (shape, dtype) from its header alone; refused unless numeric (bool, int, float)."""
    fmt = np.lib.format
    try:
        version = fmt.read_magic(fh)
        read = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
        shape, fortran, dtype = read(fh, max_header_size=2048)
    except ValueError as e:
        raise MotionError(f"{where}: array {name[:40]!r} has no readable .npy header ({str(e)[:60]})") from None
    if dtype.hasobject or dtype.kind not in "biuf" or dtype.itemsize > 16:
        raise MotionError(f"{where}: array {name[:40]!r} is of type {str(dtype)[:20]}; numbers are needed")
    if len([d for d in shape if d != 1]) > 1:
        raise MotionError(f"{where}: array {name[:40]!r} has shape {shape}; one column of samples is needed")
    return shape, dtype


class _RowNames:
    """Each row's name for messages ("line 12", "row 3"), made when one is asked for: a record of two million
    rows builds no two million strings."""

    def __init__(self, word: str, numbers: list[int] | None = None) -> None:
        self.word, self.numbers = word, numbers  # None: row k is "row k"

    def __getitem__(self, k: int) -> str:
        return f"{self.word} {self.numbers[k] if self.numbers is not None else k}"


def csv_table(text: str, where: str, max_rows: int | None = None) -> tuple[list[str], np.ndarray, _RowNames]:
    """(header, rows as floats, each row's "line N") of CSV text with a header; '#' lines are comments; at most
    ``max_rows`` (:data:`MAX_RECORD_ROWS`) rows, counted as they are read."""
    max_rows = MAX_RECORD_ROWS if max_rows is None else max_rows
    lines = []
    for i, ln in enumerate(text.splitlines()):
        if ln.strip() and not ln.lstrip().startswith("#"):
            if len(lines) > max_rows:
                raise MotionError(f"{where}: more than {max_rows:,} rows (the most a table may have here)")
            lines.append((i + 1, ln))
    if not lines:
        raise MotionError(f"{where}: empty")
    names = [n.strip() for n in next(csv.reader(io.StringIO(lines[0][1])))]
    if len(names) > 3 or max(len(n) for n in names) > 40:
        raise MotionError(f"{where}: the header {lines[0][1].strip()[:60]!r} is not a record's or a PSD table's")
    rows = []
    for line_no, ln in lines[1:]:
        cells = next(csv.reader(io.StringIO(ln)))
        if len(cells) != len(names):
            raise MotionError(f"{where}: line {line_no} has {len(cells)} values, the header {len(names)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise MotionError(f"{where}: line {line_no}: {ln.strip()[:60]!r} is not numbers") from None
    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    row_names = _RowNames("line", [n for n, _ in lines[1:]])
    return names, _finite(data, row_names, where), row_names


def _finite(data: np.ndarray, row_names: _RowNames, where: str) -> np.ndarray:
    bad = np.flatnonzero(~np.all(np.isfinite(data), axis=1)) if data.size else []
    if len(bad):
        raise MotionError(f"{where}: {row_names[int(bad[0])]} has a value that is not finite")
    return data


def _trapezoid_weights(n: int) -> np.ndarray:
    w = np.ones(n)
    w[0] = w[-1] = 0.5
    return w


def _mean(x: np.ndarray) -> float:
    """The time average of samples by the trapezoid rule (the ends half-weighted): for whole periods of a
    sine it is 0 exactly, where the plain sample mean is off by one end sample's share."""
    w = _trapezoid_weights(len(x))
    return float(np.dot(w, x) / w.sum())


def _record_columns(names, data, rows, where: str, direction: str):
    """(time [s], {axis: (column, unit factor)}, median spacing [s]) of a record's table, checked: at least 20
    samples, time increasing, no gap."""
    tcol, axes = _columns_of(names, where, direction)
    if data.shape[0] < 20:
        raise MotionError(f"{where}: {data.shape[0]} samples; at least 20 are needed")
    t = data[:, tcol]
    dts = np.diff(t)
    back = np.flatnonzero(dts <= 0.0)
    if len(back):
        raise MotionError(
            f"{where}: time does not increase at {rows[int(back[0]) + 1]} ({t[back[0] + 1]:g} s after {t[back[0]]:g} s)"
        )
    median = float(np.median(dts))
    gaps = np.flatnonzero(dts > 1.5 * median)
    if len(gaps):
        g = int(gaps[0])
        raise MotionError(
            f"{where}: a gap of {dts[g]:.4g} s before {rows[g + 1]} (the record's spacing is {median:.4g} s)"
        )
    return t, axes, median


def _check_record_steps(t: np.ndarray, median: float, dt_s: float, where: str) -> int:
    """The record's steps of dt_s [s] on its time grid: at least 20, and no more than memory holds."""
    duration = float(t[-1] - t[0])
    n = int(math.floor(duration / dt_s)) + 1
    if n < 20:
        raise MotionError(
            f"{where}: the record lasts {duration:.4g} s, under 20 time steps of {dt_s:.4g} s (its spacing is "
            f"{median:.4g} s: is the time column in seconds?)"
        )
    _check_grid(n, where)
    return n


def check_record_bytes(
    data: bytes, filename: str, dt_s: float | None = None, direction: str = "y", max_rows: int | None = None
) -> int:
    """A record's file checked from its bytes (an upload, before anything is written): the same table checks
    as :func:`read_record`, its span against the time step dt_s [s] if given, at most ``max_rows`` samples; its
    number of samples."""
    where = f"record {Path(filename).name}"
    if len(data) > MAX_FILE_BYTES:
        raise MotionError(f"{where}: {len(data):,} bytes is above the {MAX_FILE_BYTES:,} accepted")
    if str(filename).lower().endswith(".npz"):
        names, table, rows = npz_table(data, where, max_rows)
    else:
        try:
            names, table, rows = csv_table(data.decode("utf-8"), where, max_rows)
        except UnicodeDecodeError:
            raise MotionError(f"{where}: not UTF-8 text") from None
    t, _, median = _record_columns(names, table, rows, where, direction)
    if dt_s is not None:
        _check_record_steps(t, median, dt_s, where)
    return int(table.shape[0])


def read_record(path: str | Path, dt_s: float, direction: str = "y") -> BaseMotion:
    """A recorded foundation acceleration (CSV with a header, or NPZ of named arrays: ``time_s`` and
    ``accel_x_g``/``accel_y_m_s2``/``accel_g`` ... ; a column without an axis goes along ``direction``), on
    the time grid of step dt_s [s]. Refused, naming the row: time not increasing, a gap (a spacing above 1.5x
    the median), a value not finite; and a wrong unit or column name, fewer than 20 samples."""
    path = Path(path)
    where = f"--base-motion {path.name}"
    names, data, rows = _read_table(path, where)
    t, axes, median = _record_columns(names, data, rows, where, direction)
    n = _check_record_steps(t, median, dt_s, where)
    from scipy import signal
    from scipy.integrate import cumulative_trapezoid
    from scipy.interpolate import CubicSpline

    grid = np.arange(n) * dt_s
    acc = np.zeros((n, 2))
    vel = np.zeros((n, 2))
    disp = np.zeros((n, 2))
    fs_record = 1.0 / median
    filtered = fs_record / 2 > 0.8 * (0.5 / dt_s)
    for axis, (col, unit) in axes.items():
        a = data[:, col] * unit
        if filtered:  # the step cannot carry the record's top: low-pass before resampling (zero phase)
            sos = signal.butter(8, 0.8 * (0.5 / dt_s), fs=fs_record, output="sos")
            a = signal.sosfiltfilt(sos, a)
        ai = CubicSpline(t - t[0], a)(grid)
        ai -= _mean(ai)
        v = cumulative_trapezoid(ai, dx=dt_s, initial=0.0)
        v -= np.polyval(np.polyfit(grid, v, 1, w=np.sqrt(_trapezoid_weights(n))), grid)
        x = cumulative_trapezoid(v, dx=dt_s, initial=0.0)
        acc[:, axis], vel[:, axis], disp[:, axis] = ai, v, x - _mean(x)
    digest = __import__("hashlib").sha256(path.read_bytes()).hexdigest()[:12]
    facts = {
        "source": path.name,
        "source_sha256": digest,
        "record_samples": int(data.shape[0]),
        "record_spacing_s": median,
        "resampling": "cubic spline"
        + (f" after a zero-phase Butterworth low-pass at {0.8 * 0.5 / dt_s:.6g} Hz" if filtered else ""),
        "drift_removal": DRIFT_REMOVAL,
        "axes": "".join("xy"[a] for a in sorted(axes)),
        "content_to_hz": min(fs_record / 2, 0.8 * 0.5 / dt_s),
    }
    return BaseMotion("record", (), SampledMotion(dt_s, disp, vel, acc, False), facts)


# ---------------------------------------------------------------------------------------------------- random
@dataclass(frozen=True)
class PsdTable:
    """One-sided acceleration PSD at stated frequencies: ``frequency_hz`` (increasing) and ``psd`` in
    (m/s^2)^2/Hz; between points log-log interpolated, zero outside."""

    frequency_hz: np.ndarray
    psd: np.ndarray  # [(m/s^2)^2/Hz]
    source: str = ""
    unit: str = "m_s2"

    def __call__(self, f) -> np.ndarray:
        f = np.asarray(f, dtype=float)
        out = np.zeros_like(f)
        inside = (f >= self.frequency_hz[0]) & (f <= self.frequency_hz[-1]) & (f > 0)
        out[inside] = np.exp(np.interp(np.log(f[inside]), np.log(self.frequency_hz), np.log(self.psd)))
        return out

    def rms_m_s2(self) -> float:
        """The table's RMS acceleration [m/s^2]: the integral of its log-log interpolation, in closed form
        segment by segment (G = G1 (f/f1)^b)."""
        total = 0.0
        for (f1, f2), (g1, g2) in zip(
            zip(self.frequency_hz[:-1], self.frequency_hz[1:]), zip(self.psd[:-1], self.psd[1:])
        ):
            b = math.log(g2 / g1) / math.log(f2 / f1)
            total += g1 * f1 * (math.log(f2 / f1) if abs(b + 1) < 1e-12 else ((f2 / f1) ** (b + 1) - 1) / (b + 1))
        return math.sqrt(total)

    def to_dict(self) -> dict:
        factor = G_M_S2**2 if self.unit == "g" else 1.0
        return {
            "psd_source": self.source,
            "psd_unit": "g^2/Hz" if self.unit == "g" else "(m/s^2)^2/Hz",
            "psd_table": [[float(f), float(g / factor)] for f, g in zip(self.frequency_hz, self.psd)],
            "psd_table_rms_m_s2": self.rms_m_s2(),
        }


def read_psd(path: str | Path) -> PsdTable:
    """A PSD table (CSV): ``frequency_hz`` and ``psd_g2_hz`` or ``psd_m2_s4_hz``, frequencies increasing,
    values positive, at least two rows."""
    path = Path(path)
    where = f"--base-psd {path.name}"
    names, data, rows = _read_table(path, where)
    return _psd_table(names, data, rows, where, path.name)


def psd_from_text(text: str, name: str = "table typed in the page") -> PsdTable:
    """A PSD table from CSV text (the dashboard's editor): the same columns and checks as :func:`read_psd`."""
    if len(text) > 100_000:
        raise MotionError(f"PSD table: {len(text):,} characters is above the 100,000 accepted")
    names, data, rows = csv_table(text, f"PSD table ({name})")
    return _psd_table(names, data, rows, f"PSD table ({name})", name)


def _psd_table(names, data, rows, where: str, source: str) -> PsdTable:
    names = [n.strip().lower() for n in names]
    if "frequency_hz" not in names or not ({"psd_g2_hz", "psd_m2_s4_hz"} & set(names)) or len(names) != 2:
        raise MotionError(
            f"{where}: columns must be frequency_hz and psd_g2_hz (or psd_m2_s4_hz); got {', '.join(names)}"
        )
    unit = "g" if "psd_g2_hz" in names else "m_s2"
    f = data[:, names.index("frequency_hz")]
    g = data[:, 1 - names.index("frequency_hz")]
    if len(f) < 2:
        raise MotionError(f"{where}: at least two rows are needed")
    for r in range(len(f)):
        if f[r] <= 0 or (r and f[r] <= f[r - 1]):
            raise MotionError(f"{where}: {rows[r]}: frequencies must be positive and increasing")
        if g[r] <= 0:
            raise MotionError(f"{where}: {rows[r]}: a PSD value must be positive (log-log interpolation)")
    if f[-1] > 1e4:
        raise MotionError(f"{where}: frequencies above 1e4 Hz are beyond what this model resolves")
    scale = G_M_S2**2 if unit == "g" else 1.0
    top = int(np.argmax(g))
    if g[top] * scale > MAX_PSD_M2_S4_HZ:
        raise MotionError(
            f"{where}: {rows[top]}: a PSD of {g[top]:.4g} {'g^2' if unit == 'g' else '(m/s^2)^2'}/Hz is beyond "
            f"{MAX_PSD_M2_S4_HZ / G_M_S2**2:.0e} g^2/Hz, the largest this tool takes (a unit or typing error?)"
        )
    return PsdTable(f, g * scale, source, unit)


def random_motion(
    table: PsdTable, duration_s: float, dt_s: float, seed: int, direction: str = "y", tones=()
) -> BaseMotion:
    """Stationary Gaussian foundation motion with acceleration PSD ``table`` along ``direction``, periodic in
    ``duration_s`` (rounded to whole steps), from ``seed``; ``tones`` on top (sine on random)."""
    n = int(round(duration_s / dt_s))
    if n < 64:
        raise MotionError(f"random motion: {duration_s:g} s is under 64 time steps")
    if table.frequency_hz[-1] >= 0.5 / dt_s:
        raise MotionError(
            f"random motion: the PSD reaches {table.frequency_hz[-1]:g} Hz, above the step's Nyquist frequency "
            f"{0.5 / dt_s:g} Hz"
        )
    _check_grid(n, "random motion")
    T = n * dt_s
    f = np.fft.rfftfreq(n, dt_s)
    df = 1.0 / T
    amp = np.sqrt(2.0 * table(f) * df)
    amp[0] = 0.0
    disp = np.zeros((n, 2))
    vel = np.zeros((n, 2))
    acc = np.zeros((n, 2))
    w = 2 * np.pi * f
    w[0] = 1.0  # the zero line has no amplitude
    for k, axis in enumerate(i for i, on in enumerate(AXES[direction]) if on):
        rng = np.random.default_rng(seed + k)
        phase = rng.uniform(0.0, 2 * np.pi, f.shape[0])
        A = amp * np.exp(1j * phase) * (n / 2.0)  # irfft(A) = sum amp cos(2 pi f t + phase)
        acc[:, axis] = np.fft.irfft(A, n)
        vel[:, axis] = np.fft.irfft(A / (1j * w), n)
        disp[:, axis] = np.fft.irfft(-A / (w * w), n)
    facts = {
        "method": SYNTHESIS,
        "seed": int(seed),
        "record_length_s": T,
        "frequency_resolution_hz": df,
        "axes": direction,
        "independent_axes": direction == "xy",
        "top_frequency_hz": float(table.frequency_hz[-1]),
        **table.to_dict(),
    }
    return BaseMotion("random", tuple(tones), SampledMotion(dt_s, disp, vel, acc, True), facts)


# ----------------------------------------------------------------------------------------------------- shock
SHOCK_SHAPES = ("half-sine", "haversine")


def shock_motion(
    shape: str,
    peak_m_s2: float,
    pulse_s: float,
    total_s: float,
    dt_s: float,
    direction: str = "y",
    start_s: float = 0.0,
) -> BaseMotion:
    """A shock pulse of peak acceleration ``peak_m_s2`` lasting ``pulse_s``, from rest at ``start_s`` (the
    foundation still before it), on a grid of total_s."""
    if shape not in SHOCK_SHAPES:
        raise MotionError(f"--base-shock: shape must be one of {', '.join(SHOCK_SHAPES)}, got {shape!r}")
    if not (math.isfinite(peak_m_s2) and 0 < peak_m_s2 <= 1e5):
        raise MotionError("--base-shock: peak acceleration must be in (0, 1e5] m/s^2")
    if not (math.isfinite(pulse_s) and 10 * dt_s <= pulse_s <= total_s - start_s):
        raise MotionError(
            f"--base-shock: the pulse must last at least 10 time steps ({10 * dt_s:.3g} s) and at most the run"
        )
    n = int(round(total_s / dt_s)) + 1
    _check_grid(n, "--base-shock")
    t = np.maximum(np.arange(n) * dt_s - start_s, 0.0)  # time since the pulse began (0 before it)
    A, T = peak_m_s2, pulse_s
    tt = np.minimum(t, T)
    if shape == "half-sine":
        a = np.where(t < T, A * np.sin(np.pi * tt / T), 0.0)  # sin(0) = 0 before the pulse too
        v = A * T / np.pi * (1 - np.cos(np.pi * tt / T))
        x = A * T / np.pi * (tt - T / np.pi * np.sin(np.pi * tt / T))
    else:
        a = np.where(t < T, A * np.sin(np.pi * tt / T) ** 2, 0.0)
        v = A / 2 * (tt - T / (2 * np.pi) * np.sin(2 * np.pi * tt / T))
        x = A / 2 * (tt**2 / 2 - (T / (2 * np.pi)) ** 2 * (1 - np.cos(2 * np.pi * tt / T)))
    x = x + v * (t - tt)  # after the pulse: on at the velocity change
    axes = np.array(AXES[direction])
    facts = {
        "shape": shape,
        "peak_m_s2": A,
        "pulse_s": T,
        "velocity_change_m_s": float(v[-1]),
        "axes": direction,
        "top_frequency_hz": 10.0 / T,
        "start_s": float(start_s),
    }
    return BaseMotion(
        "shock", (), SampledMotion(dt_s, x[:, None] * axes, v[:, None] * axes, a[:, None] * axes, False), facts
    )


def shock_response_spectrum(
    accel_m_s2: np.ndarray, dt_s: float, freqs_hz: np.ndarray, damping: float = 0.05
) -> np.ndarray:
    """Maximax absolute-acceleration shock response spectrum [m/s^2] of base acceleration samples: each
    single-degree-of-freedom oscillator (natural frequency f, damping ratio ``damping``; 0.05 is Q = 10) run
    by the first-order-hold discretisation of its base-acceleration transfer function
    (2 z w s + w^2) / (s^2 + 2 z w s + w^2) (scipy.signal.cont2discrete, 'foh'), over the samples and as long
    again of free response."""
    import warnings

    from scipy import signal

    a = np.concatenate([np.asarray(accel_m_s2, float), np.zeros(len(accel_m_s2))])
    out = np.empty(len(freqs_hz))
    for i, f in enumerate(freqs_hz):
        w = 2 * np.pi * f
        with warnings.catch_warnings():
            # at f dt << 1 the hold's numerator gets a leading coefficient at round-off, which scipy strips with
            # this warning; the filter is the same (tests hold a soft oscillator's value)
            warnings.simplefilter("ignore", signal.BadCoefficients)
            num, den, _ = signal.cont2discrete(([2 * damping * w, w * w], [1.0, 2 * damping * w, w * w]), dt_s, "foh")
        out[i] = np.max(np.abs(signal.lfilter(np.ravel(num), den, a)))
    return out
