"""Names a user wrote never become paths: `psdm.filenames.file_stem` and the
figures of a many-arena eval whose arenas are named like paths."""

from __future__ import annotations

import json
import re
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st
from typer.testing import CliRunner

from psdm.experiments.suites import builtin_arena
from psdm.filenames import MAX_STEM, file_stem
from psdm_cli.main import app

SAFE = re.compile(r"[A-Za-z0-9._-]+")


@given(st.text(max_size=400))
def test_a_stem_is_one_safe_bounded_component(name):
    stem = file_stem(name)
    assert SAFE.fullmatch(stem) and len(stem) <= MAX_STEM + 9
    assert stem not in (".", "..") and not stem.startswith(".")


@given(st.text(max_size=80), st.text(max_size=80))
def test_different_names_give_different_stems(a, b):
    if a != b:
        assert file_stem(a) != file_stem(b)


def test_a_safe_name_is_kept():
    assert file_stem("aliasing") == "aliasing" and file_stem("fork-0.5m") == "fork-0.5m"


def test_arenas_named_like_paths_write_inside_the_output(tmp_path):
    base = Path(builtin_arena("homing")).read_text()
    names = ["/../../escaped", "a/b", "x" * 300]
    paths = []
    for i, n in enumerate(names):
        p = tmp_path / f"a{i}.toml"
        p.write_text(re.sub(r'^name = ".*"$', f"name = {json.dumps(n)}", base, count=1, flags=re.M))
        paths.append(p)
    out = tmp_path / "deep" / "out"
    args = ["eval", "--suite", "one-one", "--trials", "1", "--methods", "nearest-neighbour", "--demos-per-route", "1"]
    for p in paths:
        args += ["--arena", str(p)]
    r = CliRunner().invoke(app, [*args, "-o", str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    written = {p.relative_to(tmp_path) for p in tmp_path.rglob("*") if p.is_file() and p.suffix == ".svg"}
    assert written and all(p.parts[:2] == ("deep", "out") and len(p.parts) == 3 for p in written), written
    doc = json.loads((out / "results.json").read_text())
    assert sorted(doc["figures"]) == sorted(p.name for p in (out).glob("*.svg"))
    assert not (tmp_path / "escaped").exists() and not list(tmp_path.glob("*escaped*"))


def test_different_arenas_that_share_a_name_are_not_pooled(tmp_path):
    base = Path(builtin_arena("homing")).read_text()
    a, b = tmp_path / "a.toml", tmp_path / "b.toml"
    a.write_text(base)
    b.write_text(base.replace("[light]", "[light]\nintensity = 1.5", 1))
    out = tmp_path / "out"
    args = ["eval", "--suite", "one-one", "--trials", "1", "--methods", "nearest-neighbour", "--demos-per-route", "1"]
    r = CliRunner().invoke(app, [*args, "--arena", str(a), "--arena", str(b), "-o", str(out), "--quiet"])
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "results.json").read_text())
    aggs = doc["aggregates"]
    assert len(aggs) == 2 and len({g["arena_sha256"] for g in aggs}) == 2 and len({g["arena"] for g in aggs}) == 2
    assert all(g["seeds"] == [0] and g["n"] == 1 for g in aggs)
    charts = sorted(p.name for p in out.glob("*over-seeds.svg"))
    assert len(charts) == 2, charts
