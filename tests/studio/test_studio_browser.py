"""The studio in a real browser (Debian's chromium, headless, through Playwright)
against ``fuzzycoupling studio`` as a subprocess: the page's figures are those of
``fuzzycoupling run``, bad input shows the schema's message and the server survives,
the TOML download round-trips, the server listens on loopback only, nothing is
fetched from outside; the update latency is measured and a screenshot written."""

from __future__ import annotations

import json
import socket
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import psutil
import pytest
from studio_helpers import Studio, artifacts_dir, stop_studio
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.sim import dumps_scenario, load_scenario

BASE = "reproduce_exp1_adaptive"
WAIT = 120_000  # ms, for one change
FIRST_WAIT = 600_000  # ms: the first callbacks of a cold install compile the kernels
runner = CliRunner()

#: the page's plot redraws, timestamped in the page (performance.now(), ms)
WATCH_JS = """() => {
  window.__plots = []; window.__t0 = null;
  const gd = document.querySelector('#step-graph .js-plotly-plot');
  gd.on('plotly_afterplot', () => window.__plots.push(performance.now()));
  document.addEventListener('keydown', e => {
    if (e.key === 'Enter') window.__t0 = performance.now();
  }, true);
}"""


def run_metrics(path: Path, out: Path) -> dict[str, float]:
    """``fuzzycoupling run`` of ``path``: its metrics.json."""
    result = runner.invoke(app, ["run", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    metrics: dict[str, float] = json.loads((out / "metrics.json").read_text())
    return metrics


def shown(page: Any, variant: str) -> tuple[str, float]:
    """The IAE cell of ``variant``: its text and the full-precision value."""
    cell = page.locator(f"#metric-iae-{variant}")
    return cell.inner_text(), float(cell.get_attribute("title"))


def set_field(page: Any, key: str, text: str) -> None:
    field = page.locator(f"#param-{key}")
    field.fill(text)
    field.press("Enter")


def wait_iae_change(page: Any, old: str) -> str:
    page.wait_for_function(
        "old => { const c = document.querySelector('#metric-iae-adaptive');"
        " return c && c.innerText !== old; }", arg=old, timeout=WAIT)
    return shown(page, "adaptive")[0]


@pytest.fixture(scope="module")
def page(studio: Studio, browser: Any) -> Iterator[Any]:
    pg = browser.new_page(viewport={"width": 1500, "height": 1250}, accept_downloads=True)
    requests: list[str] = []
    pg.on("request", lambda r: requests.append(r.url))
    pg.goto(studio.url)
    pg.wait_for_selector("#metric-iae-adaptive", timeout=FIRST_WAIT)
    pg.wait_for_selector("#passivity", timeout=FIRST_WAIT)
    pg.requests = requests
    yield pg
    pg.close()


def test_page_shows_the_iae_of_run(page: Any, tmp_path: Path) -> None:
    for variant, name in (("adaptive", BASE), ("constant", "reproduce_exp1_constant")):
        ref = run_metrics(_shipped(name, tmp_path), tmp_path / variant)
        text, value = shown(page, variant)
        assert value == ref["iae"], variant
        assert text == f"{ref['iae']:.6g}"


def test_fields_show_four_digits_and_the_joint_side_gain(page: Any, tmp_path: Path) -> None:
    """A field shows 4 significant digits; the exported TOML keeps every digit; K is
    in coupling units, its joint-side value g·K beside it."""
    import tomllib

    from fuzzycoupling.studio.model import field_text

    s = load_scenario(BASE)
    es = s.coupling.error_scale
    assert field_text(es) != repr(es)  # the calibrated value has more than 4 digits
    assert page.locator("#param-error_scale").input_value() == field_text(es)
    assert "coupling output" in page.locator("label[for=param-K]").inner_text()
    joint = page.locator("#joint-K").inner_text()
    assert joint == f"at the joint: g·K = {s.device.actuator_gain * s.coupling.K:.4g} N·m/rad"
    with page.expect_download() as info:
        page.click("#export-toml")
    path = tmp_path / "full.toml"
    info.value.save_as(path)
    assert tomllib.loads(path.read_text())["coupling"]["error_scale"] == es


def test_the_stability_verdicts_say_what_they_mean(page: Any) -> None:
    note = page.locator("#passivity-note").inner_text()
    assert "no stiffness is passive at this B" in note and "not necessary" in note
    assert "every passive operator" in page.locator("#llewellyn-note").inner_text()


def _shipped(name: str, tmp: Path) -> Path:
    path = tmp / f"{name}.toml"
    path.write_text(dumps_scenario(load_scenario(name)))
    return path


def test_changing_K_updates_the_iae_to_that_of_run(page: Any, tmp_path: Path) -> None:
    old = shown(page, "adaptive")[0]
    set_field(page, "K", "2.75")
    wait_iae_change(page, old)
    path = tmp_path / "k.toml"
    path.write_text(dumps_scenario(load_scenario(BASE).with_values(coupling__K=2.75)))
    assert shown(page, "adaptive")[1] == run_metrics(path, tmp_path / "k")["iae"]
    const = load_scenario(BASE).with_values(coupling__K=2.75, coupling__type="pid")
    path.write_text(dumps_scenario(const))
    assert shown(page, "constant")[1] == run_metrics(path, tmp_path / "kc")["iae"]


def test_a_field_applies_on_blur_too(page: Any, tmp_path: Path) -> None:
    old = shown(page, "adaptive")[0]
    field = page.locator("#param-K")
    field.fill("2.5")
    assert shown(page, "adaptive")[0] == old  # typing alone changes nothing
    field.blur()
    wait_iae_change(page, old)
    path = tmp_path / "k.toml"
    path.write_text(dumps_scenario(load_scenario(BASE).with_values(coupling__K=2.5)))
    assert shown(page, "adaptive")[1] == run_metrics(path, tmp_path / "k")["iae"]
    old = shown(page, "adaptive")[0]
    set_field(page, "K", "2.75")  # the value the tests after this one expect
    wait_iae_change(page, old)


@pytest.mark.parametrize(("key", "text", "message"), [
    ("K", "inf", "[coupling] K = inf: must be finite"),
    ("B", "-1", "[coupling] B = -1.0: must be >= 0"),
    ("dead_zone", "abc", "[coupling] dead_zone = 'abc': must be a number"),
    ("feedback", "0.0004", "[delay] feedback = 0.0004: must be a whole number"),
])
def test_bad_value_shows_the_error_and_the_server_survives(
        page: Any, studio: Studio, key: str, text: str, message: str) -> None:
    before = shown(page, "adaptive")
    good = page.locator(f"#param-{key}").input_value()
    set_field(page, key, text)
    page.wait_for_function("m => document.querySelector('#error').innerText.includes(m)",
                           arg=message, timeout=WAIT)
    assert page.locator("#error").is_visible()
    assert shown(page, "adaptive") == before  # the last good figures stay
    assert page.locator("#step-graph .js-plotly-plot").count() == 1
    set_field(page, key, good)  # a good value again: the error goes, the page updates
    page.wait_for_function("() => document.querySelector('#error').innerText === ''",
                           timeout=WAIT)
    with urllib.request.urlopen(studio.url, timeout=30) as r:
        assert r.status == 200
    assert "Traceback" not in studio.stderr()


def test_every_bad_field_shows_at_once_and_is_marked(page: Any, studio: Studio) -> None:
    goods = {k: page.locator(f"#param-{k}").input_value() for k in ("K", "B")}
    set_field(page, "K", "inf")
    page.wait_for_function("() => document.querySelector('#error').innerText"
                           ".includes('K = inf')", timeout=WAIT)
    set_field(page, "B", "-1")
    page.wait_for_function("() => { const t = document.querySelector('#error').innerText;"
                           " return t.includes('K = inf') && t.includes('B = -1.0'); }",
                           timeout=WAIT)
    assert page.locator("#error li").count() == 2
    for k in ("K", "B"):
        assert "invalid" in page.locator(f"#param-box-{k}").get_attribute("class")
        assert f"{k} = " in page.locator(f"#param-error-{k}").inner_text()
    assert "invalid" not in page.locator("#param-box-Ki").get_attribute("class")
    for k, v in goods.items():
        set_field(page, k, v)
    page.wait_for_function("() => document.querySelector('#error').innerText === '' &&"
                           " !document.querySelector('.param.invalid')", timeout=WAIT)
    assert "Traceback" not in studio.stderr()


def test_invalid_upload_shows_the_schema_error(page: Any, studio: Studio,
                                               tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[coupling]\ntype = "fuzzy"\nK = -3.0\n')
    page.set_input_files("#upload input[type=file]", str(bad))
    page.wait_for_function("() => document.querySelector('#error').innerText"
                           ".includes('[coupling] K = -3.0: must be >= 0')", timeout=WAIT)
    junk = tmp_path / "junk.toml"
    junk.write_text("this is = = not toml\n")
    page.set_input_files("#upload input[type=file]", str(junk))
    page.wait_for_function("() => document.querySelector('#error').innerText"
                           ".includes('junk.toml: not valid TOML')", timeout=WAIT)
    assert page.locator("#param-K").input_value() == "2.75"  # fields untouched
    assert "Traceback" not in studio.stderr()


def test_toml_download_round_trips(page: Any, tmp_path: Path) -> None:
    set_field(page, "dead_zone", "0.25")
    page.wait_for_function("() => document.querySelector('#error').innerText === '' &&"
                           " document.querySelector('#param-dead_zone').value === '0.25'",
                           timeout=WAIT)
    old = shown(page, "adaptive")[0]
    set_field(page, "B", "0.1")
    wait_iae_change(page, old)
    for button, variant in (("#export-toml", "adaptive"),
                            ("#export-toml-constant", "constant")):
        with page.expect_download() as info:
            page.click(button)
        path = tmp_path / info.value.suggested_filename
        info.value.save_as(path)
        ref = run_metrics(path, tmp_path / variant)
        for key in ("iae", "ise", "itae", "overshoot", "settling_time", "peak_force"):
            text = page.locator(f"#metric-{key}-{variant}").inner_text()
            assert text == f"{ref[key]:.6g}", (variant, key)
        assert shown(page, variant)[1] == ref["iae"]
    with page.expect_download() as info:
        page.click("#export-fis")
    assert info.value.suggested_filename.endswith(".fis")


def test_update_latency(page: Any) -> None:
    page.evaluate(WATCH_JS)
    latencies = []
    values = [f"{3.0 + 0.05 * i:.2f}" for i in range(42)]
    for v in values:
        old = shown(page, "adaptive")[0]
        n = page.evaluate("() => window.__plots.length")
        set_field(page, "K", v)
        wait_iae_change(page, old)
        page.wait_for_function("n => window.__plots.length > n", arg=n, timeout=WAIT)
        latencies.append(page.evaluate(
            "() => window.__plots.find(t => t > window.__t0) - window.__t0"))
    ms = np.array(latencies[2:])  # the first changes warm the browser's plot code
    p50, p95 = float(np.percentile(ms, 50)), float(np.percentile(ms, 95))
    print(f"\nstudio update latency (change -> redrawn plot, n={ms.size}): "
          f"p50 {p50:.1f} ms, p95 {p95:.1f} ms")
    (artifacts_dir() / "studio_latency.json").write_text(json.dumps(
        {"p50_ms": p50, "p95_ms": p95, "samples_ms": ms.tolist()}, indent=2))
    assert p95 < 1000.0  # the target is 150 ms; this bound only catches a broken path


def test_hover_shows_the_rules_that_fire(page: Any) -> None:
    box = page.locator("#surface-graph .nsewdrag").bounding_box()
    page.mouse.move(box["x"] + 0.75 * box["width"], box["y"] + 0.3 * box["height"])
    page.wait_for_function("() => document.querySelector('#fired-rules').innerText"
                           ".includes('→ f')", timeout=WAIT)


def test_zwidth_on_demand_and_screenshot(page: Any) -> None:
    page.click("#zwidth-button")
    page.wait_for_function("() => document.querySelector('#zwidth-graph')"
                           ".innerText.includes('renderable')", timeout=WAIT)
    path = artifacts_dir() / "studio.png"
    page.evaluate("() => window.scrollTo(0, 0)")
    page.screenshot(path=str(path), full_page=True)
    print(f"\nstudio screenshot: {path}")
    assert path.stat().st_size > 50_000


def test_a_valid_upload_and_the_picker_load_their_scenario(page: Any,
                                                          tmp_path: Path) -> None:
    good = tmp_path / "mine.toml"
    good.write_text(dumps_scenario(load_scenario(BASE).with_values(coupling__K=2.0)))
    old = shown(page, "adaptive")[0]
    page.set_input_files("#upload input[type=file]", str(good))
    wait_iae_change(page, old)
    assert page.locator("#param-K").input_value() == "2.0"
    assert shown(page, "adaptive")[1] == run_metrics(good, tmp_path / "up")["iae"]
    old = shown(page, "adaptive")[0]
    page.click("#scenario-picker")
    page.get_by_text("reproduce_exp2_adaptive", exact=True).click()
    wait_iae_change(page, old)
    ref = run_metrics(_shipped("reproduce_exp2_adaptive", tmp_path), tmp_path / "e2")
    assert shown(page, "adaptive")[1] == ref["iae"]


def test_nothing_is_fetched_from_outside(page: Any, studio: Studio) -> None:
    foreign = [u for u in page.requests
               if not u.startswith(studio.url) and not u.startswith(("data:", "blob:"))]
    assert not foreign


def test_listens_on_loopback_only(studio: Studio) -> None:
    port = int(studio.url.rsplit(":", 1)[1].strip("/"))
    listening = [c.laddr for c in psutil.Process(studio.proc.pid).net_connections("tcp")
                 if c.status == psutil.CONN_LISTEN]
    assert listening and all(a.ip == "127.0.0.1" and a.port == port for a in listening)
    outside = _non_loopback_address()
    if outside is not None:
        with pytest.raises(OSError), socket.create_connection((outside, port), timeout=5):
            pass


def _non_loopback_address() -> str | None:
    for addrs in psutil.net_if_addrs().values():
        for a in addrs:
            if a.family == socket.AF_INET and not a.address.startswith("127."):
                return str(a.address)
    return None


def test_ctrl_c_stops_cleanly(studio: Studio) -> None:
    code = stop_studio(studio)
    assert code == 0
    assert "Traceback" not in studio.stderr()
