"""``fuzzycoupling export c``: a scenario's coupling (with its safety layer) or a
MATLAB ``.fis`` system as a C99 header, source and README.

The scenario path goes through :func:`fuzzycoupling.sim.build_coupling` and
:func:`fuzzycoupling.sim.build_safety` (the objects the simulator and the servo
run), never through the scenario's own numbers; the fuzzy path through
``engine.spec``, the arrays the numba kernel evaluates.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from fuzzycoupling import __version__
from fuzzycoupling.coupling import Coupling, FuzzyCoupling, SafetyLimits
from fuzzycoupling.coupling.safety import Fault
from fuzzycoupling.export.coupling_c import (
    SAFETY_FIELDS,
    coupling_kind,
    coupling_params_c,
    coupling_step_c,
    header_defines_c,
    safety_c,
    safety_params_c,
    state_fields_c,
)
from fuzzycoupling.export.ctext import c_comment, c_ident
from fuzzycoupling.export.fis_c import (
    ExportError,
    fis_common_c,
    fis_system_c,
    input_kinds,
    needs_libm,
    operation_bound,
    spec_tables,
    stack_bytes,
)
from fuzzycoupling.fuzzy import Engine
from fuzzycoupling.sim import Scenario, build_coupling, build_safety

__all__ = ["CExport", "ExportError", "export_c", "export_fis", "export_scenario"]

CFLAGS = "-std=c99 -O2 -Wall -Wextra -Werror -pedantic -ffp-contract=off"


@dataclass(frozen=True)
class CExport:
    """Generated files: ``{prefix}.h``, ``{prefix}.c`` and ``README.md`` text."""

    prefix: str
    header: str
    source: str
    readme: str
    needs_libm: bool

    def write(self, out: str | Path) -> list[Path]:
        """Write the three files into directory ``out`` (created); returns their paths."""
        d = Path(out)
        d.mkdir(parents=True, exist_ok=True)
        paths = [d / f"{self.prefix}.h", d / f"{self.prefix}.c", d / "README.md"]
        for path, text in zip(paths, (self.header, self.source, self.readme), strict=True):
            path.write_text(text, encoding="utf-8")
        return paths


def _protocol(text: str | None) -> str:
    """The calibration protocol named in a generated scenario's first comment."""
    m = re.search(r"protocol v(\d+)", text or "")
    return f"calibration protocol v{m.group(1)}" if m else "no calibration protocol (hand-set)"


def _field_names(fields: str) -> list[str]:
    names: list[str] = []
    for line in fields.splitlines():
        m = re.match(r"\s*(?:unsigned|double|int|long)\s+([^;]+);", line)
        if m:
            names += [n.strip() for n in m.group(1).split(",")]
    return names


def _zero(prefix: str, name: str, fields: str) -> str:
    body = "\n".join(f"    s->{f} = 0;" for f in _field_names(fields))
    return f"static void {prefix}_{name}({prefix}_state *s)\n{{\n{body}\n}}\n"


def _guard(prefix: str) -> tuple[str, str]:
    g = f"{prefix.upper()}_H"
    top = (f"#ifndef {g}\n#define {g}\n\n#ifdef __cplusplus\nextern \"C\" {{\n#endif\n")
    return top, f"\n#ifdef __cplusplus\n}}\n#endif\n\n#endif /* {g} */\n"


def _fault_defines(prefix: str) -> str:
    P = prefix.upper()
    return "".join(f"#define {P}_FAULT_{f.name} {int(f)}u\n" for f in Fault
                   if f.name and int(f) and f.name != "DEVICE_LOST")


def export_scenario(scenario: Scenario, *, prefix: str = "fc",
                    default_safety: SafetyLimits | None = None,
                    scenario_toml: str | None = None) -> CExport:
    """The C coupling of ``scenario`` at its period, with its safety layer.

    Parameters
    ----------
    scenario
        Any scenario; its coupling is :func:`~fuzzycoupling.sim.build_coupling`'s.
    prefix
        C identifier prefix ``NAME`` of every exported symbol.
    default_safety
        Limits for a scenario without a ``[safety]`` table (the CLI passes the
        servo's ``SERVO_DEFAULT_SAFETY``); None: ``SafetyLimits()``.
    scenario_toml
        The scenario's text, for the provenance comment (calibration protocol).
    """
    prefix = c_ident(prefix)
    coupling = build_coupling(scenario)
    kind = coupling_kind(coupling)
    from_table = scenario.safety is not None
    limits = build_safety(scenario, default_safety or SafetyLimits())
    if limits is None:  # unreachable: a default is given
        raise ExportError("no safety limits")
    safety_src = ("the scenario's [safety] table" if from_table else
                  "no [safety] table in the scenario: the servo defaults "
                  "(runtime.config.SERVO_DEFAULT_SAFETY)")
    fuzzy_text, ops, libm, mirror_only = _fuzzy_part(prefix, coupling)
    fields = state_fields_c(kind)
    prov = _provenance(scenario, coupling, scenario_toml, safety_src, ops, libm)
    header = _scenario_header(prefix, scenario, coupling, fields, prov)
    reset_fields = ("fault_bits, fault_tick, stale, have_prev, prev_x, prev_tick, "
                    "velocity, ramp_started, ramp_start")
    source = "".join([
        f"/* {prefix}.c: see {prefix}.h for provenance and use. */\n",
        f'#include "{prefix}.h"\n#include <math.h>\n\n',
        coupling_params_c(prefix, coupling), "\n",
        safety_params_c(prefix, limits, safety_src),
        fuzzy_text,
        coupling_step_c(prefix, kind, mirror_only),
        "\n", _zero(prefix, "zero_coupling", fields), "\n",
        f"void {prefix}_init({prefix}_state *s)\n{{\n    {prefix}_zero_coupling(s);\n"
        + "".join(f"    s->{f} = 0;\n" for f in _field_names(SAFETY_FIELDS)) + "}\n\n",
        f"void {prefix}_reset({prefix}_state *s)\n{{\n    {prefix}_zero_coupling(s);\n"
        + "".join(f"    s->{f} = 0;\n" for f in reset_fields.split(", ")) + "}\n\n",
        f"int {prefix}_fault(const {prefix}_state *s) {{ return s->fault; }}\n",
        safety_c(prefix),
    ])
    readme = _readme(prefix, f"scenario `{scenario.name}` ({kind} coupling)", True)
    return CExport(prefix, header, source, readme, True)


def _provenance(sc: Scenario, coupling: Coupling, scenario_toml: str | None,
                safety_src: str, ops: str, libm: bool) -> list[str]:
    """The header's provenance lines: scenario, gains and their units, protocol,
    safety source, worst-case operation count, build line."""
    c = sc.coupling
    kind = coupling_kind(coupling)
    return [
        f"Scenario {sc.name!r}: {sc.description}",
        f"Coupling type {kind!r}: K = {c.K!r}, B = {c.B!r}, Ki = {c.Ki!r} (scenario units), "
        f"times the actuator gain g = {sc.device.actuator_gain!r}; output limits "
        f"+-{sc.device.torque_limit!r} N*m (device torque limit); T = {coupling.T!r} s.",
        f"Parameters: {_protocol(scenario_toml)}; generated by fuzzycoupling {__version__} "
        "from sim.build_coupling / sim.build_safety.",
        f"Safety layer: {safety_src}.",
        f"Worst case per NAME_step: {ops} for one fuzzy inference (one table per "
        "tick; plus about 40 flops of eq. 3-4); every loop is bounded by a named "
        "constant." if kind == "fuzzy" else
        "Worst case per NAME_step: no loops (about 30 flops).",
        "Build: cc " + CFLAGS + " -c NAME.c; link with -lm"
        + (" (exp/pow/sqrt of the fuzzy sets)" if libm else " (fabs, where not inlined)"),
    ]


def _scenario_header(prefix: str, sc: Scenario, coupling: Coupling, fields: str,
                     prov: list[str]) -> str:
    """``NAME.h`` of a scenario export: provenance, constants, the state, the API."""
    top, bottom = _guard(prefix)
    safety_fields = SAFETY_FIELDS.replace("NAME", prefix.upper())
    api = """
void NAME_init(NAME_state *s);      /* zero state, counters included */
void NAME_reset(NAME_state *s);     /* leave a fault: coupling and safety latch, ramp restarts */
double NAME_step(NAME_state *s, double x_r, double x_i);  /* f_i (N*m), eq. (3)/(4) */
int NAME_fault(const NAME_state *s); /* nonzero once the coupling latched */
double NAME_guarded_step(NAME_state *s, double x_r, double x_i, int fresh_sample);
void NAME_latch(NAME_state *s, unsigned BITS);  /* latch NAMEU_FAULT_* bits */
unsigned NAME_safety_fault(const NAME_state *s); /* latched NAMEU_FAULT_* bits */
void NAME_skip_ticks(NAME_state *s, long n);  /* n periods passed without a call (a stall) */
""".replace("NAMEU", prefix.upper()).replace("NAME", prefix).replace("BITS", "bits")
    intro = """ *
 * NAME_step(s, x_r, x_i) returns f_i (joint N*m): the simulator's coupling output for
 * the VE reference x_r and the measured (delayed) device angle x_i (rad), called every
 * T.  A NaN/inf input latches NAME_fault() and returns 0 until NAME_reset.
 * NAME_guarded_step adds the safety layer (watchdog, NaN guard, velocity limit, start
 * ramp, torque clamp) and returns the torque to send; a NaN/inf force sample or an
 * E-stop is latched by the caller with NAME_latch.  No heap, no global mutable state:
 * all of it is in NAME_state.
 */
""".replace("NAME", prefix)
    return "".join([
        f"/* {prefix}.h: the virtual coupling of scenario {c_comment(repr(sc.name))}, "
        "exported to C99.\n *\n",
        "".join(f" * {c_comment(p.replace('NAME', prefix))}\n" for p in prov), intro,
        top, "\n", header_defines_c(prefix, coupling), _fault_defines(prefix), "\n",
        f"typedef struct {prefix}_state {{\n{fields}{safety_fields}}} {prefix}_state;\n",
        api, bottom])


def _fuzzy_part(prefix: str, coupling: Coupling) -> tuple[str, str, bool, bool]:
    """C text of the fuzzy systems of a fuzzy coupling (else empty), the worst-case
    loop count, whether libm is needed, and whether only one table is exported."""
    if not isinstance(coupling, FuzzyCoupling):
        return "", "", False, False
    pos_f, pos_i, neg_f, neg_i = coupling.engine_arrays
    same = pos_f is neg_f and pos_i is neg_i
    systems = [(coupling.engine, pos_f, pos_i, "up", "Fig. 3 upper table: x_r > 0")]
    if not same:
        systems.append((coupling.negative_engine or coupling.engine, neg_f, neg_i, "lo",
                        "Fig. 3 lower table: x_r < 0"))
    tables = [spec_tables(f, i) for _, f, i, _, _ in systems]
    text = fis_common_c(prefix, set().union(*(input_kinds(t) for t in tables)))
    for engine, f, i, name, label in systems:
        text += fis_system_c(engine, f, i, prefix, name, label)
    ops = max(operation_bound(t) for t in tables)
    ops_text = f"{ops} loop iterations, {max(stack_bytes(t) for t in tables)} bytes of stack"
    libm = any(needs_libm(t) for t in tables)
    return text, ops_text, libm, same


_FIS_EVAL = r"""
int @P@_eval_status(const double *inputs, double *outputs)
{
    int i, o, status = 0;
    for (i = 0; i < @P@_sys_N_IN; ++i) {
        double x = inputs[i];
        if (!isfinite(x)) status |= @PU@_STATUS_NOT_FINITE;
        else if (x < @P@_sys_VAR[i][0] || x > @P@_sys_VAR[i][1]) status |= @PU@_STATUS_OUT_OF_RANGE;
    }
    if ((status & @PU@_STATUS_NOT_FINITE) || (@PU@_OUT_OF_RANGE_IS_ERROR && status)) {
        for (o = 0; o < @P@_sys_N_OUT; ++o) outputs[o] = @P@_sys_VAR[@P@_sys_N_IN + o][2];
        return status;
    }
    @P@_sys_infer(inputs, outputs);
    return status;
}

void @P@_eval(const double *inputs, double *outputs)
{
    (void)@P@_eval_status(inputs, outputs);
}
"""


def export_fis(engine: Engine, *, prefix: str = "fc", source: str = "") -> CExport:
    """The C evaluator ``{prefix}_eval`` of ``engine`` (exact mode)."""
    prefix = c_ident(prefix)
    spec = engine.spec
    t = spec_tables(spec.fspec, spec.ispec)
    body = fis_system_c(engine, spec.fspec, spec.ispec, prefix, "sys", f"from {source}")
    P = prefix.upper()
    err = engine.on_out_of_range == "error"
    policy = ("an input outside its range is an error: every output takes its default, "
              "status OUT_OF_RANGE" if err else
              "an input outside its range is clamped to it (status bit OUT_OF_RANGE set, "
              "outputs computed)")
    top, bottom = _guard(prefix)
    names_in = ", ".join(f"[{i}] {v.name} {list(v.range)}" for i, v in enumerate(engine.inputs))
    names_out = ", ".join(f"[{i}] {v.name} {list(v.range)} default {v.default_value!r}"
                          for i, v in enumerate(engine.outputs))
    libm = needs_libm(t)
    header = "".join([
        f"/* {prefix}.h: fuzzy system {c_comment(repr(engine.name))} exported to C99 "
        f"(fuzzycoupling {__version__}).\n",
        f" * Source: {c_comment(source)}\n",
        f" * {c_comment(engine.type)}, and = {engine.and_method}, or = {engine.or_method}, "
        f"implication = {engine.implication},\n * aggregation = {engine.aggregation}, "
        f"defuzzifier = {engine.defuzzifier} (exact, as the Python engine).\n",
        f" * Inputs: {c_comment(names_in)}\n * Outputs: {c_comment(names_out)}\n",
        f" * Worst case per evaluation: {operation_bound(t)} loop iterations.\n",
        " * Policy (the Python exact mode, without exceptions): a NaN/inf input gives every\n"
        " * output its declared default and status NOT_FINITE (Python raises); "
        f"{c_comment(policy)};\n * when no rule fires an output takes its declared "
        "default (as Python).\n",
        f" * Build: cc {CFLAGS} -c {prefix}.c" + (" (link with -lm)" if libm else "") + "\n */\n",
        top, "\n",
        f"#define {P}_N_INPUTS {t.n_in}\n#define {P}_N_OUTPUTS {t.n_out}\n",
        f"#define {P}_STATUS_NOT_FINITE 1   /* an input was NaN or inf */\n",
        f"#define {P}_STATUS_OUT_OF_RANGE 2 /* an input lay outside its range */\n\n",
        f"void {prefix}_eval(const double *inputs, double *outputs);\n",
        f"int {prefix}_eval_status(const double *inputs, double *outputs); "
        "/* 0 or STATUS bits */\n",
        bottom])
    src = "".join([
        f"/* {prefix}.c: see {prefix}.h. */\n", f'#include "{prefix}.h"\n#include <math.h>\n',
        f"\n#define {P}_OUT_OF_RANGE_IS_ERROR {int(err)}\n",
        fis_common_c(prefix, input_kinds(t)), body,
        _FIS_EVAL.replace("@PU@", P).replace("@P@", prefix)])
    readme = _readme(prefix, f"fuzzy system `{engine.name}` ({source})", False)
    return CExport(prefix, header, src, readme, libm)


def _readme(prefix: str, what: str, coupling: bool) -> str:
    call = (f"""```c
#include "{prefix}.h"
{prefix}_state s;
{prefix}_init(&s);
/* every servo tick, T seconds apart: */
double tau = {prefix}_guarded_step(&s, x_r, x_i, fresh);  /* joint torque, N*m */
/* or without the safety layer: double f_i = {prefix}_step(&s, x_r, x_i); */
if ({prefix}_safety_fault(&s)) {{ /* latched: zero torque until {prefix}_reset(&s) */ }}
```""" if coupling else f"""```c
#include "{prefix}.h"
double in[{prefix.upper()}_N_INPUTS] = {{ ... }}, out[{prefix.upper()}_N_OUTPUTS];
int status = {prefix}_eval_status(in, out);   /* or {prefix}_eval(in, out) */
```""")
    return f"""# {prefix}: {what}, exported by fuzzycoupling

Files: `{prefix}.h` (API, provenance, worst-case operation count), `{prefix}.c`.

Build (C99, no heap, no global mutable state; C++ callers include the header as is):

```sh
cc {CFLAGS} -c {prefix}.c && cc your_loop.c {prefix}.o -lm
```

Use:

{call}

The numbers in `{prefix}.c` are printed so that they parse to the same doubles as in
Python, and the code follows the Python kernels' operation order: compiled without
contraction (`-ffp-contract=off`, no `-ffast-math`) it returns the same results.
"""


def export_c(source: str | Path, out: str | Path, *, prefix: str = "fc",
             default_safety: SafetyLimits | None = None) -> list[Path]:
    """Export ``source`` (a scenario file or shipped name, or a ``.fis`` file) into
    directory ``out``; returns the written paths."""
    from fuzzycoupling.fuzzy.fis import read_fis
    from fuzzycoupling.sim import load_scenario
    from fuzzycoupling.sim.scenario import read_scenario_text

    if str(source).lower().endswith(".fis"):
        engine = read_fis(source)
        return export_fis(engine, prefix=prefix, source=Path(source).name).write(out)
    text, _ = read_scenario_text(source)
    sc = load_scenario(source)
    return export_scenario(sc, prefix=prefix, default_safety=default_safety,
                           scenario_toml=text).write(out)
