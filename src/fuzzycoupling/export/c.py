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
    coupling_kind,
    coupling_params_c,
    coupling_step_c,
    header_defines_c,
    safety_c,
    safety_fields_c,
    safety_params_c,
    state_fields_c,
)
from fuzzycoupling.export.ctemplate import fill, template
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
from fuzzycoupling.files import write_text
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
            write_text(path, text)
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
    safety_fields = _field_names(safety_fields_c())
    source = "".join([
        f"/* {prefix}.c: see {prefix}.h for provenance and use. */\n",
        f'#include "{prefix}.h"\n#include <math.h>\n\n',
        coupling_params_c(prefix, coupling), "\n",
        safety_params_c(prefix, limits, safety_src),
        fuzzy_text,
        coupling_step_c(prefix, kind, mirror_only),
        "\n", _zero(prefix, "zero_coupling", fields), "\n",
        f"void {prefix}_init({prefix}_state *s)\n{{\n    {prefix}_zero_coupling(s);\n"
        + "".join(f"    s->{f} = 0;\n" for f in safety_fields) + "}\n\n",
        f"void {prefix}_reset({prefix}_state *s)\n{{\n    {prefix}_zero_coupling(s);\n"
        + "".join(f"    s->{f} = 0;\n" for f in reset_fields.split(", ")) + "}\n\n",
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
    """``NAME.h`` of a scenario export (``scenario.h``): provenance, constants, the
    state, the API."""
    return fill(template("scenario.h"), prefix, blocks={
        "coupling_fields": fields, "safety_fields": safety_fields_c()}, values={
        "prefix": prefix, "scenario": c_comment(repr(sc.name)),
        "provenance": "".join(f" * {c_comment(p.replace('NAME', prefix))}\n" for p in prov),
        "defines": header_defines_c(prefix, coupling) + _fault_defines(prefix)})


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


def export_fis(engine: Engine, *, prefix: str = "fc", source: str = "") -> CExport:
    """The C evaluator ``{prefix}_eval`` of ``engine`` (exact mode)."""
    prefix = c_ident(prefix)
    spec = engine.spec
    t = spec_tables(spec.fspec, spec.ispec)
    body = fis_system_c(engine, spec.fspec, spec.ispec, prefix, "sys", f"from {source}")
    err = engine.on_out_of_range == "error"
    policy = ("an input outside its range is an error: every output takes its default, "
              "status OUT_OF_RANGE" if err else
              "an input outside its range is clamped to it (status bit OUT_OF_RANGE set, "
              "outputs computed)")
    names_in = ", ".join(f"[{i}] {v.name} {list(v.range)}" for i, v in enumerate(engine.inputs))
    names_out = ", ".join(f"[{i}] {v.name} {list(v.range)} default {v.default_value!r}"
                          for i, v in enumerate(engine.outputs))
    libm = needs_libm(t)
    header = fill(template("fis.h"), prefix, values={
        "prefix": prefix, "name": c_comment(repr(engine.name)), "version": __version__,
        "source": c_comment(source), "type": c_comment(engine.type),
        "and_method": engine.and_method, "or_method": engine.or_method,
        "implication": engine.implication, "aggregation": engine.aggregation,
        "defuzzifier": engine.defuzzifier, "inputs": c_comment(names_in),
        "outputs": c_comment(names_out), "ops": str(operation_bound(t)),
        "policy": c_comment(policy), "cflags": CFLAGS,
        "link": " (link with -lm)" if libm else "",
        "n_in": str(t.n_in), "n_out": str(t.n_out)})
    src = fill(template("fis.c"), prefix, values={
        "prefix": prefix, "out_of_range_is_error": str(int(err)),
        "fuzzy": fis_common_c(prefix, input_kinds(t)) + body})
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
