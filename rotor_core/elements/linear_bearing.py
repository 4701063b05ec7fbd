"""A linear bearing: stiffness and damping coefficients on the shaft node's lateral translation, constant or
tabulated against shaft speed (fluid-film bearings, seals, ROSS's ``BearingElement`` and ``SealElement``).

It acts between its shaft node and the next body of its station (its outer ring, else its support, else the
foundation). A table is evaluated at one speed when the system is built (:func:`coefficients_at`): the
coefficients a constant-speed run or a modal analysis at that speed needs. Between the table's speeds it is
interpolated (``"linear"`` or ``"pchip"``, shape-preserving cubic); beyond its ends it is extended along the
end slopes, as ROSS does, so a ROSS rotor gives ROSS's numbers there too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.interpolate

from .bearing_laws import BearingLaw, register_bearing_law
from .protocol import Block, Body, two_point


def table_value(speeds: np.ndarray, values: np.ndarray, speed: float, interpolation: str) -> float:
    """One coefficient of a speed table at ``speed`` [rad/s]."""
    speeds, values = np.asarray(speeds, float), np.asarray(values, float)
    if len(speeds) == 1:
        return float(values[0])
    if len(speeds) == 2 or interpolation == "linear":
        inner = float(np.interp(speed, speeds, values))
        if speed < speeds[0]:
            return float(values[0] + (speed - speeds[0]) * (values[1] - values[0]) / (speeds[1] - speeds[0]))
        if speed > speeds[-1]:
            return float(values[-1] + (speed - speeds[-1]) * (values[-1] - values[-2]) / (speeds[-1] - speeds[-2]))
        return inner
    spline = scipy.interpolate.PchipInterpolator(speeds, values)
    clipped = float(np.clip(speed, speeds[0], speeds[-1]))
    end = 0 if speed < speeds[0] else -1
    slope = float(spline.derivative()(speeds[end]))
    return float(spline(clipped)) + (speed - clipped) * slope


def coefficients_at(law, speed_rad_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, C): the 2x2 stiffness [N/m] and damping [N s/m] of a
    :class:`~rotor_core.model.schema.LinearBearingLaw` at a shaft speed [rad/s]."""
    speeds = law.speeds_rad_s if law.speeds_rad_s is not None else (0.0,)

    def value(name: str) -> float:
        return table_value(speeds, getattr(law, name), speed_rad_s, law.interpolation)

    K = np.array([[value("kxx"), value("kxy")], [value("kyx"), value("kyy")]])
    C = np.array([[value("cxx"), value("cxy")], [value("cyx"), value("cyy")]])
    return K, C


@dataclass(frozen=True)
class LinearBearing:
    node: int
    stiffness: np.ndarray  # 2x2 [N/m] on (shaft node - next body) x, y; the force on the shaft is -K u
    damping: np.ndarray  # 2x2 [N s/m]
    side: str = "left"
    outer_ring_mass_kg: float | None = None  # its outer ring as a body, if the station has one
    below: str | None = None  # the body it acts against when there is no outer ring (a support), None: foundation

    @property
    def outer_ring(self) -> str:
        return f"outer_ring_{self.side}"

    def bodies(self) -> list[Body]:
        return [Body(self.outer_ring)] if self.outer_ring_mass_kg is not None else []

    def blocks(self) -> list[Block]:
        shaft = [f"shaft[{self.node}].x", f"shaft[{self.node}].y"]
        blocks = []
        other = self.outer_ring if self.outer_ring_mass_kg is not None else self.below
        if self.outer_ring_mass_kg is not None:
            m = self.outer_ring_mass_kg
            blocks.append(Block(Body(self.outer_ring).dof_names, mass=np.eye(2) * m, gravity=np.array([0.0, -m])))
        if other is None:
            blocks.append(Block(shaft, stiffness=np.asarray(self.stiffness), damping=np.asarray(self.damping)))
        else:
            dofs = [*shaft, f"{other}.x", f"{other}.y"]
            blocks.append(Block(dofs, stiffness=two_point(self.stiffness), damping=two_point(self.damping)))
        return blocks


# ---------------------------------------------------------------------- as a model file's law
def read_law(where: str, t: dict):
    """The ``linear = {...}`` table of a model file's bearing: a :class:`~rotor_core.model.schema.LinearBearingLaw`."""
    from ..model.fields import keys, num
    from ..model.schema import LinearBearingLaw, ModelFileError

    keys(where, t, set(LinearBearingLaw.COEFFICIENTS) | {"speeds_rad_s", "interpolation"}, {"kxx"})
    speeds = t.get("speeds_rad_s")
    if speeds is not None:
        if not isinstance(speeds, list) or not speeds:
            raise ModelFileError(f"{where}.speeds_rad_s: expected a list of speeds")
        speeds = tuple(num(where, {"speeds_rad_s": w}, "speeds_rad_s") for w in speeds)
    size = len(speeds) if speeds else 1
    defaults = dict(kyy=t["kxx"], cyy=t.get("cxx", 0.0))

    def table(key: str) -> tuple:
        v = t.get(key, defaults.get(key, 0.0))
        values = v if isinstance(v, list) else [v] * size
        return tuple(num(where, {key: x}, key) for x in values)

    return LinearBearingLaw(
        **{k: table(k) for k in LinearBearingLaw.COEFFICIENTS},
        speeds_rad_s=speeds,
        interpolation=str(t.get("interpolation", "linear")),
    )


def make_bearing(law, station, key: str, coefficient_speed_rad_s: float, below: str | None) -> LinearBearing:
    """A station's linear bearing, its coefficients at ``coefficient_speed_rad_s``."""
    K, C = coefficients_at(law, coefficient_speed_rad_s)
    return LinearBearing(station.node, K, C, key, station.outer_ring_mass_kg, below)


register_bearing_law(BearingLaw("linear", read_law, make_bearing))
