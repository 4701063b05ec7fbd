"""Wrong physics must fail the tests: apply each edit below to a copy of the repository, run the test suite
there, and report whether it failed (the edit was caught).

Run: python scripts/mutation_check.py [--only NAME,...] [--pytest-args "-x -q"]
Runs the unmutated suite first (exit 2 if it fails: then no edit can be judged), then prints one line per edit,
naming the first physics test that failed, and a last line "N of M caught"; exits 1 if any edit survives. Not
part of CI (it runs the suite once per edit); its duration is printed at the end.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name: (file, exact text, replacement) -- each a physically wrong model
MUTATIONS = {
    "a harmonic balance's foundation tone loaded with its phase turned the wrong way": (
        "rotor_core/frequency/harmonic_balance.py",
        "                turn = np.exp(1j * np.deg2rad(tone.phase_deg))  # u_b = a sin(n theta + phase)",
        "                turn = np.exp(-1j * np.deg2rad(tone.phase_deg))  # u_b = a sin(n theta + phase)",
    ),
    "a motion on top of a study's sine dropped by the case runner (the frequency response's)": (
        "rotor_core/studies/paper.py",
        '        if payload.get("motion"):  # a foundation motion on top of the case\'s sine (rotor_core.environment)',
        "        if False:  # a foundation motion on top of the case's sine (rotor_core.environment)",
    ),
    "a run-up in a moving foundation measured from fixed ground": (
        "rotor_core/simulate.py",
        "        moving = self.sim.base_motion is not None",
        "        moving = False",
    ),
    "a figure put into the page with a band alone (its other axis empty: BokehJS warns at each view)": (
        "app/displayed.py",
        "        spans = [r.data_source for r in glyphs if type(r.glyph).__name__ not in _ONE_AXIS]",
        "        spans = [r.data_source for r in glyphs]",
    ),
    "the Bode phase drawn as a lead instead of the lag behind the unbalance": (
        "rotor_core/studies/criticals.py",
        "        phase_x_deg=(-np.degrees(np.unwrap(np.angle(x)))).tolist(),",
        "        phase_x_deg=(np.degrees(np.unwrap(np.angle(x)))).tolist(),",
    ),
    "planar modes (anisotropic bearings' split criticals) left out of the critical speeds": (
        "rotor_core/frequency/unbalance_response.py",
        '        if c.get("whirl") in ("forward", "planar")',
        '        if c.get("whirl") == "forward"',
    ),
    "an A/B difference taken as A - B (simulate --compare and the page)": (
        "rotor_core/analysis/compare.py",
        "        d = float(vb) - float(va)",
        "        d = float(va) - float(vb)",
    ),
    "B built without A's --set values (--compare)": (
        "rotor_core/cli/any_study.py",
        "    b = copy.copy(args)",
        "    b = copy.copy(args)\n    b.set = []",
    ),
    "a pinned figure sharing B's source instead of a copy of A's data": (
        "rotor_core/report/compare.py",
        "models.GlyphRenderer(data_source=models.ColumnDataSource(data), glyph=glyph",
        "models.GlyphRenderer(data_source=r.data_source, glyph=glyph",
    ),
    "a study's shell command dropping a field at its spec default that is not the default": (
        "rotor_core/studies/snippet.py",
        '    return {k: v for k, v in spec.items() if k != "kind" and (k not in defaults or v != defaults[k])}',
        '    return {k: v for k, v in spec.items() if k != "kind" and k not in defaults}',
    ),
    "the ring designer's candidates without their loss factor (every design the model's own damping)": (
        "rotor_core/studies/ring_design.py",
        "replace(b.ring, stiffness_n_m=k, loss_factor=eta, ",
        "replace(b.ring, stiffness_n_m=k, ",
    ),
    "the page's Campbell diagram redrawn from the newest speeds alone (a tapped point another speed's mode)": (
        "app/kinds/campbell.py",
        "        self._draw(store, store.rows)",
        "        self._draw(store, e.rows)",
    ),
    "Campbell modes paired from speed to speed by frequency alone (no MAC of their shapes)": (
        "rotor_core/analysis/mode_tracking.py",
        "    if sa and sb and len(sa) == len(fa) and len(sb) == len(fb):",
        "    if False:",
    ),
    "a mode shape's quarter period drawn with the wrong sign (the report's whirl sense reversed)": (
        "rotor_core/report/figures.py",
        '        x_later=[-v for v in shape["x_im"]],\n        y_later=[-v for v in shape["y_im"]],',
        '        x_later=[v for v in shape["x_im"]],\n        y_later=[v for v in shape["y_im"]],',
    ),
    "the notebook API's sine along y whatever direction it names (the operating point's adapter)": (
        "rotor_core/api.py",
        "base_amplitude_m=t.amplitude_m, base_direction=t.direction)",
        'base_amplitude_m=t.amplitude_m, base_direction="y")',
    ),
    "a tone's phase taken in radians (the kernel's load rows of the foundation's tones)": (
        "rotor_core/simulate.py",
        "            ph = np.deg2rad(tone.phase_deg)",
        "            ph = tone.phase_deg",
    ),
    "a ball bearing's relative orbit by its semi-minor axis (the clearance check's p-p)": (
        "rotor_core/frequency/unbalance_response.py",
        "        bearing_semi_major_m=0.5 * (np.abs(rx + 1j * ry) + np.abs(rx - 1j * ry)),",
        "        bearing_semi_major_m=0.5 * np.abs(np.abs(rx + 1j * ry) - np.abs(rx - 1j * ry)),",
    ),
    "the clearance check against the radial clearance instead of the diametral": (
        "rotor_core/analysis/margins.py",
        "    limit = CLEARANCE_FRACTION * 2.0 * radial_clearance_m",
        "    limit = CLEARANCE_FRACTION * radial_clearance_m",
    ),
    "the slowest exponent without the relaxation pole (the oscillatory margin taken for what a perturbation shows)": (
        "rotor_core/frequency/continuation.py",
        "    if relaxation is not None and np.isfinite(rate):",
        "    if False and relaxation is not None and np.isfinite(rate):",
    ),
    "a model file's [operating] table read but not applied": (
        "rotor_core/model/resolve.py",
        "        **model.operating.knobs(),  # the file's own operating point, where it states one",
        "        **{},",
    ),
    "a node's motion relative to the foundation with the foundation added instead of subtracted": (
        "rotor_core/analysis/measures.py",
        "            rel = xy[:, k] - np.asarray(base_xy_m, float)[:, k]",
        "            rel = xy[:, k] + np.asarray(base_xy_m, float)[:, k]",
    ),
    "the peak excursion measured from zero instead of the static position": (
        "rotor_core/analysis/measures.py",
        "np.max(np.abs(rel - static[k]))",
        "np.max(np.abs(rel))",
    ),
    "a sine run's foundation displacement on the other axis": (
        "rotor_core/simulate.py",
        "        return base.displacement(t)[:, None] * base.axes[None, :]",
        "        return base.displacement(t)[:, None] * base.axes[None, ::-1]",
    ),
    "the numerical guard on absolute displacement (a shock's foundation travel taken for runaway numerics)": (
        "rotor_core/simulate.py",
        "base_motion.travel_m() if base_motion is not None else 0.0)",
        "0.0 * base_motion.travel_m() if base_motion is not None else 0.0)",
    ),
    "Newmark's beta 0.3 instead of average acceleration's 0.25 (amplitude decay and another period)": (
        "rotor_core/params.py",
        "newmark_beta = param.Number(0.25, bounds",
        "newmark_beta = param.Number(0.3, bounds",
    ),
    "a rigid-body mode told by its eigenvalue's size against the largest instead of by its strain": (
        "rotor_core/modal.py",
        "    rigid = strain < RIGID_STRAIN\n",
        "    rigid = np.abs(lam) < 1e-7 * float(np.max(np.abs(lam)))\n",
    ),
    "modes listed by frequency alone (overdamped roots' 0 Hz first)": (
        "rotor_core/modal.py",
        "    order = np.lexsort((zeta, freqs, group))",
        "    order = np.lexsort((zeta, freqs, group * (group != 2)))",
    ),
    "the rotor's damping on absolute velocity under a sampled base motion (its foundation gains left out)": (
        "rotor_core/simulate.py",
        "            gains = s.foundation_gains()",
        "            gains = [g for sp in s.supports for g in sp.base_gains()]",
    ),
    "the rotor's foundation-frame damping load on the wrong axis": (
        "rotor_core/elements/shaft.py",
        "            gain = alpha * M[:, axis::4].sum(axis=1)",
        "            gain = alpha * M[:, (1 - axis)::4].sum(axis=1)",
    ),
    "the linear base transfer without the rotor's foundation-frame damping": (
        "rotor_core/frequency/base_transfer.py",
        "    for dof, ax, ks, cs in system.foundation_gains():",
        "    for dof, ax, ks, cs in [g for sp in system.supports for g in sp.base_gains()]:",
    ),
    "a growth rate fitted from the steepest stretch (a start-up or a beat) instead of the exponential phase": (
        "rotor_core/analysis/growth.py",
        "    start = end - SPAN\n",
        "    start = int(np.argmax(slopes))\n",
    ),
    "a harmonic-balance curve continued without its secant point by point": (
        "rotor_core/studies/frc.py",
        "behind.points = [pt for pt in behind.points + part.points if pt.solution.converged][-2:]",
        "behind.points = [pt for pt in part.points if pt.solution.converged][-1:]",
    ),
    "the torus's Hill verdict kept where the orbit is periodic (the monodromy ignored)": (
        "rotor_core/frequency/continuation.py",
        '    if m["stable"] is None:\n        h = hill_converged',
        "    if True:\n        h = hill_converged",
    ),
    "a common period read off the frequencies instead of their ratios": (
        "rotor_core/frequency/shooting.py",
        "        q = Fraction(f / freqs[0]).limit_denominator(MAX_DENOMINATOR)\n"
        "        if abs(float(q) * freqs[0] - f) > RATIONAL_TOL * f:",
        "        q = Fraction(f / freqs[0]).limit_denominator(MAX_DENOMINATOR)\n"
        "        if abs(float(Fraction(f).limit_denominator(MAX_DENOMINATOR)) - f) > RATIONAL_TOL * f:",
    ),
    "monodromy's margin read off every multiplier (the ring's relaxation poles included)": (
        "rotor_core/frequency/shooting.py",
        "    osc = [i for i in order if not relaxing[i]] or list(order)",
        "    osc = list(order)",
    ),
    "monodromy's tangent about zero instead of its torus mean": (
        "rotor_core/frequency/shooting.py",
        "    return dg - red.D[0].real",
        "    return dg",
    ),
    "monodromy's steps taken in reverse order": (
        "rotor_core/frequency/shooting.py",
        "            phi += left @ (dGdt[k] @ (phi1[k] @ at))",
        "            phi += left @ (dGdt[len(dG) - 1 - k] @ (phi1[len(dG) - 1 - k] @ at))",
    ),
    "Lyapunov exponent counting the random directions' alignment": (
        "rotor_core/frequency/shooting.py",
        "    first = int(np.searchsorted(np.cumsum(span), align_s * (1 - 1e-9)))",
        "    first = 0",
    ),
    "a perturbed run's decay fitted past the runs' round-off floor": (
        "rotor_core/frequency/check.py",
        "    if len(floor):\n        stop = start + int(floor[0])",
        "    if False:\n        stop = start + int(floor[0])",
    ),
    "Hill's real form mapped back with the conjugate Q": (
        "rotor_core/frequency/stability.py",
        "return mu, (Z + 1j * Z[perm]) / math.sqrt(2.0), True",
        "return mu, (Z - 1j * Z[perm]) / math.sqrt(2.0), True",
    ),
    "sampled foundation motion without the support damper's term": (
        "rotor_core/kernel.py",
        "loads.table_k[q] * loads.table_x[j, ax] + loads.table_c[q] * loads.table_v[j, ax]",
        "loads.table_k[q] * loads.table_x[j, ax]",
    ),
    "random motion's lines at the two-sided amplitude": (
        "rotor_core/base_motion.py",
        "amp = np.sqrt(2.0 * table(f) * df)",
        "amp = np.sqrt(table(f) * df)",
    ),
    "banded solve drops L's outermost diagonal": (
        "rotor_core/kernel.py",
        "w[bw + i + 1 + k] -= band.lower[i, k] * yi",
        "w[bw + i + 1 + k] -= band.lower[i, k] * yi * (k < bw - 1)",
    ),
    "Hill couples k_p + k_q": (
        "rotor_core/frequency/stability.py",
        "diff = ks[:, None, :] - ks[None, :, :]",
        "diff = ks[:, None, :] + ks[None, :, :]",
    ),
    "Hill without the tangent's harmonics": (
        "rotor_core/frequency/stability.py",
        "default = {n: max(1, min(2, h // 4)) for n, h in zip(names, hb.lattice.orders)}",
        "default = {n: 0 for n, h in zip(names, hb.lattice.orders)}",
    ),
    "Hill keeps every copy's exponent": (
        "rotor_core/frequency/stability.py",
        "if (len(idx) >= r or not whole) and weight[0, i] < CENTRAL_WEIGHT:",
        "if len(idx) == len(mu):",
    ),
    "Hill keeps one exponent a mode": (
        "rotor_core/frequency/stability.py",
        "if (len(idx) >= r or not whole) and weight[0, i] < CENTRAL_WEIGHT:",
        "if len(idx) >= r:",
    ),
    "Hill by shifts without the coupling's Woodbury term (the diagonal's inverse alone)": (
        "rotor_core/frequency/stability.py",
        "return u - inv * ((Dm @ s).reshape(n_f, n_u) @ left.T).reshape(-1)",
        "return u",
    ),
    "Hill by shifts fills the partial spectrum to one exponent a mode with poorly centred ones": (
        "rotor_core/frequency/stability.py",
        "if (len(idx) >= r or not whole) and weight[0, i] < CENTRAL_WEIGHT:",
        "if len(idx) >= r and weight[0, i] < CENTRAL_WEIGHT:",
    ),
    "Hill ladder does not raise the orders": (
        "rotor_core/frequency/stability.py",
        "nxt = tuple(o + 1 for o in orders)",
        "nxt = orders",
    ),
    "Hill drops the left-out modes' residual flexibility": (
        "rotor_core/frequency/stability.py",
        "if residual_flexibility and drop.any():",
        "if False:",
    ),
    "AFT Jacobian sine rows flipped": (
        "rotor_core/frequency/harmonic_balance.py",
        "blocks[n_h:, :n_h] = -(Dp.imag + Dm.imag)[1:]",
        "blocks[n_h:, :n_h] = (Dp.imag + Dm.imag)[1:]",
    ),
    "gyroscopic matrix doubled": (
        "rotor_core/elements/shaft.py",
        "G += w * rhoIp * (np.outer(a_phi, a_psi) - np.outer(a_psi, a_phi))",
        "G += 2 * w * rhoIp * (np.outer(a_phi, a_psi) - np.outer(a_psi, a_phi))",
    ),
    "base c*y' dropped": (
        "rotor_core/assembly.py",
        "                out.append((dof, k * weight, c * weight * w))",
        "                out.append((dof, k * weight, 0.0 * c * weight * w))",
    ),
    "skew sign flipped": (
        "rotor_core/elements/rings.py",
        "return np.array([[k, -k * e], [k * e, k]])",
        "return np.array([[k, k * e], [-k * e, k]])",
    ),
    "cage ratio +3%": (
        "rotor_core/elements/ball_bearing.py",
        "return self.b_n / self.n_balls",
        "return 1.03 * self.b_n / self.n_balls",
    ),
    "rotary inertia dropped": (
        "rotor_core/elements/shaft.py",
        "+ rhoId * (np.outer(a_phi, a_phi) + np.outer(a_psi, a_psi))",
        "+ 0.0 * rhoId * (np.outer(a_phi, a_phi) + np.outer(a_psi, a_psi))",
    ),
    "bearing damping off": (
        "rotor_core/elements/ball_bearing.py",
        "Block(pair, damping=two_point(np.eye(2) * self.damping))",
        "Block(pair, damping=two_point(np.eye(2) * 0.0 * self.damping))",
    ),
    "ring loss factor halved": (
        "rotor_core/elements/ring_laws.py",
        "model, p.ring_stiffness, p.loss_factor,",
        "model, p.ring_stiffness, 0.5 * p.loss_factor,",
    ),
    "hysteretic ring loss factor halved": (
        "rotor_core/elements/ring_laws.py",
        "HystereticRing(p.ring_stiffness, p.loss_factor,",
        "HystereticRing(p.ring_stiffness, 0.5 * p.loss_factor,",
    ),
    "hysteretic ring dashpots doubled": (
        "rotor_core/elements/hysteretic_ring.py",
        "stiffness=two_point(np.eye(2) * k), damping=two_point(np.eye(2) * c)",
        "stiffness=two_point(np.eye(2) * k), damping=two_point(np.eye(2) * 2 * c)",
    ),
    "tapered shear stiffness at the mid-section": (
        "rotor_core/elements/shaft.py",
        "youngs_modulus * inertia, kappa_G * area",
        "youngs_modulus * inertia, kappa_G * mid.area_m2",
    ),
    "shaft layers left out": (
        "rotor_core/elements/shaft.py",
        "layers += [((o, i), (o, i), mat, None) for o, i, mat in sec.layers]",
        "layers += []",
    ),
    "disk gyroscopic sign flipped": (
        "rotor_core/elements/disk.py",
        "G[i + 2, i + 3] += self.polar_inertia_kgm2\n        G[i + 3, i + 2] -= self.polar_inertia_kgm2",
        "G[i + 2, i + 3] -= self.polar_inertia_kgm2\n        G[i + 3, i + 2] += self.polar_inertia_kgm2",
    ),
    "coupling's angular spring on translations": (
        "rotor_core/elements/coupling.py",
        "self._pair(self.lateral_stiffness_n_m, self.angular_stiffness_nm_rad)",
        "self._pair(self.lateral_stiffness_n_m + self.angular_stiffness_nm_rad, 0.0)",
    ),
    "bearing cross-coupling transposed": (
        "rotor_core/elements/linear_bearing.py",
        'K = np.array([[value("kxx"), value("kxy")], [value("kyx"), value("kyy")]])',
        'K = np.array([[value("kxx"), value("kyx")], [value("kxy"), value("kyy")]])',
    ),
    "speed table held constant beyond its ends": (
        "rotor_core/elements/linear_bearing.py",
        "return float(spline(clipped)) + (speed - clipped) * slope",
        "return float(spline(clipped))",
    ),
    "imperfection symmetric": (
        "rotor_core/simulate.py",
        'e[d.shaft_indices("x")] = 1.0 - 2.0 * (z - z[0]) / length',
        'e[d.shaft_indices("x")] = 1.0',
    ),
    "hysteretic ring static stiffness printed as k1": (
        "rotor_core/elements/hysteretic_ring.py",
        "return float(1.0 / np.sum(1.0 / self.chain.stiffness))",
        "return float(self.stiffness)",
    ),
    "rotating damping's circulatory term with the opposite sign (backward whirl fed instead of forward)": (
        "rotor_core/elements/rotating.py",
        "    return -rotating_damping @ generator",
        "    return rotating_damping @ generator",
    ),
    "rotating damping acting as stationary damping (no circulatory term)": (
        "rotor_core/elements/shaft.py",
        "            N = circulatory(C_r, rotation_generator(names))",
        "            N = None",
    ),
    "the time integrator without rotating damping's circulatory stiffness": (
        "rotor_core/kernel.py",
        "value = lin.stiffness[k, i] + omega * lin.circulatory[k, i] + a0",
        "value = lin.stiffness[k, i] + 0.0 * lin.circulatory[k, i] + a0",
    ),
    "the harmonic balance without rotating damping's circulatory stiffness": (
        "rotor_core/frequency/harmonic_balance.py",
        "            Kb = Kb + spin * self._circulatory_band",
        "            Kb = Kb + 0.0 * self._circulatory_band",
    ),
    "the bearing bound ends every run that passes it (a start-up transient called a divergence)": (
        "rotor_core/simulate.py",
        "            if status == Status.DIVERGED and self._goes_on_past_bound():",
        "            if False:",
    ),
    "every run let past the bearing bound (an unstable linearisation too)": (
        "rotor_core/simulate.py",
        '        if not b.linear["stable"]:\n            return False',
        "        if False:\n            return False",
    ),
    "a base rotation's gyroscopic load with the wrong sign": (
        "rotor_core/base_rotation.py",
        "        gyro[axis] = -spin_rad_s * (system.gyroscopic @ e)",
        "        gyro[axis] = spin_rad_s * (system.gyroscopic @ e)",
    ),
    "a base rotation without its angular acceleration's load (the Euler term)": (
        "rotor_core/base_rotation.py",
        "        inertia[axis] = -(system.mass @ e)",
        "        inertia[axis] = 0.0 * (system.mass @ e)",
    ),
    "a base rotation turning the shaft's tilt the wrong way against its sideways motion": (
        "rotor_core/base_rotation.py",
        '    lateral, tilt, sign = ("y", "phi", -1.0) if axis == "x" else ("x", "psi", 1.0)',
        '    lateral, tilt, sign = ("y", "phi", 1.0) if axis == "x" else ("x", "psi", 1.0)',
    ),
    "a rolling base's Coriolis term once instead of twice": (
        "rotor_core/base_rotation.py",
        "    C = system.damping + 2 * r * (M @ R) + r * G",
        "    C = system.damping + r * (M @ R) + r * G",
    ),
    "a rolling base's spin taken as inertial (its gyroscopic term r G left out)": (
        "rotor_core/base_rotation.py",
        "    C = system.damping + 2 * r * (M @ R) + r * G",
        "    C = system.damping + 2 * r * (M @ R)",
    ),
    "a base's rate record without its derivative (no Euler load)": (
        "rotor_core/base_rotation.py",
        "            cs.append(float(inertia[axis][j]))",
        "            cs.append(0.0)",
    ),
    "an amplification factor from the width at half the peak instead of 0.707 of it": (
        "rotor_core/analysis/margins.py",
        "    level = peak / math.sqrt(2.0)",
        "    level = peak / 2.0",
    ),
    "API 617's required margin below the band with the above-band constant": (
        "rotor_core/analysis/margins.py",
        "        return min(16.0, term)",
        "        return min(26.0, 10.0 + term)",
    ),
    "a mode's energy shares from the mass matrix instead of the stiffness": (
        "rotor_core/analysis/mode_shapes.py",
        "                K[np.ix_(idx, idx)] += b.stiffness",
        "                K[np.ix_(idx, idx)] += b.mass if b.mass is not None else 0.0",
    ),
    "a mode at its 1X critical taken for a root overdamped in the rotating frame": (
        "rotor_core/modal.py",
        "        osc & (-turning.real > 0.99 * np.abs(turning)) & (-lam.real > 0.5 * np.abs(lam))",
        "        osc & (-turning.real > 0.99 * np.abs(turning))",
    ),
    "a mode's growth judged against the largest eigenvalue alone (a slow growing mode called stable)": (
        "rotor_core/modal.py",
        "        floor = np.maximum(1e-9 * np.abs(lam), 1e-12 * scale)",
        "        floor = 1e-9 * scale",
    ),
}


#: test files that check no physics (the container's pins, the docs' wording): left out of every run, so an edit
#: is caught only by a physics test failing
NOT_PHYSICS = ("tests/test_container.py", "tests/test_docs.py")


def copy_repo(dest: str) -> None:
    ignore = shutil.ignore_patterns(".git", ".venv*", "__pycache__", ".pytest_cache", "*.egg-info", "out")
    shutil.copytree(ROOT, dest, ignore=ignore, dirs_exist_ok=True)


def apply(dest: str, file: str, old: str, new: str) -> None:
    path = os.path.join(dest, file)
    with open(path) as fh:
        text = fh.read()
    if text.count(old) != 1:
        raise SystemExit(f"mutation target not found exactly once in {file}: {old!r} (the code moved: update the list)")
    with open(path, "w") as fh:
        fh.write(text.replace(old, new))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", help="comma-separated subset of the edit names")
    ap.add_argument("--pytest-args", default="-x -q -p no:cacheprovider", help="arguments for each pytest run")
    args = ap.parse_args()
    names = [n.strip() for n in args.only.split(",")] if args.only else list(MUTATIONS)
    t_all = time.perf_counter()
    pytest_args = args.pytest_args.split() + [f"--ignore={f}" for f in NOT_PHYSICS]
    # the unmutated copy first: an edit counts as caught only when this passed (with library versions other than
    # the lock, every edit was "caught" by tests/test_container.py's version check alone)
    code, wall, failures = run_suite(None, pytest_args)
    if code not in (0, 5):
        print(f"baseline FAILS ({wall:.0f} s), so no edit can be judged: " + "; ".join(failures[:3]))
        return 2
    print(f"baseline passes ({wall:.0f} s)", flush=True)
    caught = 0
    for name in names:
        code, wall, failures = run_suite(MUTATIONS[name], pytest_args)
        failed = code not in (0, 5) and bool(failures)
        caught += failed
        first = failures[0] if failures else ("" if code in (0, 5) else f"pytest exit {code}, no test named")
        print(f"{'caught ' if failed else 'SURVIVED'} {name:28s} {wall:5.0f} s  {first[:110]}", flush=True)
    print(f"{caught} of {len(names)} caught ({time.perf_counter() - t_all:.0f} s)")
    return 0 if caught == len(names) else 1


def run_suite(mutation: tuple | None, pytest_args: list) -> tuple[int, float, list]:
    """pytest on a copy of the repository with ``mutation`` (file, old, new) applied (None: as it is): its exit
    code, wall time [s] and the FAILED lines (each names a test)."""
    with tempfile.TemporaryDirectory(prefix="mutant_") as d:
        copy_repo(d)
        if mutation:
            apply(d, *mutation)
        # the dashboard is the installed package rotor_dashboard (app/ under that name): the copy's app/ by that
        # name on the path ahead of the editable install, so an edit to app/ is the one tested (beside app/: the
        # dashboard finds assets/ from its own folder)
        os.symlink(os.path.join(d, "app"), os.path.join(d, "rotor_dashboard"))
        env = dict(os.environ, PYTHONPATH=d, NUMBA_CACHE_DIR=os.path.join(d, ".numba"))
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", *pytest_args], cwd=d, env=env, capture_output=True, text=True
        )
        wall = time.perf_counter() - t0
    return proc.returncode, wall, [ln for ln in proc.stdout.splitlines() if ln.startswith("FAILED")]


if __name__ == "__main__":
    sys.exit(main())
