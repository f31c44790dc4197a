"""Hostile .fis inputs (issue 13): each is refused with a FisFormatError naming the
line, or evaluated correctly; none hangs, returns NaN in exact mode or leaks a bare
exception."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fuzzycoupling.cli import app
from fuzzycoupling.files import MAX_INPUT_BYTES
from fuzzycoupling.fuzzy import FisFormatError, FisWarning, loads_fis, read_fis, read_system

SYSTEM = """[System]
Name='h'
Type='{type}'
NumInputs=1
NumOutputs=1
NumRules=1
AndMethod='{and_}'
OrMethod='max'
ImpMethod='{and_}'
AggMethod='{agg}'
DefuzzMethod='{defuzz}'

[Input1]
Name='x'
Range=[0 1]
NumMFs=1
MF1='a':'trimf',[0 0.5 1]

[Output1]
Name='y'
Range={out_range}
NumMFs=1
MF1='b':{out_mf}

[Rules]
1, 1 (1) : 1
"""


def mamdani(out_range: str, out_mf: str) -> str:
    return SYSTEM.format(type="mamdani", and_="min", agg="max", defuzz="centroid",
                         out_range=out_range, out_mf=out_mf)


def sugeno(out_mf: str) -> str:
    return SYSTEM.format(type="sugeno", and_="prod", agg="sum", defuzz="wtaver",
                         out_range="[0 1]", out_mf=out_mf)


OVERFLOW = [
    # (system text, line of the error, what the message names)
    (mamdani("[-1.8e308 1.8e308]", "'smf',[-1 1]"), 21, "overflows a float"),
    (mamdani("[0 1]", "'smf',[-1.8e308 1.8e308]"), 23, "overflows a float"),
    (mamdani("[-1.7e308 1.7e308]", "'smf',[-1 1]"), 21, "must lie in [-1e+150"),
    (mamdani("[0 1]", "'sigmf',[1e308 0]"), 23, "must lie in [-1e+150"),
    (mamdani("[-1e308 1e308]", "'trimf',[-1 0 1]"), 21, "must lie in [-1e+150"),
    (mamdani("[0 1]", "'trimf',[-1e308 0 1e308]"), 23, "must lie in [-1e+150"),
    (sugeno("'linear',[1e308 1e308]"), 23, "parameter 1e+308 must lie in [-1e+150"),
]


@pytest.mark.parametrize(("text", "line", "message"), OVERFLOW)
def test_overflowing_ranges_and_parameters_are_refused(text: str, line: int,
                                                       message: str) -> None:
    with pytest.raises(FisFormatError) as info:
        loads_fis(text, path="h.fis")
    assert info.value.line == line and message in info.value.message, str(info.value)


def test_largest_allowed_magnitudes_evaluate_finitely() -> None:
    # at the limit the centroid's moment (~ hi**2) stays below the float maximum
    e = loads_fis(mamdani("[-1e150 1e150]", "'trimf',[-1e150 0 1e150]"))
    assert e.evaluate(0.5) == pytest.approx(0.0, abs=1e135)
    s = loads_fis(sugeno("'linear',[1e150 1e150]"))
    assert s.evaluate(0.5) == pytest.approx(1.5e150, rel=1e-15)  # a*z/a: two roundings


@pytest.mark.parametrize("where", ["NumInputs", "NumMFs", "rule", "MF key", "section"])
def test_huge_integer_fields_are_format_errors(where: str) -> None:
    digits = "1" * 5000
    text = mamdani("[0 1]", "'trimf',[0 0.5 1]")
    text = {"NumInputs": text.replace("NumInputs=1", f"NumInputs={digits}"),
            "NumMFs": text.replace("NumMFs=1", f"NumMFs={digits}", 1),
            "rule": text.replace("1, 1 (1) : 1", f"{digits}, 1 (1) : 1"),
            "MF key": text.replace("MF1='a'", f"MF{digits}='a'"),
            "section": text.replace("[Input1]", f"[Input{digits}]")}[where]
    with pytest.raises(FisFormatError) as info:
        loads_fis(text)
    assert info.value.line is not None
    assert "digits" in info.value.message or "not an integer" in info.value.message


@pytest.mark.parametrize(("old", "new"), [("[Input1]", "[Input01]"),
                                          ("MF1='a'", "MF01='a'")])
def test_leading_zeros_are_errors(old: str, new: str) -> None:
    with pytest.raises(FisFormatError, match="leading zeros"):
        loads_fis(mamdani("[0 1]", "'trimf',[0 0.5 1]").replace(old, new, 1))


def test_many_mfs_load_in_linear_time() -> None:
    # 20k MFs on the input and the output: the name checks are dict/Counter based
    # (a names.count / names.index scan would make this ~10**8 comparisons)
    n = 20_000
    mfs = "\n".join(f"MF{j}='m{j}':'trimf',[{j} {j + 0.5} {j + 1}]" for j in range(1, n + 1))
    text = (mamdani(f"[0 {n + 2}]", "'trimf',[0 0.5 1]")
            .replace("Range=[0 1]\nNumMFs=1\nMF1='a':'trimf',[0 0.5 1]",
                     f"Range=[0 {n + 2}]\nNumMFs={n}\n{mfs}")
            .replace("NumMFs=1\nMF1='b':'trimf',[0 0.5 1]", f"NumMFs={n}\n{mfs}"))
    e = loads_fis(text)
    assert len(e.inputs[0].terms) == len(e.outputs[0].terms) == n
    assert e.inputs[0].term_index(f"m{n}") == n - 1
    assert e.evaluate(1.5) == pytest.approx(1.5)


def test_oversized_and_binary_files_are_refused(tmp_path: Path) -> None:
    big = tmp_path / "big.fis"
    with big.open("wb") as fh:
        fh.seek(MAX_INPUT_BYTES)
        fh.write(b"%")
    with pytest.raises(FisFormatError, match="larger than"):
        read_fis(big)
    with pytest.raises(FisFormatError, match="no such file: "):
        read_fis(tmp_path / "missing.fis")
    nul = tmp_path / "nul.fll"
    nul.write_bytes(b"Engine: x\x00\n")
    with pytest.raises(FisFormatError, match="NUL"):
        read_system(nul)


@pytest.mark.parametrize("ext", [".fis", ".fll", ".fcl"])
def test_the_size_cap_variable_reaches_every_format(tmp_path: Path, ext: str,
                                                    monkeypatch: pytest.MonkeyPatch) -> None:
    from fuzzycoupling.fuzzy import paper_engine, write_system

    path = tmp_path / f"paper{ext}"
    write_system(paper_engine(), path)
    size = path.stat().st_size
    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", str(size))
    read_system(path)  # exactly at the cap
    monkeypatch.setenv("FUZZYCOUPLING_MAX_INPUT_BYTES", str(size - 1))
    with pytest.raises(FisFormatError, match=f"{size - 1}-byte limit.*"
                       "FUZZYCOUPLING_MAX_INPUT_BYTES"):
        read_system(path)
    code, text = run("fis", "convert", path, tmp_path / "o.fis")
    assert code == 2 and "byte limit" in text


def test_duplicate_mf_keys_are_read_in_file_order() -> None:
    text = mamdani("[0 1]", "'trimf',[0 0.5 1]").replace(
        "NumMFs=1\nMF1='a':'trimf',[0 0.5 1]",
        "NumMFs=2\nMF1='a':'trimf',[0 0.5 1]\nMF1='c':'trimf',[0 0 1]", 1)
    with pytest.warns(FisWarning, match="duplicate key MF1"):
        e = loads_fis(text)
    assert [t.name for t in e.inputs[0].terms] == ["a", "c"]


# --------------------------------------------------------------------------- CLI
runner = CliRunner()


def run(*args: str | Path) -> tuple[int, str]:
    result = runner.invoke(app, [str(a) for a in args])
    text = result.output + (getattr(result, "stderr", "") or "")
    if result.exit_code != 0:
        assert isinstance(result.exception, SystemExit), result.exception
        assert "Traceback" not in text
    return result.exit_code, text


@pytest.fixture()
def tiny_fis(tmp_path: Path) -> Path:
    p = tmp_path / "t.fis"
    p.write_text(mamdani("[0 1]", "'trimf',[0 0.5 1]"))
    return p


@pytest.mark.parametrize(("content", "message"), [
    (b"x\n\xff\xfe1\n", "not UTF-8"),
    (b"x\n\"" + b"1" * 200_000 + b"\"\n", "line 2: field larger than field limit"),
    (b"x\n1,2\n", "line 2: 2 cells, expected 1"),
])
def test_bad_points_files_exit_2(tiny_fis: Path, tmp_path: Path, content: bytes,
                                 message: str) -> None:
    points = tmp_path / "p.csv"
    points.write_bytes(content)
    code, text = run("fis", "eval", tiny_fis, "--points", points, "--out", tmp_path / "o.csv")
    assert code == 2 and message in text and str(points) in text, text


def test_bad_system_files_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.fis"
    bad.write_text(mamdani("[-1e308 1e308]", "'trimf',[-1e308 0 1e308]"))
    points = tmp_path / "p.csv"
    points.write_text("x\n0.5\n")
    code, text = run("fis", "eval", bad, "--points", points, "--out", tmp_path / "o.csv")
    assert code == 2 and "bad.fis, line 21" in text


def test_input_name_with_trailing_space_through_the_cli(fis_dir: Path, tmp_path: Path) -> None:
    # corpus file 18's fourth input is 'User ' (MATLAB keeps the space)
    path = fis_dir / "18_flc_4in2out_weights.fis"
    engine = read_fis(path)
    names = [v.name for v in engine.inputs]
    assert names[3] == "User "
    points = tmp_path / "p.csv"
    with points.open("w", newline="") as fh:
        csv.writer(fh).writerows([names, ["20", "50", "40", "1"]])
    out = tmp_path / "o.csv"
    code, text = run("fis", "eval", path, "--points", points, "--out", out)
    assert code == 0, text
    rows = list(csv.reader(out.read_text(encoding="utf-8").splitlines()))
    assert rows[0][:4] == names
    assert [float(v) for v in rows[1][4:]] == list(engine.evaluate(20.0, 50.0, 40.0, 1.0))
