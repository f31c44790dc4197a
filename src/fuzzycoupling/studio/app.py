"""The studio's Dash page: layout and callbacks over :mod:`.model` and :mod:`.figures`.

Data flow: the picker or an upload sets the fields and the ``base`` store (the loaded
scenario's TOML); any field change re-runs :func:`.model.parse_values` and
:func:`.model.run_pair` and redraws; the validated scenario goes to the ``current``
store (TOML), from which the stability panel, the downloads and the CLI command are
derived.  Fields show 4 significant digits (:func:`.model.field_text`); one that still
shows the loaded value keeps its full precision.  Bad values write every field's
message to ``#error`` at once, mark each bad field's box (class ``invalid``) with its
own message under it, and leave every figure as it was (``no_update``); a bad file
writes the schema's message.
"""

from __future__ import annotations

import base64
import binascii
from functools import lru_cache
from pathlib import Path
from typing import Any

import dash
from dash import Input, Output, State, dcc, html

from fuzzycoupling.files import decode_utf8, max_input_bytes, parse_toml
from fuzzycoupling.sim import (
    METRIC_LABELS,
    METRIC_UNITS,
    SUMMARY_METRICS,
    Scenario,
    ScenarioError,
    dumps_scenario,
    metric_text,
    parse_scenario,
    parse_scenario_text,
    scenario_names,
)
from fuzzycoupling.studio import export, figures
from fuzzycoupling.studio import model as m

__all__ = ["create_app"]

_ASSETS = str(Path(__file__).with_name("assets"))
_KEYS = [p.key for p in m.PARAMETERS]
_FIELD_INPUTS = [Input(f"param-{k}", "value") for k in _KEYS]
_METRIC_LABELS = {k: f"{METRIC_LABELS[k]} ({METRIC_UNITS[k]})" for k in SUMMARY_METRICS}
_FIELD_MARKS = [o for k in _KEYS for o in (Output(f"param-box-{k}", "className"),
                                            Output(f"param-error-{k}", "children"))]
_JOINT_OUTPUTS = [Output(f"joint-{k}", "children") for k in m.JOINT_UNITS]
_BAD = (ScenarioError, ValueError, TypeError)


@lru_cache(maxsize=32)
def _scenario(text: str) -> Scenario:
    """A scenario from TOML text (cached: the stores hold text)."""
    data = parse_toml(text, "scenario", ScenarioError)
    return parse_scenario(data, name=str(data.get("name", "scenario")))


def _fmt(key: str, v: float) -> str:
    """As ``fuzzycoupling run`` prints it (``not settled`` for a settling time that
    does not exist)."""
    return metric_text(key, v)


def _error_view(errors: dict[str, str]) -> list[Any]:
    """The ``#error`` list (every message at once) and, per field, its box's class
    (``invalid`` marks a bad one) and its own message: the outputs of
    :data:`_FIELD_MARKS`."""
    box: Any = html.Ul([html.Li(e) for e in errors.values()]) if errors else ""
    marks: list[Any] = []
    for k in _KEYS:
        marks += ["param invalid" if k in errors else "param", errors.get(k, "")]
    return [box, *marks]


def _field(p: m.EditableParameter, value: float) -> html.Div:
    children: list[Any] = [
        html.Label(p.label, htmlFor=f"param-{p.key}", className="param-label"),
        dcc.Input(id=f"param-{p.key}", type="text", debounce=True,
                  value=m.field_text(value), className="param-input", autoComplete="off"),
        html.Div(id=f"param-error-{p.key}", className="field-error"),
    ]
    if p.key in m.JOINT_UNITS:
        children.append(html.Div(id=f"joint-{p.key}", className="joint"))
    if p.slider is not None:
        lo, hi = p.slider
        children.append(dcc.Slider(id=f"slider-{p.key}", min=lo, max=hi, step=(hi - lo) / 200,
                                   value=min(max(value, lo), hi), marks=None,
                                   allow_direct_input=False, updatemode="mouseup",
                                   className="param-slider"))
    return html.Div(children, id=f"param-box-{p.key}", className="param")


def _parameters_panel(s: Scenario) -> html.Div:
    values = m.scenario_values(s)
    groups = (("coupling", "Coupling (eq. 3-4)"), ("delay", "Delays"), ("device", "Device"))
    out: list[Any] = []
    for section, title in groups:
        out.append(html.H3(title))
        out += [_field(p, values[p.key]) for p in m.PARAMETERS if p.section == section]
    return html.Div(out, className="panel params")


def _metrics_table(run: m.StudioRun) -> html.Table:
    head = html.Tr([html.Th("metric"), html.Th("adaptive (fuzzy)"), html.Th("constant (PID)")])
    rows = [head]
    for key in SUMMARY_METRICS:
        a = float(getattr(run.adaptive_metrics, key))
        c = float(getattr(run.constant_metrics, key))
        rows.append(html.Tr([
            html.Td(_METRIC_LABELS[key]),
            html.Td(_fmt(key, a), id=f"metric-{key}-adaptive", title=repr(a),
                    className="num"),
            html.Td(_fmt(key, c), id=f"metric-{key}-constant", title=repr(c),
                    className="num"),
        ]))
    return html.Table(rows, className="metrics")


def _header(name: str | None, label: str) -> html.Div:
    return html.Div([
        html.H1("fuzzycoupling tuning studio"),
        html.Div([
            html.Label("scenario", htmlFor="scenario-picker"),
            dcc.Dropdown(id="scenario-picker", options=scenario_names(), value=name,
                         placeholder=label, clearable=False, className="picker"),
            dcc.Upload(html.Button("Upload TOML…", id="upload-button"), id="upload",
                       accept=".toml", multiple=False),
        ], className="toolbar"),
    ], className="header")


def _export_panel() -> html.Div:
    buttons = [html.Button("Scenario TOML (adaptive)", id="export-toml"),
               html.Button("Scenario TOML (constant)", id="export-toml-constant"),
               html.Button("Fuzzy system .fis", id="export-fis")]
    if export.c_available():
        buttons.append(html.Button("C (zip)", id="export-c"))
    return html.Div([
        html.H3("Export"), html.Div(buttons, className="buttons"),
        dcc.Download(id="download"),
        html.Div([html.Span("Equivalent CLI command "),
                  dcc.Clipboard(target_id="cli-command", title="copy", className="copy")]),
        html.Pre(id="cli-command", className="cli"),
    ], className="panel export")


def _layout(s: Scenario, name: str | None) -> html.Div:
    text = dumps_scenario(s)
    main = html.Div([
        html.Div(id="error", role="alert", className="error"),
        html.Div([html.H3("Step response"), dcc.Graph(id="step-graph",
                                                      config={"displaylogo": False}),
                  html.Div(id="metrics")], className="panel"),
        html.Div([
            html.Div([html.H3("Fuzzy surface f(Δx/error_scale, Δẋ/rate_scale)"),
                      dcc.Graph(id="surface-graph", config={"displaylogo": False}),
                      html.Div("Hover over the surface to see which rules fire.",
                               id="fired-rules", className="rules")],
                     className="panel half"),
            html.Div([html.H3("Stability"), html.Div(id="stability"),
                      html.Button("Compute z-width map", id="zwidth-button"),
                      dcc.Graph(id="zwidth-graph", config={"displaylogo": False},
                                figure=figures.zwidth_figure(None, s.coupling.K,
                                                             s.coupling.B))],
                     className="panel half"),
        ], className="row"),
        _export_panel(),
    ], className="main")
    return html.Div([
        _header(name, f"file: {s.name}"),
        html.Div([_parameters_panel(s), main], className="body"),
        dcc.Store(id="base", data=text), dcc.Store(id="current", data=text),
        dcc.Store(id="surface-key"), dcc.Store(id="trajectory"),
    ])


def create_app(source: str | Path = "reproduce_exp1_adaptive") -> dash.Dash:
    """The studio for scenario ``source`` (a shipped name or a TOML path).

    Raises
    ------
    ScenarioError
        If ``source`` is not a valid scenario.
    """
    from fuzzycoupling.sim import load_scenario

    s = load_scenario(source)
    app = dash.Dash(__name__, title="fuzzycoupling studio", serve_locally=True,
                    assets_folder=_ASSETS, update_title=None)
    name = str(source) if str(source) in scenario_names() else None
    app.layout = _layout(s, name)
    _register(app)
    return app


def _register(app: dash.Dash) -> None:
    _register_scenario(app)
    _register_update(app)
    _register_panels(app)
    export.register(app, _scenario)
    for p in m.PARAMETERS:
        if p.slider is not None:
            # Dash leaves clientside_callback unannotated: a stub gap
            app.clientside_callback(  # type: ignore[no-untyped-call]
                """function(text, slider) {
                    const t = dash_clientside.callback_context.triggered;
                    const nu = dash_clientside.no_update;
                    if (t.length && t[0].prop_id.startsWith('slider-')) {
                        return [String(Number(slider.toPrecision(4))), nu];
                    }
                    const v = Number(text);
                    return [nu, Number.isFinite(v) ? v : nu];
                }""",
                Output(f"param-{p.key}", "value", allow_duplicate=True),
                Output(f"slider-{p.key}", "value"),
                Input(f"param-{p.key}", "value"), Input(f"slider-{p.key}", "value"),
                prevent_initial_call=True)


def _upload_text(contents: str, filename: str | None) -> str:
    """An uploaded file's text, within the input-file size cap
    (:func:`fuzzycoupling.files.max_input_bytes`), as UTF-8."""
    name = filename or "upload"
    try:
        raw = base64.b64decode(contents.split(",", 1)[1], validate=True)
    except (IndexError, binascii.Error):
        raise ScenarioError(f"{name}: not a file upload (bad data URL)") from None
    cap = max_input_bytes()
    if len(raw) > cap:
        raise ScenarioError(f"upload {name!r} is larger than the {cap}-byte limit for input "
                            "files (set FUZZYCOUPLING_MAX_INPUT_BYTES to raise it)")
    return decode_utf8(raw, name, ScenarioError, what="upload")


def _register_scenario(app: dash.Dash) -> None:
    @app.callback(
        *[Output(f"param-{k}", "value", allow_duplicate=True) for k in _KEYS],
        Output("base", "data"), Output("error", "children", allow_duplicate=True),
        Input("scenario-picker", "value"), Input("upload", "contents"),
        State("upload", "filename"), prevent_initial_call=True)
    def load(name: str | None, contents: str | None, filename: str | None) -> list[Any]:
        keep = [dash.no_update] * (len(_KEYS) + 1)
        try:
            if dash.ctx.triggered_id == "upload" and contents:
                text = _upload_text(contents, filename)
                s = parse_scenario_text(text, source=str(filename or "upload"),
                                        name=Path(filename or "upload").stem)
            elif name is not None:
                from fuzzycoupling.sim import load_scenario

                s = load_scenario(name)
            else:
                return [*keep, dash.no_update]
        except ScenarioError as exc:
            return [*keep, str(exc)]
        values = m.scenario_values(s)
        return [*(m.field_text(values[k]) for k in _KEYS), dumps_scenario(s), ""]


def _register_update(app: dash.Dash) -> None:
    @app.callback(
        Output("step-graph", "figure"), Output("metrics", "children"),
        Output("current", "data"), Output("trajectory", "data"),
        Output("error", "children"), *_FIELD_MARKS, *_JOINT_OUTPUTS, *_FIELD_INPUTS,
        Input("base", "data"))
    def update(*args: Any) -> list[Any]:
        *texts, base = args
        values = dict(zip(_KEYS, texts, strict=True))
        try:
            s = m.parse_values(_scenario(base), values)
            run = m.run_pair(s)
        except _BAD as exc:
            errors = m.field_errors(_scenario(base), values) or {"": str(exc)}
            return [dash.no_update] * 4 + _error_view(errors) + \
                [dash.no_update] * len(_JOINT_OUTPUTS)
        joint = m.joint_gains(s)
        return [figures.step_figure(run), _metrics_table(run), dumps_scenario(run.adaptive),
                figures.trajectory_data(run), *_error_view({}),
                *(f"at the joint: g·{k} = {joint[k]:.4g} {u}"
                  for k, u in m.JOINT_UNITS.items())]

    # after the step plot: the surface follows the stored trajectory, and only a new
    # dead zone or rule table sends the heat map again
    @app.callback(
        Output("surface-graph", "figure"), Output("surface-key", "data"),
        Input("trajectory", "data"), State("current", "data"), State("surface-key", "data"))
    def surface(traj: dict[str, Any], text: str, shown: str | None) -> list[Any]:
        s = _scenario(text)
        key = figures.surface_key(s)
        if key == shown:
            return [figures.trajectory_patch(traj), dash.no_update]
        return [figures.surface_figure(s, traj), key]


def _stability_view(s: Scenario) -> html.Div:
    def verdict(ok: bool, yes: str, no: str) -> html.Span:
        return html.Span(yes if ok else no, className="ok" if ok else "bad")

    st, K = m.stability(s), s.coupling.K
    colgate, llewellyn = m.stability_notes(s, st)
    return html.Div([
        html.P([html.B("Colgate passivity "), "(b > g·K·T/2 + g·|B|): ",
                verdict(st.passive, "passive", "not passive"),
                f", margin {st.passivity_margin:.4g} N·m·s/rad; largest passive K at this "
                f"B: {st.max_passive_K:.4g} (now {K:.4g})"], id="passivity"),
        html.P(colgate, id="passivity-note", className="note"),
        html.P([html.B("Llewellyn two-port "), "(impedance causality, δ = 1): ",
                verdict(st.absolutely_stable, "absolutely stable",
                        "not absolutely stable"),
                f", worst slack {st.llewellyn_margin:.4g} at ω = {st.omega_worst:.4g} rad/s"],
               id="llewellyn"),
        html.P(llewellyn, id="llewellyn-note", className="note"),
    ])


def _register_panels(app: dash.Dash) -> None:
    # one request after each change for everything derived from the current values
    @app.callback(Output("stability", "children"),
                  Output("zwidth-graph", "figure", allow_duplicate=True),
                  Output("cli-command", "children"), Input("current", "data"),
                  prevent_initial_call="initial_duplicate")
    def follow(text: str) -> list[Any]:
        s = _scenario(text)
        patch = dash.Patch()  # the map stays; only the current point moves
        patch["data"][0]["x"] = [s.coupling.B]
        patch["data"][0]["y"] = [s.coupling.K]
        try:
            view: Any = _stability_view(s)
        except _BAD as exc:
            view = html.P(f"stability: {exc}", className="bad")
        return [view, patch, export.cli_command(s)]

    @app.callback(Output("zwidth-graph", "figure"), Input("zwidth-button", "n_clicks"),
                  State("current", "data"), prevent_initial_call=True,
                  running=[(Output("zwidth-button", "disabled"), True, False),
                           (Output("zwidth-button", "children"), "Computing…",
                            "Compute z-width map")])
    def zwidth(_: int, text: str) -> Any:
        s = _scenario(text)
        try:
            zmap = m.zwidth(s)
        except _BAD as exc:
            return figures.zwidth_figure(None, s.coupling.K, s.coupling.B, f"z-width: {exc}")
        return figures.zwidth_figure(zmap, s.coupling.K, s.coupling.B)

    @app.callback(Output("fired-rules", "children"), Input("surface-graph", "hoverData"),
                  State("current", "data"), prevent_initial_call=True)
    def rules(hover: dict[str, Any] | None, text: str) -> Any:
        if not hover or not hover.get("points"):
            return dash.no_update
        pt = hover["points"][0]
        e, de = float(pt["x"]), float(pt["y"])
        fired = m.fired_rules(_scenario(text), e, de)
        items = [html.Li(f"{rule}  (strength {mu:.3f})") for rule, mu in fired]
        return [html.B(f"Rules firing at Δx/e_s = {e:.3f}, Δẋ/r_s = {de:.3f}:"),
                html.Ul(items)]
