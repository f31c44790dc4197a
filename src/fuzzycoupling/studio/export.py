"""The studio's downloads: the current values as scenario TOML (what ``run`` reads back
to the page's numbers), the fuzzy system as MATLAB ``.fis``, C when the C export is
installed, and the equivalent command line."""

from __future__ import annotations

import base64
import importlib.util
import io
import shlex
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import dash
from dash import Input, Output, State

from fuzzycoupling.files import read_text
from fuzzycoupling.sim import Scenario, dumps_scenario, paper_engines, write_scenario
from fuzzycoupling.studio.model import adaptive_and_constant

__all__ = ["c_available", "cli_command", "downloadable", "register", "toml_filename"]


def c_available() -> bool:
    """Whether the C export (``fuzzycoupling.export``) is installed."""
    return importlib.util.find_spec("fuzzycoupling.export") is not None


def toml_filename(s: Scenario, variant: str) -> str:
    """``<name>_<variant>.toml``, safe as a file name."""
    stem = "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in s.name)
    return f"{stem}_{variant}.toml"


def downloadable(s: Scenario) -> Scenario:
    """``s`` as the page hands it out: the description says where it came from (the
    loaded file's no longer describes the values)."""
    return s.replace(description=f"tuned in the fuzzycoupling studio, from {s.name!r}")


def cli_command(s: Scenario) -> str:
    """A shell snippet that writes the adaptive scenario and runs it: ``run`` prints
    the figures of the page's adaptive column."""
    name = toml_filename(s, "adaptive")
    text = dumps_scenario(downloadable(adaptive_and_constant(s)[0]))
    return (f"cat > {shlex.quote(name)} <<'EOF'\n{text}EOF\n"
            f"fuzzycoupling run {shlex.quote(name)} --out studio_out")


def _c_zip(s: Scenario) -> bytes:
    """The C export of ``s`` through its command line (``export c SOURCE --out DIR``),
    zipped."""
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / toml_filename(s, "adaptive")
        write_scenario(src, s)
        out = Path(tmp) / "c"
        subprocess.run([sys.executable, "-m", "fuzzycoupling.cli", "export", "c", str(src),
                        "--out", str(out)], check=True, capture_output=True, timeout=120)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
            for f in sorted(out.rglob("*")):
                if f.is_file():  # the export's text files (.h, .c, README.md)
                    zf.writestr(str(f.relative_to(out)),
                                read_text(f, OSError, what="C export file"))
        return buf.getvalue()


def register(app: dash.Dash, scenario: Callable[[str], Scenario]) -> None:
    """Add the download callback; ``scenario`` reads the ``current`` store's TOML
    text."""
    inputs = [Input("export-toml", "n_clicks"), Input("export-toml-constant", "n_clicks"),
              Input("export-fis", "n_clicks")]
    if c_available():
        inputs.append(Input("export-c", "n_clicks"))

    @app.callback(Output("download", "data"), *inputs, State("current", "data"),
                  prevent_initial_call=True)
    def download(*args: Any) -> Any:
        s = scenario(args[-1])
        which = dash.ctx.triggered_id
        adaptive, constant = (downloadable(v) for v in adaptive_and_constant(s))
        if which == "export-toml":
            return {"content": dumps_scenario(adaptive),
                    "filename": toml_filename(s, "adaptive")}
        if which == "export-toml-constant":
            return {"content": dumps_scenario(constant),
                    "filename": toml_filename(s, "constant")}
        if which == "export-fis":
            upper, _ = paper_engines(s.coupling.dead_zone)
            return {"content": str(upper), "filename": toml_filename(s, "upper")[:-5] + ".fis"}
        if which == "export-c":
            return {"content": base64.b64encode(_c_zip(adaptive)).decode("ascii"),
                    "filename": toml_filename(s, "c")[:-5] + ".zip", "base64": True}
        return dash.no_update
