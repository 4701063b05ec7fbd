"""The foundation turning (issue 37 item 3): a rotor on a base that pitches and yaws, as a tail boom does.

The equations are written in the frame that turns with the base (the bearings and supports are fixed in it, and
the rotor's spin Omega is relative to it, since the drive sits on the base). The base turns about an axis
perpendicular to the shaft through the point ``pivot_z_m`` of the shaft's axis (z along the shaft, the model's
own coordinate), at angular velocity ``w_b(t) = (p, q, 0)``: p about X (pitch of a boom along Z), q about Y
(yaw). Its translation stays what :mod:`rotor_core.base_motion` already gives through the supports.

In the turning frame a body at ``r = (x, y, z - z_p)`` has, beside its relative acceleration, the Euler
acceleration ``w_b' x r`` and the centripetal ``w_b x (w_b x r)``; the Coriolis term ``2 w_b x v`` of lateral
velocities is axial (not modelled). A spinning section's angular momentum ``H = (I_d (p + phi') + I_p Omega psi,
I_d (q + psi') - I_p Omega phi, I_p Omega)`` turned at w_b needs ``w_b x H``. To first order in the base's rate
(e.g. Duchemin, Berlioz and Ferraris, *J. Vib. Acoust.* 128 (2006) 576-585, for a rotor on a moving support),
this adds a load and nothing else:

    F_rot(t) = -M (e_X p'(t) + e_Y q'(t)) - Omega G (e_X p(t) + e_Y q(t)),

where ``e_X`` is the rigid rotation about X through the pivot (``y = -(z - z_p)``, ``phi = 1`` on the shaft; the
supports and outer rings at their stations' z), and ``e_Y`` about Y (``x = z - z_p``, ``psi = 1``). The first
term is the base's angular acceleration acting on every mass and diametral inertia (a lateral acceleration
growing with the distance from the pivot); the second is the gyroscopic moment of the spin turned with the base:
a steady pitch rate p makes the bearings carry the couple ``I_p Omega p`` as forces along X, ``I_p Omega p / L``
at a span L (``tests/test_base_rotation.py`` holds a run to that closed form). The centripetal terms are second
order: a stiffness change of order ``m w_b^2`` against the rotor's ``m w_n^2``, ``(w_b / w_n)^2`` (1e-5 for
1 rad/s against a 50 Hz mode); they are left out and every result says so with that ratio.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

AXIS_INDEX = {"x": 0, "y": 1}
MAX_RATE_RAD_S = 10.0  # 573 deg/s: above any manoeuvre; the first-order model's (w_b / w_n)^2 grows with it


class RotationError(ValueError):
    """A base-rotation input that cannot be used, in one line."""


@dataclass(frozen=True)
class RateTone:
    """An angular-rate tone ``rate = amplitude_rad_s sin(2 pi frequency_hz t + phase)`` about ``axis``."""

    frequency_hz: float
    amplitude_rad_s: float
    phase_deg: float = 0.0
    axis: str = "x"

    def to_dict(self) -> dict:
        return dict(
            frequency_hz=self.frequency_hz,
            amplitude_rad_s=self.amplitude_rad_s,
            phase_deg=self.phase_deg,
            axis=self.axis,
        )


@dataclass(frozen=True)
class RateRecord:
    """A recorded angular-rate history of the base: times [s] from 0 and rates (n, 2) about X and Y [rad/s]."""

    t_s: np.ndarray
    rate_rad_s: np.ndarray
    source: str = ""

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1])

    def on_grid(self, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
        """(rate, its time derivative), each (n, 2), at t = j dt_s over the record (a cubic spline through the
        samples and its derivative; the record is not periodic, so a run may not outlast it)."""
        from scipy.interpolate import CubicSpline

        n = int(math.floor(self.duration_s / dt_s)) + 1
        spline = CubicSpline(self.t_s, self.rate_rad_s, axis=0)
        t = np.arange(n) * dt_s
        return np.ascontiguousarray(spline(t)), np.ascontiguousarray(spline(t, 1))


_RATE_COLUMNS = {"rate_x_rad_s": 0, "rate_y_rad_s": 1}


def read_rate_record(path) -> RateRecord:
    """A CSV of the base's angular rate: ``time_s`` and ``rate_x_rad_s`` and/or ``rate_y_rad_s`` (rate about X,
    about Y); time increasing, every value finite, rates within the model's range; one line on any fault."""
    from pathlib import Path

    from .base_motion import MAX_FILE_BYTES, MotionError, csv_table

    path = Path(path)
    where = f"--base-rate-record {path.name}"
    try:
        size = path.stat().st_size
    except OSError as e:
        raise RotationError(f"{where}: cannot be read ({e.strerror})") from None
    if size > MAX_FILE_BYTES:
        raise RotationError(f"{where}: {size:,} bytes, above the {MAX_FILE_BYTES:,} taken")
    try:
        names, data, rows = csv_table(path.read_text(errors="replace"), where)
    except MotionError as e:
        raise RotationError(str(e)) from None
    names = [n.lower() for n in names]
    if "time_s" not in names or not any(n in _RATE_COLUMNS for n in names):
        raise RotationError(f"{where}: the header must name time_s and rate_x_rad_s and/or rate_y_rad_s, got {names}")
    unknown = [n for n in names if n != "time_s" and n not in _RATE_COLUMNS]
    if unknown:
        raise RotationError(f"{where}: unknown column {unknown[0]!r} (time_s, rate_x_rad_s, rate_y_rad_s)")
    if data.shape[0] < 4:
        raise RotationError(f"{where}: {data.shape[0]} rows; a record needs at least 4")
    t = data[:, names.index("time_s")]
    steps = np.diff(t)
    if not np.all(steps > 0):
        k = int(np.flatnonzero(~(steps > 0))[0]) + 1
        raise RotationError(f"{where}: {rows[k]}: time does not increase")
    rate = np.zeros((len(t), 2))
    for name, i in _RATE_COLUMNS.items():
        if name in names:
            rate[:, i] = data[:, names.index(name)]
    if np.max(np.abs(rate)) > MAX_RATE_RAD_S:
        k = int(np.argmax(np.max(np.abs(rate), axis=1)))
        raise RotationError(f"{where}: {rows[k]}: a rate above {MAX_RATE_RAD_S:g} rad/s")
    return RateRecord(t - t[0], rate, path.name)


@dataclass(frozen=True)
class BaseRotation:
    """The base's angular velocity [rad/s]: a constant part ``rate_rad_s`` (about X, about Y) plus ``tones``,
    turning about the point ``pivot_z_m`` [m] of the shaft's axis."""

    rate_rad_s: tuple[float, float] = (0.0, 0.0)
    tones: tuple[RateTone, ...] = ()
    pivot_z_m: float = 0.0
    roll_rad_s: float = 0.0  # a steady rate about the shaft's own axis (Z) [rad/s]: exact, see roll_matrices
    record: RateRecord | None = None  # a recorded rate history about X and Y, on top of the rest
    facts: dict = field(default_factory=dict)

    def check(self) -> BaseRotation:
        if not (math.isfinite(self.roll_rad_s) and abs(self.roll_rad_s) <= MAX_RATE_RAD_S):
            raise RotationError(
                f"base rotation: roll rate {self.roll_rad_s!r} rad/s must be finite, at most {MAX_RATE_RAD_S:g}"
            )
        for name, v in (("rate about X", self.rate_rad_s[0]), ("rate about Y", self.rate_rad_s[1])):
            if not (math.isfinite(v) and abs(v) <= MAX_RATE_RAD_S):
                raise RotationError(f"base rotation: {name} {v!r} rad/s must be finite, at most {MAX_RATE_RAD_S:g}")
        if not (math.isfinite(self.pivot_z_m) and abs(self.pivot_z_m) <= 1e3):
            raise RotationError(f"base rotation: pivot_z_m {self.pivot_z_m!r} must be finite, within 1000 m")
        for k, t in enumerate(self.tones):
            where = f"base rotation tone {k + 1}"
            if not (math.isfinite(t.frequency_hz) and 0.0 < t.frequency_hz <= 1e4):
                raise RotationError(f"{where}: frequency must be in (0, 1e4] Hz")
            if not (math.isfinite(t.amplitude_rad_s) and 0.0 <= t.amplitude_rad_s <= MAX_RATE_RAD_S):
                raise RotationError(f"{where}: amplitude must be in [0, {MAX_RATE_RAD_S:g}] rad/s")
            if not math.isfinite(t.phase_deg):
                raise RotationError(f"{where}: phase must be finite")
            if t.axis not in AXIS_INDEX:
                raise RotationError(f"{where}: axis must be x or y")
        return self

    @property
    def peak_rate_rad_s(self) -> float:
        """A bound on |w_b| [rad/s]: the constant part's size plus every tone's amplitude."""
        recorded = float(np.max(np.abs(self.record.rate_rad_s))) if self.record is not None else 0.0
        return math.hypot(*self.rate_rad_s, self.roll_rad_s) + sum(t.amplitude_rad_s for t in self.tones) + recorded

    @property
    def top_frequency_hz(self) -> float:
        return max((t.frequency_hz for t in self.tones), default=0.0)

    def to_dict(self) -> dict:
        return dict(
            rate_rad_s=list(self.rate_rad_s),
            roll_rad_s=self.roll_rad_s,
            tones=[t.to_dict() for t in self.tones],
            pivot_z_m=self.pivot_z_m,
            record=None
            if self.record is None
            else dict(source=self.record.source, duration_s=self.record.duration_s, samples=len(self.record.t_s)),
            **self.facts,
        )


def parse_rate_tones(text: str) -> tuple[RateTone, ...]:
    """``"f_hz:amplitude_rad_s[:phase_deg[:x|y]],..."`` -> rate tones (axis x unless named)."""
    tones = []
    for k, item in enumerate(s.strip() for s in str(text)[:10_000].split(",")):
        parts = item.split(":")
        where = f"--base-rate-tones item {k + 1} ({item[:40]!r})"
        if not 2 <= len(parts) <= 4:
            raise RotationError(f"{where}: write f_hz:amplitude_rad_s[:phase_deg[:x|y]]")
        try:
            f, a = float(parts[0]), float(parts[1])
            ph = float(parts[2]) if len(parts) > 2 and parts[2] else 0.0
        except ValueError:
            raise RotationError(f"{where}: frequency, amplitude and phase must be numbers") from None
        axis = parts[3].strip().lower() if len(parts) > 3 else "x"
        tones.append(RateTone(f, a, ph, axis))
    return tuple(tones)


def rigid_rotation(system, axis: str, pivot_z_m: float) -> np.ndarray:
    """The system's DOFs under a unit rigid rotation of the base about X (``axis`` "x") or Y through the point
    ``pivot_z_m`` of the shaft axis: the shaft's nodes and every station's bodies (outer ring, support) at their
    node's z; bodies with no mass (a ring's internal coordinates) get 0, which their rows never weigh."""
    d = system.dofs
    z = system.shaft.node_z_m - pivot_z_m
    e = np.zeros(len(d))
    lateral, tilt, sign = ("y", "phi", -1.0) if axis == "x" else ("x", "psi", 1.0)
    e[d.shaft_indices(lateral)] = sign * z
    e[d.shaft_indices(tilt)] = 1.0
    for key, node in system.stations:
        for body in ("outer_ring", "support"):
            name = f"{body}_{key}.{lateral}"
            if name in d:
                e[d.index(name)] = sign * z[node]
    return e


def rotation_gains(system, pivot_z_m: float, spin_rad_s: float) -> tuple[dict, dict]:
    """Per axis ("x", "y"): the load [N] on every DOF per unit angular acceleration [rad/s^2], ``-M e``, and per
    unit rate [rad/s], ``-Omega G e``."""
    inertia, gyro = {}, {}
    for axis in AXIS_INDEX:
        e = rigid_rotation(system, axis, pivot_z_m)
        inertia[axis] = -(system.mass @ e)  # per unit p' (or q') [N per rad/s^2]
        gyro[axis] = -spin_rad_s * (system.gyroscopic @ e)  # per unit p (or q) [N per rad/s]
    return inertia, gyro


def record_table(system, rotation: BaseRotation, spin_rad_s: float, dt_s: float):
    """The kernel's sampled-load table of a rate record (:class:`rotor_core.integrate.Loads`' ``table_*``): one
    row per DOF and axis, ``load = gyro * rate + inertia * rate'`` with the rate and its derivative on the step
    grid as the table's two columns."""
    inertia, gyro = rotation_gains(system, rotation.pivot_z_m, spin_rad_s)
    dofs, axes, ks, cs = [], [], [], []
    for axis, i in AXIS_INDEX.items():
        if not np.any(rotation.record.rate_rad_s[:, i]):
            continue
        for j in np.flatnonzero((gyro[axis] != 0.0) | (inertia[axis] != 0.0)):
            dofs.append(int(j))
            axes.append(i)
            ks.append(float(gyro[axis][j]))
            cs.append(float(inertia[axis][j]))
    rate, rate_dot = rotation.record.on_grid(dt_s)
    return (
        np.array(dofs, np.int64),
        np.array(axes, np.int64),
        np.array(ks, float),
        np.array(cs, float),
        rate,
        rate_dot,
    )


def rotation_loads(system, rotation: BaseRotation, spin_rad_s: float):
    """The kernel's load rows of a base rotation at spin Omega [rad/s]: ``(constant [N] on every DOF, harmonic
    (dof, sin, cos, w) rows)`` from ``F = -M (e_X p' + e_Y q') - Omega G (e_X p + e_Y q)``."""
    n = system.n_dof
    inertia, gyro = rotation_gains(system, rotation.pivot_z_m, spin_rad_s)
    constant = np.zeros(n)
    for axis, i in AXIS_INDEX.items():
        constant += gyro[axis] * rotation.rate_rad_s[i]
    dofs, sins, coss, ws = [], [], [], []
    for tone in rotation.tones:
        w = 2 * np.pi * tone.frequency_hz
        ph = np.deg2rad(tone.phase_deg)
        a = gyro[tone.axis] * tone.amplitude_rad_s  # times sin(w t + ph)
        b = inertia[tone.axis] * tone.amplitude_rad_s * w  # times cos(w t + ph)
        s_c = a * np.cos(ph) - b * np.sin(ph)
        c_c = a * np.sin(ph) + b * np.cos(ph)
        for j in np.flatnonzero((s_c != 0.0) | (c_c != 0.0)):
            dofs.append(int(j))
            sins.append(float(s_c[j]))
            coss.append(float(c_c[j]))
            ws.append(w)
    return constant, (np.array(dofs, np.int64), np.array(sins), np.array(coss), np.array(ws))


def roll_matrices(system, roll_rad_s: float, spin_rad_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(damping, stiffness) of the system seen from a base rolling at a steady ``r`` [rad/s] about the shaft's
    axis, the spin ``Omega`` [rad/s] being relative to the base: ``C + 2 r M R + r G`` and
    ``K + r (Omega + r) G R + r^2 M R^2`` (the integrator adds ``Omega G`` itself).

    Exact for an axisymmetric rotor (its M, G and K commute with the turn's generator R, as
    :mod:`rotor_core.elements.rotating` tests): with ``q_inertial = T(r t) q``, ``M q_in'' = M T (q'' + 2 r R q' +
    r^2 R^2 q)`` (Coriolis and centripetal) and the spin is ``Omega + r`` in inertial space, so its gyroscopic
    term ``(Omega + r) G (q' + r R q)``; the bearings, rings and supports are fixed in the base, their terms as
    they were. So a rotor on isotropic supports whirls, seen from the base, at its inertial whirl frequencies
    (at spin Omega + r) shifted by -r: forward ones lower, backward ones higher (tests/test_base_rotation.py)."""
    from .elements.rotating import rotation_generator

    R = rotation_generator(system.dofs.names)
    r = float(roll_rad_s)
    M, G = system.mass, system.gyroscopic
    C = system.damping + 2 * r * (M @ R) + r * G
    K = system.stiffness + r * (spin_rad_s + r) * (G @ R) + r * r * (M @ R @ R)
    return C, K


def neglected_ratio(rotation: BaseRotation, first_mode_hz: float) -> float:
    """``(w_b / w_1)^2``: the size of the centripetal terms left out, against the first mode's stiffness."""
    if not first_mode_hz > 0:
        return math.nan
    return (rotation.peak_rate_rad_s / (2 * np.pi * first_mode_hz)) ** 2


def rotation_text(rotation: BaseRotation) -> str:
    """The base rotation in words, for a result's assumptions."""
    parts = []
    p, q = rotation.rate_rad_s
    if p or q:
        parts.append(f"steady rate {p:g} rad/s about X, {q:g} rad/s about Y")
    if rotation.roll_rad_s:
        parts.append(f"steady roll {rotation.roll_rad_s:g} rad/s about the shaft's axis (gravity fixed in the base)")
    if rotation.record is not None:
        parts.append(f"the rate record {rotation.record.source} ({rotation.record.duration_s:g} s)")
    parts += [
        f"{t.amplitude_rad_s:g} rad/s at {t.frequency_hz:g} Hz about {t.axis.upper()}"
        + (f" (phase {t.phase_deg:g} deg)" if t.phase_deg else "")
        for t in rotation.tones
    ]
    text = "; ".join(parts) or "no rate"
    ratio = rotation.facts.get("neglected_ratio")
    pitch_yaw = any(rotation.rate_rad_s) or bool(rotation.tones) or rotation.record is not None
    tail = (
        f", pitch and yaw to first order (their centripetal terms left out, (w_b/w_1)^2 = {ratio:.2g})"
        if ratio is not None and pitch_yaw
        else ""
    )
    return f"base rotation {text}, about z = {rotation.pivot_z_m:g} m{tail}"
