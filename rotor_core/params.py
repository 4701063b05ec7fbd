"""Every physical and numerical parameter of the coupled model, with units and bounds.

One ``param.Parameterized`` class, :class:`RotorParams`, holds them all, so the command line, the sweeps,
the reports and the dashboard share one definition (bounds, units, docs). ``RotorParams.preset("paper")``
gives the paper's values (MODEL-NOTES section 3). Where the paper is silent, the parameter's doc says what
default was chosen and why.
"""

from __future__ import annotations

import math

import param

from .errors import ModelError
from .limits import MAX_NODES
from .param_fields import FIELDS, GROUPS, Field, flag_params, live_params  # noqa: F401  (their old home)

GRAVITY_M_S2 = 9.81
MIN_STEPS_PER_PERIOD = 10  # a set dt_s must resolve the fastest excitation at least this well
MAX_PARAMS_TEXT = 1_000_000  # characters: a parameters file is ~3 kB; a larger one is refused before parsing


class RotorParams(param.Parameterized):
    """Parameters of the rotor - ball bearing - damping ring - support model (SI units)."""

    model = param.String(
        "paper",
        doc="The machine: 'paper' (the paper's, from these knobs), a built-in model (tail-rotor-driveline) or a "
        "model file's path (a model file or a ROSS Rotor.save() file). For any but 'paper' the machine is the "
        "file's: the shaft, bearing, ring and support knobs are not used (rotor_core.model.resolve).",
    )

    # ---- shaft (hollow aluminium tube, Timoshenko elements) ----
    length_m = param.Number(1.4, bounds=(0.05, 20.0), doc="Shaft length L [m].")
    youngs_modulus_pa = param.Number(6.8e10, bounds=(1e8, 1e12), doc="Young's modulus E [Pa].")
    poisson = param.Number(0.3, bounds=(0.0, 0.49), doc="Poisson's ratio mu [-].")
    density_kg_m3 = param.Number(2800.0, bounds=(100.0, 30000.0), doc="Shaft density rho [kg/m^3].")
    inner_radius_m = param.Number(0.084, bounds=(0.0, 1.0), doc="Tube inner radius r1 [m].")
    outer_radius_m = param.Number(0.09, bounds=(1e-4, 1.0), doc="Tube outer radius r2 [m].")
    n_elements = param.Integer(
        20,
        bounds=(2, MAX_NODES - 1),
        doc="Shaft elements NE [-] (not in the paper; a model's nodes less one).",
    )
    shear_coefficient = param.Number(
        None,
        allow_None=True,
        bounds=(0.1, 1.0),
        doc="Timoshenko shear coefficient kappa [-]; None: Cowper's formula for a hollow circular section.",
    )
    rayleigh_xi1 = param.Number(
        0.01,
        bounds=(0.0, 0.5),
        doc="Rotor Rayleigh damping ratio at the first natural frequency [-]. Not given by the paper; 1% is a "
        "light, typical value for a bolted metallic shaft.",
    )
    rayleigh_xi2 = param.Number(
        0.01, bounds=(0.0, 0.5), doc="Rotor Rayleigh damping ratio at the second natural frequency [-]."
    )
    rotor_damping_frame = param.Selector(
        default="foundation",
        objects=["foundation", "inertial"],
        doc="What the rotor's mass-proportional Rayleigh damping alpha M damps: 'foundation', velocity relative "
        "to the shaken foundation (a moving base drags nothing); 'inertial', absolute velocity, the paper's eq. "
        "(14) as written (docs/model.md, 'Rotor damping and the moving base'). A model's is its file's.",
    )

    # ---- ball bearings (one at each shaft end) ----
    n_balls = param.Integer(8, bounds=(3, 40), doc="Number of balls N [-].")
    clearance_m = param.Number(20e-6, bounds=(0.0, 1e-3), doc="Radial clearance gamma0 [m].")
    contact_stiffness = param.Number(7.05e9, bounds=(1e6, 1e12), doc="Hertz contact stiffness kp [N/m^1.5].")
    inner_race_radius_m = param.Number(0.0401, bounds=(1e-3, 1.0), doc="Inner race radius r [m].")
    outer_race_radius_m = param.Number(0.0639, bounds=(1e-3, 1.0), doc="Outer race radius R [m].")
    bearing_damping = param.Number(300.0, bounds=(0.0, 1e6), doc="Bearing viscous damping c [N s/m].")
    b_n = param.Number(
        3.2,
        allow_None=True,
        bounds=(0.1, 40.0),
        doc="VC ratio B_N = f_vc / f_rot [-]; None: from geometry, N r / (r + R). Default 3.2, the value the "
        "paper uses throughout (f_vc = 224 Hz at 4200 rpm); its own radii give 3.085 (the 'geometric' preset).",
    )
    cage_angle0_deg = param.Number(
        0.0, bounds=(-360.0, 360.0), doc="Cage angle at t = 0 [deg] (ball 1 at this angle from +X)."
    )
    inner_ring_mass_kg = param.Number(
        0.08,
        bounds=(0.0, 100.0),
        doc="Inner ring mass on each end node [kg] (the paper's second 'm_bsl = m_bsr = 0.08 kg').",
    )
    outer_ring_mass_kg = param.Number(0.05, bounds=(1e-4, 100.0), doc="Outer ring mass m_bw, each side [kg].")

    # ---- rubber damping rings ----
    ring_model = param.Selector(
        default="skew",
        objects=["skew", "viscous", "hysteretic", "none"],
        doc="'skew': the paper's eq. (10), k1 [[1, -eta], [eta, 1]] (circulatory: damps forward whirl, feeds "
        "backward whirl). 'viscous': k1 plus the equivalent viscous damper c = eta k1 / (2 pi f_ref), passive. "
        "'hysteretic': causal and passive, loss factor eta over 5-1000 Hz and storage stiffness k1 at f_ref "
        "(a Kelvin chain with internal coordinates, docs/model.md). "
        "'none': no rubber ring, the outer ring mounted straight in its support (rigid_mount_stiffness).",
    )
    rigid_mount_stiffness = param.Number(
        1e9,
        bounds=(1e6, 1e11),
        doc="With ring_model='none': stiffness of the direct outer ring - support fit [N/m], undamped. 1e9 is "
        "twice the support's own spring and 40x the loaded bearing, so the fit is effectively rigid.",
    )
    ring_stiffness = param.Number(1.5e6, bounds=(1e2, 1e11), doc="Ring stiffness k1 [N/m].")
    loss_factor = param.Number(0.12, bounds=(0.0, 2.0), softbounds=(0.0, 0.6), doc="Ring loss factor eta [-].")
    ring_reference_hz = param.Number(
        75.0,
        bounds=(0.1, 1e4),
        doc="f_ref [Hz] at which the 'viscous' ring matches the hysteretic loss eta k1 and the 'hysteretic' ring's "
        "storage stiffness is k1. Default 75 Hz: the coupled system's first (isolation) mode, where the ring's "
        "damping matters most.",
    )

    # ---- supports on the foundation ----
    support_mass_kg = param.Number(10.0, bounds=(1e-3, 1e4), doc="Support mass m_bs, each side [kg].")
    support_stiffness_x = param.Number(5e8, bounds=(1.0, 1e12), doc="Support-foundation stiffness k_x1 [N/m].")
    support_stiffness_y = param.Number(5e8, bounds=(1.0, 1e12), doc="Support-foundation stiffness k_y1 [N/m].")
    support_damping_x = param.Number(1050.0, bounds=(0.0, 1e8), doc="Support-foundation damping c_x1 [N s/m].")
    support_damping_y = param.Number(1050.0, bounds=(0.0, 1e8), doc="Support-foundation damping c_y1 [N s/m].")

    # ---- operating point and excitation ----
    speed_rpm = param.Number(
        4200.0, bounds=(0.0, 60000.0), softbounds=(0.0, 20000.0), doc="Shaft speed [rpm] (start speed of a run-up)."
    )
    angular_accel_rad_s2 = param.Number(
        0.0, bounds=(0.0, 1e6), doc="Run-up angular acceleration alpha [rad/s^2]; 0: constant speed."
    )
    final_speed_rpm = param.Number(
        20000.0, bounds=(0.0, 60000.0), doc="Speed at which a run-up stops accelerating [rpm]."
    )
    base_amplitude_m = param.Number(
        0.0, bounds=(0.0, 0.05), softbounds=(0.0, 1e-3), doc="Foundation displacement amplitude A [m]."
    )
    base_frequency_hz = param.Number(
        0.0, bounds=(0.0, 1e4), softbounds=(0.0, 700.0), doc="Foundation excitation frequency f_base [Hz]."
    )
    base_direction = param.Selector(
        default="y",
        objects=["y", "x", "xy"],
        doc="Direction of the foundation motion (Y vertical; 'xy': both, in phase).",
    )
    unbalance_kgm = param.Number(
        0.0, bounds=(0.0, 1.0), softbounds=(0.0, 1e-4), doc="Unbalance U [kg m] (paper: 10 g mm = 1e-5)."
    )
    unbalance_node = param.Integer(
        None, allow_None=True, bounds=(0, 200), doc="Shaft node carrying the unbalance; None: the middle node."
    )
    gravity_m_s2 = param.Number(GRAVITY_M_S2, bounds=(0.0, 100.0), doc="Gravity along -Y [m/s^2].")

    # ---- numerics ----
    steps_per_period = param.Integer(200, bounds=(10, 100000), doc="Steps per shortest excitation period (paper: 200).")
    dt_s = param.Number(
        None,
        allow_None=True,
        bounds=(1e-9, 1e-2),
        doc="Time step [s]; None: the paper's rule (1/steps_per_period of the shortest "
        "excitation period), capped at max_dt_s.",
    )
    max_dt_s = param.Number(
        1e-4,
        bounds=(1e-9, 1e-2),
        doc="Largest step the paper's rule may give [s]: at low speed (300 rpm) it keeps "
        "100+ steps in a period of the first modes.",
    )
    newmark_beta = param.Number(0.25, bounds=(0.0, 0.5), doc="Newmark beta (0.25: average acceleration).")
    newmark_gamma = param.Number(0.5, bounds=(0.5, 1.0), doc="Newmark gamma (0.5: no numerical damping).")
    divergence_clearances = param.Number(
        10.0,
        bounds=(1.0, 1e6),
        doc="A bearing's relative displacement (shaft end - outer ring) above this many radial clearances is "
        "divergence [-]. Default 10: a Hertz contact deflection of 9 clearances (180 um, about 20 kN) is far past "
        "what the bearing survives, and a growing whirl passes it within a few periods of its growth.",
    )
    divergence_limit_m = param.Number(
        1.0,
        bounds=(1e-6, 10.0),
        doc="Numerical guard: any displacement above this [m] (or rotation [rad]), or a non-finite one, stops the "
        "run. The verdict is the bearing bound (divergence_clearances); this only catches runaway numerics.",
    )
    imperfection_m = param.Number(
        1e-8,
        bounds=(0.0, 1e-4),
        doc="Deliberate antisymmetric initial offset [m]: the shaft starts tilted by this much at each end (+X at "
        "the left, -X at the right, a rigid tilt about midspan) from its static equilibrium, so a verdict on an "
        "unstable conical (backward) whirl never rests on exact symmetry or round-off. Default 10 nm: far below "
        "the clearance, far above round-off (1e-18 m).",
    )

    PRESETS = {
        # MODEL-NOTES section 3; B_N = 3.2 as the paper used (geometry gives 3.085).
        "paper": dict(b_n=3.2),
        # The same machine with the paper's geometric B_N: for checking what the 3.2 changes.
        "geometric": dict(b_n=None),
        # The paper's machine with the causal, passive hysteretic ring: bounded where the skew form can grow.
        "passive": dict(b_n=3.2, ring_model="hysteretic"),
        # ... and with the equivalent viscous ring (the passive preset of 0.2).
        "viscous": dict(b_n=3.2, ring_model="viscous"),
    }

    @classmethod
    def preset(cls, name: str = "paper", **overrides) -> RotorParams:
        if name not in cls.PRESETS:
            raise ValueError(f"preset must be one of {sorted(cls.PRESETS)}, got {name!r}")
        values = dict(cls.PRESETS[name])
        values.update(overrides)
        return cls(**values)

    # ---- derived quantities ----
    @property
    def b_n_geometric(self) -> float:
        r, R = self.inner_race_radius_m, self.outer_race_radius_m
        return self.n_balls * r / (r + R)

    @property
    def b_n_used(self) -> float:
        return self.b_n if self.b_n is not None else self.b_n_geometric

    @property
    def omega_rad_s(self) -> float:
        return self.speed_rpm * 2.0 * math.pi / 60.0

    @property
    def f_rot_hz(self) -> float:
        return self.speed_rpm / 60.0

    @property
    def f_vc_hz(self) -> float:
        return self.b_n_used * self.f_rot_hz

    @property
    def middle_node(self) -> int:
        return self.n_elements // 2

    @property
    def unbalance_node_used(self) -> int:
        return self.middle_node if self.unbalance_node is None else self.unbalance_node

    def check(self) -> None:
        """Cross-parameter checks that single-parameter bounds cannot express: of the machine (the paper's
        knobs, or a model's mirrors: :func:`rotor_core.model.resolve.check_bound`), then of the run."""
        if self.model != "paper":
            from .model.resolve import check_bound

            check_bound(self)
        else:
            self._check_paper_machine()
        if self.angular_accel_rad_s2 > 0 and self.final_speed_rpm < self.speed_rpm:
            raise ModelError("final_speed_rpm must be >= speed_rpm for a run-up")
        if self.dt_s is not None:
            f_max = self._highest_excitation_hz()
            if f_max > 0 and 1.0 / (f_max * self.dt_s) < MIN_STEPS_PER_PERIOD:
                raise ModelError(
                    f"dt_s ({self.dt_s:g} s) gives {1.0 / (f_max * self.dt_s):.3g} steps per period of the fastest "
                    f"excitation ({f_max:.4g} Hz); at least {MIN_STEPS_PER_PERIOD} are needed (the paper uses 200)"
                )
        # Newmark is unconditionally stable only for 2 beta >= gamma >= 1/2; below that the shaft's
        # highest modes (tens of kHz) blow up at any practical step, and beta = 0 cannot be solved implicitly.
        if not (self.newmark_beta > 0 and 2 * self.newmark_beta >= self.newmark_gamma):
            raise ModelError(
                f"newmark_beta ({self.newmark_beta:g}) must be > 0 and at least newmark_gamma / 2 "
                f"({self.newmark_gamma / 2:g}): Newmark is unconditionally stable only for 2 beta >= gamma >= 1/2"
            )

    def _check_paper_machine(self) -> None:
        """The paper's knobs together: tube radii, the unbalance node, Rayleigh ratios, the ring law's limits."""
        if self.inner_radius_m >= self.outer_radius_m:
            raise ModelError(
                f"inner_radius_m ({self.inner_radius_m}) must be below outer_radius_m ({self.outer_radius_m})"
            )
        if self.unbalance_node is not None and self.unbalance_node > self.n_elements:
            raise ModelError(f"unbalance_node must be in 0..{self.n_elements} (n_elements), got {self.unbalance_node}")
        # Rayleigh damping C = a M + b K is a damper only with a, b >= 0: xi2 within [xi1 w1/w2, xi1 w2/w1]
        from .elements.shaft import params_rayleigh

        ray = params_rayleigh(self)
        if ray["alpha"] < 0 or ray["beta"] < 0:
            r = ray["f2_hz"] / ray["f1_hz"]
            raise ModelError(
                f"rayleigh_xi2 ({self.rayleigh_xi2:g}) must lie within [{self.rayleigh_xi1 / r:.3g}, "
                f"{self.rayleigh_xi1 * r:.3g}] for rayleigh_xi1 = {self.rayleigh_xi1:g} (the modes' frequency ratio "
                f"{r:.3g}): otherwise the Rayleigh damping matrix has a negative part and feeds the rotor's modes"
            )
        from .elements.ring_laws import ring_law

        law = ring_law(self.ring_model)
        if law.check is not None:
            try:
                law.check(self)
            except ValueError as e:
                raise ModelError(str(e)) from None

    def estimated_steps(self, duration_s: float, discard_max_s: float = 0.0) -> int:
        """Time steps a run of duration_s (plus at most discard_max_s of transient) takes: the cost estimate
        that commands and the dashboard show before large work."""
        return int(math.ceil((duration_s + discard_max_s) / self.time_step()))

    @property
    def divergence_bound_m(self) -> float:
        """The bearing relative displacement [m] past which a run has diverged (clearance 0: multiples of 1 um)."""
        return self.divergence_clearances * max(self.clearance_m, 1e-6)

    def _highest_excitation_hz(self) -> float:
        return highest_excitation_hz(self.param.values())

    def time_step(self) -> float:
        """The integration step [s]: the paper's rule unless dt_s is set."""
        return time_step_of(self.param.values())

    def values(self) -> dict:
        """Plain dict of every parameter value (for saving with results)."""
        return {k: v for k, v in self.param.values().items() if k != "name"}

    def to_json(self) -> str:
        """Every parameter as JSON (SI units), with the code version that wrote it: load with from_json."""
        import json

        from .version import __version__

        return json.dumps(dict(rotor_core=__version__, parameters=self.values()), indent=1)

    @classmethod
    def from_json(cls, text: str, models: bool = True) -> RotorParams:
        """Parameters saved by :meth:`to_json` (or a plain {name: value} object), checked like typed values:
        an unknown name, a value out of bounds or a model that cannot run raise ValueError naming it.
        ``models=False`` refuses a ``model`` other than "paper" before any file is looked at (a server taking
        uploads must not open paths a client names)."""
        import json

        if len(text) > MAX_PARAMS_TEXT:
            raise ValueError(
                f"parameters file: {len(text):,} characters, more than a parameters file has (at most "
                f"{MAX_PARAMS_TEXT:,})"
            )
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"parameters file: not JSON ({e.msg}, line {e.lineno})") from None
        except RecursionError:
            raise ValueError("parameters file: nested too deeply to be a parameters file") from None
        except ValueError as e:  # an integer of more than 4300 digits
            raise ValueError(f"parameters file: a value cannot be read ({str(e)[:80]})") from None
        values = data.get("parameters", data) if isinstance(data, dict) else None
        if not isinstance(values, dict):
            raise ValueError("parameters file: expected an object of parameter names and values")
        unknown = sorted(k for k in values if k not in cls.param or k == "name")
        if unknown:
            more = f" and {len(unknown) - 5} more" if len(unknown) > 5 else ""
            raise ValueError(f"parameters file: unknown parameters {[k[:60] for k in unknown[:5]]}{more}")
        if not models and values.get("model", "paper") != "paper":
            raise ValueError(
                f"parameters file: model {str(values['model'])[:60]!r}; only the paper's machine is taken here"
            )
        for k, v in values.items():  # JSON true/false is not a number (Python would take it as 1 or 0)
            if isinstance(v, bool) and not isinstance(cls.param[k], param.Boolean):
                raise ValueError(f"parameters file: {k} = {str(v).lower()} is not a number")
        try:
            p = cls(**values)
        except (ValueError, TypeError) as e:
            raise ValueError(f"parameters file: {e}") from None
        p.check()
        return p


def _allow_ring_model(name: str) -> None:
    """A registered ring law's name is a valid ``ring_model`` at once (rotor_core.elements.ring_laws)."""
    objects = RotorParams.param.ring_model.objects
    if name not in objects:
        objects.append(name)


# the parameters listen to the ring-law registry (imported here, after the class: the registry imports nothing of
# the parameters, so neither waits on the other)
from .elements.ring_laws import on_ring_law  # noqa: E402

on_ring_law(_allow_ring_model)


def highest_excitation_hz(v: dict) -> float:
    """The fastest excitation frequency [Hz] of parameter values v: f_vc at the top speed, f_rot with
    unbalance, f_base with base excitation."""
    top_speed = v["final_speed_rpm"] if v["angular_accel_rad_s2"] > 0 else v["speed_rpm"]
    if v["b_n"] is not None:
        b_n = v["b_n"]
    else:
        r, R = v["inner_race_radius_m"], v["outer_race_radius_m"]
        b_n = v["n_balls"] * r / (r + R)
    freqs = [b_n * top_speed / 60.0]
    if v["unbalance_kgm"] > 0:
        freqs.append(top_speed / 60.0)
    if v["base_amplitude_m"] > 0:
        freqs.append(v["base_frequency_hz"])
    return max(freqs)


def time_step_of(v: dict) -> float:
    """The integration step [s] of parameter values v (plain dict; cheap enough for 1e5 sweep cases): the
    paper's rule, 1/steps_per_period of the fastest excitation period capped at max_dt_s, unless dt_s is set."""
    if v["dt_s"] is not None:
        return v["dt_s"]
    f_max = highest_excitation_hz(v)
    if f_max <= 0:
        return v["max_dt_s"]
    return min(1.0 / (v["steps_per_period"] * f_max), v["max_dt_s"])


def assumptions(values: dict | RotorParams) -> dict:
    """The choices a result rests on that the paper does not fix: ring law, Rayleigh ratios, imperfection, B_N,
    divergence bound. Named in every result and figure."""
    v = values.values() if isinstance(values, RotorParams) else values
    if v.get("model", "paper") != "paper":
        from .model.resolve import model_assumptions

        return model_assumptions(v)
    return dict(
        ring_model=v["ring_model"],
        rayleigh_xi=[v["rayleigh_xi1"], v["rayleigh_xi2"]],
        imperfection_m=v.get("imperfection_m", 0.0),  # results saved before 0.3 had none
        b_n=v["b_n"],
        divergence_clearances=v.get("divergence_clearances"),
        ring_reference_hz=v["ring_reference_hz"],
        rotor_damping_frame=v.get("rotor_damping_frame", "inertial"),  # results saved before 0.7: the paper's
    )


def assumption_text(values: dict | RotorParams) -> str:
    """One line of :func:`assumptions`, e.g. "skew ring, Rayleigh 1%/1%, imperfection 10 nm, B_N 3.2"."""
    a = assumptions(values)
    if "rotor_model" in a:
        from .model.resolve import model_assumption_text

        return model_assumption_text(a)
    ring = a["ring_model"] + " ring"
    from .elements.ring_laws import ring_law

    if ring_law(a["ring_model"]).uses_reference_hz:
        ring += f" (f_ref {a['ring_reference_hz']:g} Hz)"
    xi = "/".join(f"{100 * x:g}%" for x in a["rayleigh_xi"])
    b_n = "geometric" if a["b_n"] is None else f"{a['b_n']:g}"
    frame = a.get("rotor_damping_frame", "inertial")
    return f"{ring}, Rayleigh {xi} ({frame} frame), imperfection {a['imperfection_m'] * 1e9:g} nm, B_N {b_n}"
