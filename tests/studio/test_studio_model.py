"""The studio's computations without a browser: the page's values go through the
schema, its numbers are those of ``fuzzycoupling run``, its exports read back."""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.sim import (
    SUMMARY_METRICS,
    ScenarioError,
    dumps_scenario,
    load_scenario,
    parse_scenario,
)
from fuzzycoupling.studio import (
    PARAMETERS,
    check_host,
    fired_rules,
    fuzzy_surface,
    parse_values,
    run_pair,
    scenario_values,
    stability,
)
from fuzzycoupling.studio.export import cli_command

runner = CliRunner()
BASE = "reproduce_exp1_adaptive"


def run_metrics(path: Path, out: Path) -> dict[str, float]:
    """``fuzzycoupling run`` in-process; its metrics.json."""
    result = runner.invoke(app, ["run", str(path), "--out", str(out)])
    assert result.exit_code == 0, result.output
    metrics: dict[str, float] = json.loads((out / "metrics.json").read_text())
    return metrics


def test_every_parameter_is_a_scenario_value() -> None:
    s = load_scenario(BASE)
    values = scenario_values(s)
    assert set(values) == {p.key for p in PARAMETERS}
    assert values["K"] == s.coupling.K and values["feedback"] == s.delay.feedback
    assert parse_values(s, {k: repr(v) for k, v in values.items()}) == s


@pytest.mark.parametrize(("key", "text", "message"), [
    ("K", "inf", "[coupling] K = inf: must be finite"),
    ("K", "nan", "[coupling] K = nan: must be finite"),
    ("B", "-0.5", "[coupling] B = -0.5: must be >= 0"),
    ("dead_zone", "1.5", "[coupling] dead_zone = 1.5: must be in [0, 1)"),
    ("error_scale", "0", "[coupling] error_scale = 0.0: must be > 0"),
    ("torque_limit", "abc", "[device] torque_limit = 'abc': must be a number"),
    ("feedback", "0.0005", "[delay] feedback = 0.0005: must be a whole number"),
])
def test_bad_values_get_the_schemas_message(key: str, text: str, message: str) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_values(load_scenario(BASE), {key: text})
    assert message in str(info.value)


def test_the_pair_is_what_run_gives(tmp_path: Path) -> None:
    s = parse_values(load_scenario(BASE), {"K": "2.5", "dead_zone": "0.2"})
    pair = run_pair(s)
    for variant, sc, metrics in (("adaptive", pair.adaptive, pair.adaptive_metrics),
                                 ("constant", pair.constant, pair.constant_metrics)):
        path = tmp_path / f"{variant}.toml"
        path.write_text(dumps_scenario(sc))
        ref = run_metrics(path, tmp_path / variant)
        for key in SUMMARY_METRICS:
            # metrics.json writes a metric that does not exist (nan) as null
            want = math.nan if ref[key] is None else ref[key]
            assert repr(getattr(metrics, key)) == repr(want), (variant, key)
    assert pair.adaptive.coupling.type == "fuzzy" and pair.constant.coupling.type == "pid"
    assert pair.constant.coupling.K == 2.5


def test_the_shipped_pair_is_the_shipped_constant_scenario() -> None:
    pair = run_pair(load_scenario(BASE))
    const = load_scenario("reproduce_exp1_constant")
    assert pair.constant.replace(name=const.name, description=const.description) == const


def test_surface_is_zero_on_the_dead_zone_and_only_z_fires_there() -> None:
    s = parse_values(load_scenario(BASE), {"dead_zone": "0.3"})
    u, F = fuzzy_surface(s)
    inside = np.abs(u) <= 0.15
    assert np.all(F[np.ix_(inside, inside)] == 0.0)
    assert [r for r, _ in fired_rules(s, 0.1, -0.1)] == ["Δx Z ∧ Δẋ Z → f Z"]
    fired = fired_rules(s, 0.6, 0.6)
    assert fired[0][0].endswith("→ f PM") or len(fired) > 1
    assert all(0.0 < mu <= 1.0 for _, mu in fired)


def test_stability_is_colgates_condition_with_the_actuator_gain() -> None:
    s = load_scenario(BASE)
    g, T = s.device.actuator_gain, s.sim.period
    st = stability(s)
    b = s.device.viscous_friction
    assert st.passivity_margin == pytest.approx(b - g * s.coupling.K * T / 2 - g * s.coupling.B)
    light = parse_values(s, {"K": "10", "B": "0.001", "viscous_friction": "0.1"})
    assert stability(light).passive and stability(light).absolutely_stable


def test_cli_command_writes_the_adaptive_scenario() -> None:
    s = parse_values(load_scenario(BASE), {"K": "4"})
    cmd = cli_command(s)
    text = cmd.split("<<'EOF'\n", 1)[1].split("EOF\n", 1)[0]
    read = parse_scenario(tomllib.loads(text), name=s.name)
    assert read == run_pair(s).adaptive.replace(description=read.description)
    assert "studio" in read.description
    assert cmd.endswith("--out studio_out")


@pytest.mark.parametrize("host", ["127.0.0.1", "::1", "localhost"])
def test_loopback_hosts_are_allowed(host: str) -> None:
    assert check_host(host, False) in {"127.0.0.1", "::1"}


def test_other_hosts_need_allow_remote() -> None:
    with pytest.raises(ValueError, match="--allow-remote"):
        check_host("0.0.0.0", False)
    assert check_host("0.0.0.0", True) == "0.0.0.0"
    result = runner.invoke(app, ["studio", "--host", "0.0.0.0", "--no-browser"])
    assert result.exit_code == 2 and "--allow-remote" in result.output


def test_the_command_line_does_not_load_the_web_framework() -> None:
    import subprocess
    import sys

    code = ("import sys; from fuzzycoupling.cli import app; "
            "print(any(m.split('.')[0] in ('dash', 'plotly', 'flask') for m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize("available", [False, True])
def test_the_c_download_appears_only_with_the_c_export(
        monkeypatch: pytest.MonkeyPatch, available: bool) -> None:
    pytest.importorskip("dash", reason="the studio extra (dash) is not installed")
    from fuzzycoupling.studio import app as studio_app
    from fuzzycoupling.studio import export

    monkeypatch.setattr(export, "c_available", lambda: available)
    page = studio_app.create_app(BASE)
    ids = {c.id for c in page.layout._traverse() if getattr(c, "id", None)}
    assert ("export-c" in ids) is available
    assert {f"param-{p.key}" for p in PARAMETERS} <= ids
    assert {"error", "export-toml", "export-fis", "cli-command"} <= ids


@pytest.mark.parametrize(("data", "message"), [
    (b"x" * 20, r"upload 'u.toml' is larger than the 10-byte limit"),
    (b"\xc3(", r"upload 'u.toml', line 1: not UTF-8 text"),
    (b"\xff\xfe", r"upload 'u.toml', line 1: UTF-16 text"),
])
def test_an_upload_is_read_as_a_file_is(monkeypatch: pytest.MonkeyPatch, data: bytes,
                                        message: str) -> None:
    """Within the input-file size cap, as UTF-8 (:mod:`fuzzycoupling.files`)."""
    pytest.importorskip("dash", reason="the studio extra (dash) is not installed")
    import base64

    from fuzzycoupling.studio import app as studio_app

    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", "10")
    url = "data:application/toml;base64," + base64.b64encode(data).decode()
    with pytest.raises(ScenarioError, match=message):
        studio_app._upload_text(url, "u.toml")
    ok = "data:application/toml;base64," + base64.b64encode(b"name = 1").decode()
    assert studio_app._upload_text(ok, "u.toml") == "name = 1"


# ------------------------------------------------------------------ first-hour points
def test_gain_labels_say_scenario_units_and_the_joint_value_is_times_g() -> None:
    from fuzzycoupling.studio.model import JOINT_UNITS, joint_gains

    labels = {p.key: p.label for p in PARAMETERS}
    for k in JOINT_UNITS:
        assert "N·m" not in labels[k] and "coupling output" in labels[k], labels[k]
    s = load_scenario(BASE)
    g = s.device.actuator_gain
    assert joint_gains(s) == {"K": g * s.coupling.K, "B": g * s.coupling.B,
                              "Ki": g * s.coupling.Ki}
    assert JOINT_UNITS["K"] == "N·m/rad"


@pytest.mark.parametrize(("value", "text"), [
    (3.5, "3.5"), (0.30000000000000004, "0.3"), (0.123456789, "0.1235"), (2.0, "2.0"),
    (1.0e-5, "1e-05"), (12345.678, "12350.0"), (0.0, "0.0")])
def test_fields_show_four_significant_digits(value: float, text: str) -> None:
    from fuzzycoupling.studio.model import field_text

    assert field_text(value) == text


def test_a_field_that_still_shows_the_rounded_value_keeps_full_precision() -> None:
    from fuzzycoupling.studio.model import field_text

    s = load_scenario(BASE)
    values = scenario_values(s)
    assert any(field_text(v) != repr(v) for v in values.values())  # some do get rounded
    assert parse_values(s, {k: field_text(v) for k, v in values.items()}) == s
    assert dumps_scenario(parse_values(s, {"K": field_text(s.coupling.K)})) == \
        dumps_scenario(s)
    assert parse_values(s, {"B": "0.1"}).coupling.B == 0.1  # a new value is taken as is


def test_every_bad_field_gets_its_own_message() -> None:
    from fuzzycoupling.studio.model import field_errors

    s = load_scenario(BASE)
    errors = field_errors(s, {"K": "inf", "B": "-1", "dead_zone": "0.2", "feedback": "x"})
    expected = {"K": "[coupling] K = inf: must be finite",
                "B": "[coupling] B = -1.0: must be >= 0",
                "feedback": "[delay] feedback = 'x': must be a number"}
    assert set(errors) == set(expected)  # dead_zone = 0.2 is good
    for k, start in expected.items():
        assert errors[k].startswith(start), errors[k]
    assert field_errors(s, {"K": "2.0", "B": "0.1"}) == {}


def test_the_stability_notes_say_what_the_verdicts_mean_here() -> None:
    from fuzzycoupling.studio.model import stability_notes

    s = load_scenario(BASE)
    st = stability(s)
    colgate, llewellyn = stability_notes(s, st)
    assert not st.passive and st.max_passive_K == 0.0  # the case the user met
    assert "no stiffness is passive at this B" in colgate
    assert "sufficient for stability, not necessary" in colgate
    assert "every passive operator and every passive virtual environment" in llewellyn
    if not st.absolutely_stable:
        assert "one pair among all of them" in llewellyn
    delayed = s.with_values(delay__feedback=0.1)
    assert "0.1 s feedback" in stability_notes(delayed, stability(delayed))[0]
    soft = s.with_values(coupling__K=0.1, coupling__B=0.0)
    note, _ = stability_notes(soft, stability(soft))
    assert stability(soft).passive and "not necessary" not in note


def test_the_zwidth_hint_is_clear_of_the_star() -> None:
    from fuzzycoupling.studio.figures import zwidth_figure

    fig = zwidth_figure(None, 3.5, 0.12)
    note = fig["layout"]["annotations"][0]
    assert note["yref"] == "paper" and abs(note["y"] - 0.5) >= 0.3  # the star: mid-plot
    assert "range" not in fig["layout"]["yaxis"]  # autorange centres the lone star
