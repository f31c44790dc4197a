"""``table2.md`` and ``report.md``: the paper's Table 2 beside ours, and every
parameter with its source, the protocol and the commands that regenerate it all."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from fuzzycoupling.experiments.names import (
    COUPLING_NAMES,
    EXPERIMENT_NAMES,
    PLANT_NAMES,
    TABLE2_ROWS,
    experiment_label,
)
from fuzzycoupling.experiments.protocol import FIXED, PAPER_TABLE2, Calibration, experiment
from fuzzycoupling.sim import NOT_SETTLED

if TYPE_CHECKING:
    from fuzzycoupling.experiments.runs import ExperimentRun

__all__ = ["report_markdown", "table2_markdown"]

def _f(v: float | None, fmt: str = ".3f") -> str:
    return "–" if v is None or not math.isfinite(v) else format(v, fmt)


def _settle(v: float | None) -> str:
    return NOT_SETTLED if v is None or not math.isfinite(v) else f"{v:.2f} s"


def table2_markdown(runs: tuple[ExperimentRun, ...], doc: dict[str, Any]) -> str:
    """Table 2 of the paper and ours side by side (IAE in rad·s, ratio adaptive/constant),
    then overshoot and settling time of every run."""
    lines = [
        "# Table 2: IAE of the adaptive and the constant virtual coupling",
        "",
        f"IAE = ∫|x_r − x_i| dt over [{doc['iae_window_s'][0]:g}, "
        f"{doc['iae_window_s'][1]:g}) s, rad·s.  Paper: measured on the test bed; ours: "
        "the simulated test bed with the committed calibration.",
        "",
        "| Experiment | Paper adaptive | Paper constant | Paper ratio | Ours adaptive "
        "| Ours constant | Ours ratio | Ours status |",
        "|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in runs:
        k = r.experiment.key
        p = PAPER_TABLE2.get(k)
        pa = _f(p["adaptive"]) if p else "–"
        pc = _f(p["constant"]) if p else "–"
        pr = _f(p["adaptive"] / p["constant"]) if p else "–"
        lines.append(f"| {TABLE2_ROWS[k]} | {pa} | {pc} | {pr} | "
                     f"{_f(r.metrics['adaptive'].iae)} | {_f(r.metrics['constant'].iae)} | "
                     f"{_f(r.ratio)} | {doc[k]['status'].split(' (')[0]} |")
    lines += [
        "",
        "Step-response figures of every run (overshoot relative to the "
        f"{FIXED['environment.amplitude'].value} rad step; settling: last entry into the "
        "±2 % band):",
        "",
        "| Experiment | Coupling | IAE (rad·s) | Overshoot | Settling time | Rise time "
        "10-90 % |",
        "|---|---|---:|---:|---:|---:|",
    ]
    for r in runs:
        for c in ("adaptive", "constant"):
            m = r.metrics[c]
            lines.append(f"| {r.experiment.number} | {c} | {m.iae:.3f} | "
                         f"{100 * m.overshoot:.1f} % | {_settle(m.settling_time)} | "
                         f"{_f(m.rise_time, '.3f')} s |")
    return "\n".join(lines) + "\n"


def _targets_md(doc: dict[str, Any]) -> list[str]:
    out = []
    for name, t in doc["targets"].items():
        mark = "met" if t["met"] else "NOT met"
        detail = ", ".join(f"{k} = {v:.3f}" if isinstance(v, float) else f"{k} = {v}"
                           for k, v in t.items() if k not in ("met", "ratios", "note"))
        if "ratios" in t:
            detail = ", ".join(f"{k}: {v:.3f}" for k, v in t["ratios"].items())
        note = f" ({t['note']})" if "note" in t else ""
        out.append(f"- **{name}**: {mark} — {detail}{note}")
    return out


def _baselines_md(doc: dict[str, Any]) -> list[str]:
    """The baseline comparison: one table per experiment, the parameters' sources."""
    from fuzzycoupling.experiments.baselines import SOURCES

    L = ["## Beyond the paper: the baselines it cites", "",
         "Each baseline's parameters come from its own published design rule or from "
         "`tune`, never from the result (`fuzzycoupling.experiments.baselines`):", ""]
    L += [f"- **{COUPLING_NAMES[k]}**: {v}" for k, v in SOURCES.items()]
    for key, rows in doc.get("baselines", {}).items():
        L += ["", f"### {experiment_label(experiment(key))}", "",
              "| coupling | K | B | IAE (rad·s) | overshoot | settling (s) | peak force "
              "(N·m) | display energy (J) |", "|---|---|---|---|---|---|---|---|"]
        for k, r in rows.items():
            p = r["parameters"]
            L.append(f"| {COUPLING_NAMES[k]} | {p['K']:.4g} | {p['B']:.4g} | {_f(r['iae'])} | "
                     f"{_f(r['overshoot'], '.1%')} | {_settle(r['settling_time'])} | "
                     f"{_f(r['peak_force'], '.3g')} | {_f(r['display_energy_J'], '.3g')} |")
    L += ["", "K and B are in the scenario's units (coupling output per rad); the joint-"
          "side gains are × `actuator_gain`.  Peak force is the coupling's command, "
          "which the motor clips at 2.8 N·m; display energy is the net energy the "
          "display absorbed at the device port over the run (the passivity observer's, "
          "`fuzzycoupling.analysis.port_energy`; negative: the display gave energy).  "
          "The two passivity-based designs (spring-damper, Adams-Hannaford) hold their "
          "guarantee only without delay: the device's viscous damping (0.01 N·m·s/rad) "
          "is their whole budget, so they come out stiff and lightly damped, and a 0.1 "
          "s delay destabilizes them.  The coupling's own passivity observer (the "
          "PO/PC, at the coupling port) never sees negative energy on the step (the "
          "step's first sample puts more energy into the coupling than it returns), so "
          "PO/PC equals the adaptive coupling here."]
    return L


def _robustness_md(rob: dict[str, Any]) -> list[str]:
    fab = rob["fraction_adaptive_better"]
    L = ["", "## How robust is the claim", "",
         "`robustness.json`, `fig_robustness.png`: the IAE ratio adaptive / constant over "
         f"a {len(rob['grid']['error_scale_rad'])}² log grid of (error_scale, rate_scale) "
         "within the calibration's bounds, at the committed weight gain "
         f"{rob['weight_gain']:.4g}, for the committed plant and the second exact "
         "solution of the plant equations.", "",
         "| plant | experiment | adaptive better at | ratio range | points with both paper "
         "ratios within 0.10 |", "|---|---|---|---|---|"]
    for p, per in fab.items():
        for e, frac in per.items():
            lo, hi = rob["plants"][p]["ratio_range"][e]
            L.append(f"| {PLANT_NAMES[p]} | {EXPERIMENT_NAMES[e]} | {frac:.0%} | "
                     f"{lo:.3f} – {hi:.3f} | {rob['both_ratios_within_0.1'][p]} |")
    L += ["", "Without delay the adaptive coupling beats the constant one wherever its "
          "scalings lie in the bounds.  With the 0.1 s feedback delay it wins only on "
          "part of the grid (small error scales); elsewhere it is worse.  For a user "
          "choosing the scalings: calibrate them on the delayed case too, or keep the "
          "error scale small; the claim does not hold for arbitrary reasonable scalings."]
    return L


def _header_md(duration: float | None) -> list[str]:
    """Title, what was generated and, for a short run, the warning."""
    L = [
        "# Reproduction of *Fuzzy Virtual Coupling Design for High Performance Haptic "
        "Display*, Section 4",
        "",
        "Generated by `fuzzycoupling reproduce`.  Figures: `fig6.png`, `fig7.png`, "
        "`fig_exp3.png` (and `.svg`); numbers: `table2.json`, `table2.md`.",
        "",
    ]
    if duration is not None:
        L += [f"**Short run: duration {duration:g} s, not the protocol's window; the "
              "numbers below are not the reproduction.**", ""]
    return L


def _protocol_md(rec: dict[str, Any]) -> list[str]:
    """The calibration protocol, in four steps."""
    return [
        "",
        "## Calibration protocol (version {})".format(rec["protocol_version"]),
        "",
        "The paper leaves out the motor and amplifier constants, friction, Ki, the "
        "fuzzy breakpoints and scalings, and the IAE window.  They are chosen so that "
        "the comparison is a test, not a fit:",
        "",
        "1. **Plant: two unknowns from the two constant-coupling rows only** "
        "(1.213 and 1.308 rad·s), never from the adaptive rows.  The unknowns are the "
        "*actuator gain* (joint N·m per unit of coupling output: the paper's K = 3.5 is "
        "a controller number whose unit it never states, and this gain sets every "
        "loop gain) and the *Coulomb friction* of the 1:80 gearmotor (the dominant, "
        "velocity-independent loss of such a drive; it is what separates the low-gain "
        "experiment 2 from experiment 1, so the two rows condition the two unknowns "
        "well).  Viscous friction, operator radius, torque limit and the IAE window "
        "are fixed by the plausibility arguments in the table below.  The two "
        "equations are solved by bounded `scipy.optimize.least_squares` from a fixed "
        "grid start (deterministic).",
        "2. **Ki by rule: Ki = 0 (PD).**  The paper states only K and B as the "
        "coupling's parameters in both experiments.  The Ziegler–Nichols reading "
        "(classic ZN has Td = Ti/4, so B = K·Td and Ki = K/Ti = K²/(4B)) is a "
        "derivation, not a fit, and was evaluated on the identified plant (below).",
        "3. **Fuzzy scalings by the IAE principle, on experiment 1 only.**  "
        "`error_scale`, `rate_scale` and `weight_gain` minimise experiment 1's adaptive "
        "IAE (not the distance to 0.918) by seeded `scipy.optimize.differential_evolution` "
        "within physical bounds; `dead_zone` = 0.1 by rule (the engine default of "
        "Fig. 4).  Fuzzy breakpoints: `fuzzycoupling.fuzzy.paper` (Ruspini partitions "
        "on [-1, 1], documented there).",
        "4. Experiment 2's adaptive IAE is then a **prediction**; experiment 3 (no "
        "paper row) an extrapolation.  Nothing is nudged toward the paper's adaptive "
        "numbers.",
        "",
    ]


def _subsection(title: str, bullets: list[str]) -> list[str]:
    """A ``###`` section of the protocol's record: its title and one bullet per item."""
    return [f"### {title}", "", *(f"- {b}" for b in bullets), ""]


def _plant_md(plant: dict[str, Any]) -> list[str]:
    """The identified plant and why it is plausible."""
    pl = plant["plausibility"]
    sol = plant["solution"]
    return _subsection("Plant identification", [
        f"method: {plant['method']}; start {plant['start']}; bounds {plant['bounds']}",
        f"solution: actuator gain **{sol['actuator_gain']:.5g} N·m per unit**, Coulomb "
        f"friction **{sol['coulomb_friction']:.5g} N·m** (joint side); achieved constant "
        f"IAE {plant['achieved']['no_delay']:.6f} / "
        f"{plant['achieved']['feedback_delay_0.1s']:.6f} rad·s ({plant['nfev']} "
        "evaluations)",
        f"plausibility: behind 80 × {FIXED['device.torque_constant'].value} N·m/A the "
        f"gain is a {pl['implied_amplifier_gain_A_per_V']:.3f} A/V current amplifier "
        f"(a ±10 V DAC then commands up to {pl['torque_at_10V_N_m']:.2f} N·m, about the "
        f"{pl['torque_limit_N_m']:g} N·m torque limit); the friction is "
        f"{pl['friction_at_motor_mN_m']:.3f} mN·m at the motor shaft, i.e. a no-load "
        f"current of {pl['implied_no_load_current_mA']:.0f} mA, the order a 25 mm "
        f"graphite-brush motor with a gearhead draws; "
        f"{100 * pl['friction_over_torque_limit']:.1f} % of the torque limit.  Both are "
        "physically plausible.  Consequence: in experiment 2 (K·gain = "
        f"{0.5 * sol['actuator_gain']:.3f} N·m/rad) the constant coupling has a stiction "
        f"band of ±{pl['exp2_stiction_band_rad']:.2f} rad, so where the link comes to "
        "rest matters to the IAE.",
    ])


def _ki_md(ki: dict[str, Any]) -> list[str]:
    """The Ki rule and the Ziegler–Nichols reading."""
    bullets = [f"rule: {ki['rule']}; value Ki = {ki['value']:g}"]
    for key, z in ki["ziegler_nichols"].items():
        extra = ""
        if "routh_stable" in z:
            extra = (f"; Routh on the linearised loop: "
                     f"{'stable' if z['routh_stable'] else 'UNSTABLE'} (needs actuator "
                     f"gain > {z['routh_min_actuator_gain']:.2f} N·m per unit)")
        bullets.append(f"ZN reading, {key}: Ki = K²/(4B) = {z['Ki_zn']:.3f}, Ti = "
                       f"{z['Ti_zn_s']:.3f} s{extra}; constant IAE with it: "
                       f"{_f(z['constant_iae_with_zn_ki'])} rad·s")
    bullets.append(f"verdict: {ki['verdict']}")
    return _subsection("Integral gain", bullets)


def _fuzzy_md(fz: dict[str, Any]) -> list[str]:
    """The tuned fuzzy scalings and how they were found."""
    s = fz["solution"]
    de = fz["differential_evolution"]
    return _subsection("Fuzzy scalings", [
        f"objective: {fz['objective']}; optimiser: {fz['optimiser']}",
        f"settings: {fz['settings']}",
        f"bounds: {fz['bounds']} (error_scale: a tenth of the wall step to twice it; "
        "rate_scale: 1/25 to 4 times the ~12 rad/s the torque limit can reach over the "
        "stroke; weight_gain in [0, 1] keeps δ in [0, 2])",
        f"solution: error_scale **{s['error_scale']:.5g} rad**, rate_scale "
        f"**{s['rate_scale']:.5g} rad/s**, weight_gain **{s['weight_gain']:.5g}**; "
        f"objective {fz['objective_value']:.6f} rad·s (differential evolution: "
        f"{de['objective_value']:.6f} after {de['nit']} generations, {de['message']}; "
        f"then {fz['polish']['method']}, {fz['polish']['nfev']} runs)",
        f"at a bound: {', '.join(fz['at_bound']) or 'none'}",
    ])


def _caveats_md(pl: dict[str, Any]) -> list[str]:
    """What the reproduction does not show."""
    return [
        "## Caveats",
        "",
        "- The experiment 1 ratio target is not met, and not forced: minimising "
        "experiment 1's adaptive IAE drives `weight_gain` to its bound (δ up to 2) and "
        "`error_scale` close to its lower bound, a far more aggressive set-point "
        "weighting than the paper's (unknown) tuning, so our adaptive coupling beats "
        "the paper's adaptive row by far.  Either the paper's fuzzy coupling was not "
        "IAE-optimal in this sense, or its plant differs from ours in ways two rows "
        "cannot identify.",
        "- The IAE is rough in the fuzzy scalings (Coulomb friction: where the link comes "
        "to rest jumps with the parameters).  Differential evolution ends at its "
        "iteration limit; the polished point is a local minimum (checked by the test "
        "suite) but not provably global.",
        "- The plant equations have more than one solution close together: from the "
        "placeholder start (1.0, 0.02) `least_squares` stops at a non-solution "
        "(0.466, 0.0154; residuals −11 % / +5 %), and an exploratory multi-start found "
        "(0.267, 0.0785) as another exact solution.  The grid-start rule selects one "
        "deterministically.  The experiment 2 prediction depends on which one: an "
        "exploratory, shorter search at (0.267, 0.0785) predicted a ratio of 0.94.",
        "- The constant couplings never settle into the ±2 % band: Coulomb friction "
        "stops them outside it (experiment 1 about 3 % short; experiment 2 inside a "
        f"±{pl['exp2_stiction_band_rad']:.2f} rad stiction band), hence "
        f"'{NOT_SETTLED}'.",
        "",
    ]


def _parameters_md(runs: tuple[ExperimentRun, ...], cal: Calibration) -> list[str]:
    """Every parameter, its value, unit and source."""
    L = [
        "## Every parameter",
        "",
        "| Parameter | Value | Unit | Source | Reason |",
        "|---|---|---|---|---|",
    ]
    for k, p in FIXED.items():
        L.append(f"| `{k}` | {p.value} | {p.unit} | {p.source} | {p.reason} |")
    for r in runs:
        e = r.experiment
        src = "paper" if e.paper is not None else "choice"
        why = ("Section 4.2" if e.paper is not None else
               "same size and gains as experiment 2 so the two differ only in where the "
               "delay sits")
        L.append(f"| experiment {e.number}: K, B | {e.K:g}, {e.B:g} | per unit | {src} | "
                 f"{why} |")
        L.append(f"| experiment {e.number}: feedback, computational delay | "
                 f"{e.feedback_delay:g}, {e.computation_delay:g} | s | {src} | {why} |")
    L += [
        f"| `device.actuator_gain` | {cal.actuator_gain:.6g} | N·m per unit | calibration "
        "| identified from the constant rows |",
        f"| `device.coulomb_friction` | {cal.coulomb_friction:.6g} | N·m | calibration | "
        "identified from the constant rows |",
        f"| `coupling.Ki` | {cal.Ki:g} | N·m/(rad·s) per unit | rule | PD: the paper "
        "states only K and B |",
        f"| `coupling.error_scale` | {cal.error_scale:.6g} | rad | calibration | "
        "experiment 1 adaptive IAE |",
        f"| `coupling.rate_scale` | {cal.rate_scale:.6g} | rad/s | calibration | "
        "experiment 1 adaptive IAE |",
        f"| `coupling.weight_gain` | {cal.weight_gain:.6g} | - | calibration | "
        "experiment 1 adaptive IAE |",
        "| `device.amplifier_gain` | 1.0 | A/V | unused | the simulator uses "
        "`actuator_gain`; the implied amplifier gain is given above |",
        "| fuzzy breakpoints | see `fuzzycoupling.fuzzy.paper` | - | assumption | "
        "Ruspini partitions on [-1, 1], nine evenly spaced output triangles |",
        "",
    ]
    return L


def _window_and_regenerate_md(rec: dict[str, Any], window: list[float]) -> list[str]:
    """The IAE window and the commands that regenerate everything."""
    return [
        "## IAE window",
        "",
        f"IAE = Σ |x_r(t_k) − x_i(t_k)| T over the samples t_k in [{window[0]:g}, "
        f"{window[1]:g}) s (left Riemann sum at the 1 kHz servo rate, "
        "`fuzzycoupling.sim.iae`), with x_i the true joint angle and the wall step at "
        "t = 0.  The paper does not state its window; 5 s is fixed by plausibility "
        "(both constant responses are at rest by then), not calibrated.",
        "",
        "## Regenerate",
        "",
        "```bash",
        "fuzzycoupling reproduce --out DIR          # this report, figures, tables",
        "fuzzycoupling calibrate --out DIR          # re-run the protocol: "
        "calibration.json + reproduce_exp*.toml",
        "fuzzycoupling run reproduce_exp1_adaptive --out DIR   # any single run "
        "(scenarios list)",
        "```",
        "",
        "The committed calibration is `fuzzycoupling/experiments/calibration.json` "
        f"(protocol v{rec['protocol_version']}, {rec['date']}, code "
        f"{rec['code_version']}); the shipped scenarios `reproduce_exp{{1,2,3}}_"
        "{adaptive,constant}` are generated from it.",
    ]


def report_markdown(runs: tuple[ExperimentRun, ...], doc: dict[str, Any],
                    cal: Calibration, *, duration: float | None = None,
                    robustness: dict[str, Any] | None = None) -> str:
    """The full report: the result, then the protocol, every parameter and how to
    regenerate it."""
    rec = cal.record
    L = _header_md(duration)
    L += ["## Result", ""]
    L += table2_markdown(runs, doc).splitlines()[4:]
    L += ["", "## Targets", "", *_targets_md(doc)]
    if "baselines" in doc:
        L += ["", *_baselines_md(doc)]
    if robustness is not None:
        L += _robustness_md(robustness)
    L += [*_protocol_md(rec), *_plant_md(rec["plant"]), *_ki_md(rec["ki"]),
          *_fuzzy_md(rec["fuzzy"]), *_caveats_md(rec["plant"]["plausibility"]),
          *_parameters_md(runs, cal), *_window_and_regenerate_md(rec, doc["iae_window_s"])]
    return "\n".join(L) + "\n"
