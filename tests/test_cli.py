"""The command line end to end on a small arena, and every error path: one line on
stderr, exit status 2, no output file."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import numpy as np
import pytest

import psdm
from psdm.experiments.methods import methods_for
from psdm.runs import train_navigator

ROOT = Path(__file__).resolve().parents[1]
SMALL = ROOT / "tests" / "data" / "small.toml"
SCHEMA = psdm.results_schema()
FAST = ["--locations", "64", "--epochs", "1", "--demos-per-route", "1"]


def run(*args: str | Path, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, check=False, cwd=cwd
    )


def assert_fails(r: subprocess.CompletedProcess[str], *fragments: str) -> None:
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("psdm: error: "), r.stderr
    assert "Traceback" not in r.stderr
    for f in fragments:
        assert f in lines[0], (f, lines[0])


def test_version_help_info():
    r = run("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"psdm {psdm.__version__}"
    r = run("--help")
    assert r.returncode == 0
    for cmd in ("record", "train", "navigate", "eval", "show", "info"):
        assert cmd in r.stdout
    r = run("info", "--json")
    info = json.loads(r.stdout)
    assert info["format_version"] == psdm.FORMAT_VERSION and info["memory_defaults"] == psdm.DEFAULTS
    r = run("eval", "--help")
    assert "--suite" in r.stdout and "--trials" in r.stdout


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_record(tmp_path, suffix):
    out = tmp_path / f"up{suffix}"
    # Seed 3's noisy drive grazes the goal and circles (reached_goal false); 4 drives in.
    r = run("record", SMALL, "--route", "up", "--seed", "4", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["reached_goal"] is True
    demo = psdm.load_log(out)
    assert demo == psdm.Arena.load(SMALL).record("up", noise=True, seed=4)


def test_record_errors(tmp_path):
    assert_fails(run("record", SMALL, "--route", "up", "-o", tmp_path / "x.txt"), "x.txt", ".csv or .npz")
    assert_fails(run("record", SMALL, "--route", "nope", "-o", tmp_path / "x.csv"), "'nope' is not a route")
    assert_fails(run("record", tmp_path / "missing.toml", "--route", "up", "-o", tmp_path / "x.csv"), "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL.read_text().replace("grey = 0.5", "grey = 7.0"))
    assert_fails(run("record", bad, "--route", "up", "-o", tmp_path / "x.csv"), "bad.toml", "floor.grey")
    assert not list(tmp_path.glob("x.*"))


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("model") / "model.psdm"
    r = run("train", SMALL, "-o", path, "--memory", "predictive", "--history", "4", *FAST, "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["demonstrations"] == 2 and summary["temperature"] == psdm.DEFAULTS["temperature_end"]
    assert summary["training_error"] >= 0
    return path


def test_train_from_arena_and_from_logs(tmp_path, model):
    nav = psdm.Navigator.load(model)
    assert isinstance(nav.memory, psdm.PredictiveSDM) and nav.memory.history == 4
    meta = psdm.Navigator.load_metadata(model)
    assert meta["trained_on"]["routes"] == ["across", "up"]
    log = tmp_path / "up.csv"
    assert run("record", SMALL, "--route", "up", "-o", log).returncode == 0
    out = tmp_path / "so.psdm"
    r = run(
        "train", "--log", log, "-o", out, "--memory", "self-organizing", *FAST[:4]
    )  # no --demos-per-route: no teacher
    assert r.returncode == 0, r.stderr
    assert "trained self-organizing on 1 demonstrations" in r.stdout
    assert isinstance(psdm.Navigator.load(out).memory, psdm.SelfOrganizingSDM)
    nn = tmp_path / "nn.psdm"
    nn_fast = ["--epochs", "1", "--demos-per-route", "1"]  # the lookup table has no --locations
    assert run("train", SMALL, "-o", nn, "--memory", "nearest-neighbour", *nn_fast).returncode == 0
    assert isinstance(psdm.Navigator.load(nn).memory, psdm.NearestNeighbour)


def test_train_errors(tmp_path):
    out = tmp_path / "m.psdm"
    assert_fails(run("train", "-o", out), "give one of an ARENA, --log")
    assert_fails(run("train", SMALL, "--log", SMALL, "-o", out), "give one of an ARENA")
    assert_fails(run("train", "--bag", tmp_path / "bag", "--perception-topic", "/p", "-o", out), "--motor-topic")
    assert_fails(run("train", SMALL, "--motor-topic", "/m", "-o", out), "go with --bag")
    assert_fails(run("train", SMALL, "--routes", "up,zz", "-o", out), "'zz' is not a route")
    assert_fails(run("train", SMALL, "--memory", "kanerva", "-o", out), "kanerva", "continuous")
    assert_fails(run("train", SMALL, "--memory", "lstm", "-o", out), "memory 'lstm'")
    assert_fails(run("train", SMALL, "--beta", "1.5", "-o", out), "beta = 1.5")
    assert_fails(run("train", SMALL, "--gamma", "0.5,x", "-o", out), "gamma")
    # An option the memory does not use is an error, not silently ignored.
    nn = ["--memory", "nearest-neighbour", "-o", out]
    assert_fails(run("train", SMALL, *nn, "--locations", "64"), "--locations = 64: not used by the nearest-neighbour")
    assert_fails(run("train", SMALL, *nn, "--beta", "0.5"), "--beta = 0.5: not used by the nearest-neighbour")
    so = ["--memory", "self-organizing", "-o", out]
    assert_fails(run("train", SMALL, *so, "--history", "4"), "--history = 4: not used by the self-organizing")
    assert_fails(run("train", SMALL, *so, "--gamma", "learned"), "--gamma = learned: not used by the self-organizing")
    nan_log = tmp_path / "nan.csv"
    text = psdm.Arena.load(SMALL).record("up").to_csv().splitlines()
    fields = text[2].split(",")
    fields[6] = "nan"
    text[2] = ",".join(fields)
    nan_log.write_text("\n".join(text))
    assert_fails(run("train", "--log", nan_log, "-o", out), "nan.csv", "not finite")
    assert not out.exists()


def test_navigate_and_show(tmp_path, model):
    start = ",".join(f"{v:.4f}" for v in psdm.Arena.load(SMALL).start_pose("up"))
    out, svg = tmp_path / "run.json", tmp_path / "run.svg"
    r = run("navigate", model, SMALL, "--start", start, "--goal", "up", "-o", out, "--svg", svg, "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert doc["kind"] == "run" and doc["goal"] == "up"
    assert json.loads(r.stdout) == doc["metrics"]
    poses = np.array(doc["trajectory"]["poses"])
    assert poses.shape == (doc["metrics"]["steps"] + 1, 3)
    assert len(doc["trajectory"]["behaviours"]) == doc["metrics"]["steps"]
    assert ET.parse(svg).getroot().tag.endswith("svg")
    fig = tmp_path / "again.svg"
    assert run("show", out, "-o", fig).returncode == 0
    assert ET.parse(fig).getroot().tag.endswith("svg")


def test_navigate_errors(tmp_path, model):
    out = tmp_path / "run.json"
    assert_fails(run("navigate", model, SMALL, "--start", "4.5,1.2,0", "-o", out), "inside a wall or an obstacle")
    assert_fails(run("navigate", model, SMALL, "--start", "1,2", "-o", out), "--start", "x,y,heading")
    assert_fails(run("navigate", tmp_path / "none.psdm", SMALL, "--start", "1,1,0", "-o", out), "none.psdm")
    assert_fails(run("navigate", model, SMALL, "--start", "1,1,0", "--goal", "zz", "-o", out), "'zz' is not a route")
    # A model of the wrong dimension for the robot: the error names both layouts.
    mem = psdm.PredictiveSDM(locations=8, input_dim=5, output_dim=2, history=1)
    mem.fit(np.random.default_rng(0).normal(size=(20, 5)), np.zeros((20, 2)))
    scal = {"center": [0.0] * 5, "scale": [1.0] * 5}
    wrong = tmp_path / "wrong.psdm"
    mem.save(wrong, metadata={"navigator": {"perception": scal, "motor": {"center": [0, 0], "scale": [1, 1]}}})
    r = run("navigate", wrong, SMALL, "--start", "1,1,0", "-o", out)
    assert_fails(r, "trained on perceptions perception[5]", "perceives photo[6] tilted[6] ir[4]")
    # A memory whose input_dim disagrees with its scalers is refused when it loads.
    scal = {"center": [0.0] * 16, "scale": [1.0] * 16}
    mem.save(wrong, metadata={"navigator": {"perception": scal, "motor": {"center": [0, 0], "scale": [1, 1]}}})
    assert_fails(run("navigate", wrong, SMALL, "--start", "1,1,0", "-o", out), "input_dim is 5", "16 values")
    plain = tmp_path / "plain.psdm"
    psdm.PredictiveSDM(locations=8, history=1).save(plain)
    assert_fails(run("navigate", plain, SMALL, "--start", "1,1,0", "-o", out), "without navigator scalers")
    garbage = tmp_path / "garbage.psdm"
    garbage.write_bytes(b"\x00" * 40)
    assert_fails(run("navigate", garbage, SMALL, "--start", "1,1,0", "-o", out), "garbage.psdm")
    assert not out.exists()


def test_eval_on_a_users_arena(tmp_path):
    out = tmp_path / "res"
    r = run("eval", "--suite", "aliasing", "--arena", SMALL, "--trials", "2", "--seed", "1", "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    (suite,) = doc["suites"]
    assert suite["suite"] == "aliasing" and suite["arena"]["name"] == "small"
    names = {m["name"] for m in suite["methods"]}
    assert {"nearest-neighbour", "self-organizing", "predictive-h16-learned"} <= names
    assert all(row["n"] == 4 for row in suite["results"])  # 2 routes x 2 trials
    assert (out / "summary.md").read_text().startswith("# psdm results")
    for name in doc["figures"]:
        assert ET.parse(out / name).getroot().tag.endswith("svg")
    printed = json.loads(r.stdout)
    assert {row["method"] for row in printed["results"]} == names
    fig = tmp_path / "fig.svg"
    assert run("show", out / "results.json", "-o", fig, "--method", "self-organizing").returncode == 0
    assert ET.parse(fig).getroot().tag.endswith("svg")
    assert_fails(run("show", out / "results.json", "-o", fig, "--method", "zz"), "--method 'zz'")


def test_eval_homing_on_a_users_arena(tmp_path):
    out = tmp_path / "res"
    r = run("eval", "--suite", "homing", "--arena", SMALL, "--trials", "2", "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""
    doc = json.loads((out / "results.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    sets = {row["start_set"] for row in doc["suites"][0]["results"]}
    assert sets == {"near-route", "anywhere"}


def test_eval_protocol_overrides(tmp_path):
    out = tmp_path / "res"
    args = ["--methods", "self-organizing,nearest-neighbour-ctx", "--demos-per-route", "2", "--locations", "64"]
    r = run("eval", "--suite", "aliasing", "--arena", SMALL, "--trials", "1", *args, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    (suite,) = doc["suites"]
    assert [m["name"] for m in suite["methods"]] == ["self-organizing", "nearest-neighbour-ctx"]
    assert suite["protocol"]["locations"] == 64 and suite["protocol"]["demos_per_route"] == 2
    assert suite["training"]["demonstrations"] == 2 * 2  # 2 routes x 2 recordings
    assert doc["command"].endswith("--demos-per-route 2 --locations 64 --methods self-organizing,nearest-neighbour-ctx")
    # Provenance: every argument that decides the results, and the trial count that ran.
    assert f"--arena {SMALL} --trials 1 --seed 0 " in doc["command"]
    assert suite["protocol"]["aliasing_trials_per_route"] == 1 and suite["protocol"]["homing_trials"] == 1
    # The success chart (issue 15): written by eval, redrawn by show --chart.
    assert "aliasing-success.svg" in doc["figures"] and (out / "aliasing-success.svg").exists()
    chart = tmp_path / "chart.svg"
    r = run("show", out / "results.json", "--chart", "-o", chart, "-q")
    assert r.returncode == 0, r.stderr
    bars = [e for e in ET.parse(chart).getroot().iter() if e.get("class") == "success"]
    assert len(bars) == len(suite["results"])


def test_eval_errors(tmp_path):
    out = tmp_path / "res"
    assert_fails(run("eval", "--suite", "bogus", "-o", out), "--suite 'bogus'")
    assert_fails(run("eval", "--arena", tmp_path / "none.toml", "-o", out), "none.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 'x'\n[arena]\nsize = [1.0]\n")
    assert_fails(run("eval", "--arena", bad, "-o", out), "bad.toml")
    assert_fails(run("eval", "--trials", "0", "-o", out), "--trials 0")
    assert_fails(run("eval", "--jobs", "0", "-o", out), "--jobs 0")
    assert_fails(run("eval", "--methods", "self-organizing,zz", "-o", out), "--methods: 'zz' is not a method")
    assert_fails(run("eval", "--methods", ",", "-o", out), "--methods: expected at least one")
    assert_fails(run("eval", "--locations", "0", "-o", out), "--locations 0")
    assert_fails(run("eval", "--demos-per-route", "0", "-o", out), "--demos-per-route 0")
    no_home = tmp_path / "nohome.toml"
    no_home.write_text(SMALL.read_text().split("[home]")[0])
    assert_fails(run("eval", "--suite", "homing", "--arena", no_home, "-o", out), "needs a [home]")
    assert not out.exists()
    garbage = tmp_path / "g.json"
    garbage.write_text("{not json")
    assert_fails(run("show", garbage, "-o", tmp_path / "x.svg"), "not JSON")
    other = tmp_path / "o.json"
    other.write_text("{}")
    assert_fails(run("show", other, "-o", tmp_path / "x.svg"), "not a psdm run.json or results.json")


COMMANDS = ("info", "record", "train", "navigate", "eval", "show")


def test_every_command_has_quiet_and_json_and_no_bool_metavar():
    """Issue 13 item 9: the README's promise; flags take no value, so no <bool>."""
    for cmd in COMMANDS:
        r = run(cmd, "--help")
        assert r.returncode == 0, r.stderr
        assert "--quiet" in r.stdout and "--json" in r.stdout, cmd
        assert "<bool>" not in r.stdout, cmd


def test_info_lists_the_method_names_and_is_quiet_on_request():
    r = run("info")
    names = [m.name for m in methods_for()]
    assert all(f"  {n}\n" in r.stdout for n in names)
    assert "= all" not in r.stdout
    assert json.loads(run("info", "--json").stdout)["methods"] == names
    q = run("info", "--quiet")
    assert q.returncode == 0 and q.stdout == ""


def test_show_reports_what_it_wrote(tmp_path):
    model = tmp_path / "m.psdm"
    r = run("train", SMALL, "-o", model, "--memory", "self-organizing", "--locations", "32", "--demos-per-route", "1")
    assert r.returncode == 0, r.stderr
    doc = tmp_path / "run.json"
    r = run("navigate", model, SMALL, "--start", "0.8,0.8,0.8", "-o", doc, "--quiet")
    assert r.returncode == 0, r.stderr
    svg = tmp_path / "run.svg"
    r = run("show", doc, "-o", svg, "--json")
    assert r.returncode == 0 and json.loads(r.stdout) | {} == {
        "output": str(svg),
        "rerun": None,
        "html": None,
        "source": str(doc),
        "kind": "run",
        "suite": None,
        "method": None,
    }
    assert run("show", doc, "-o", svg, "--quiet").stdout == ""
    assert f"wrote {svg}" in run("show", doc, "-o", svg).stdout
    assert_fails(run("show", doc, "-o", tmp_path / "c.svg", "--chart"), "--chart: a run.json has no success chart")


def test_train_and_eval_name_their_phases(tmp_path):
    """train reports recording, training and measuring; eval labels its first phase."""
    seen: list[str] = []
    train_navigator(
        tmp_path / "m.psdm",
        arena=SMALL,
        memory="self-organizing",
        locations=16,
        demos_per_route=1,
        progress=seen.append,
    )
    assert [s.split(" ")[0] for s in seen] == ["recording", "training", "measuring"]
    assert "1 demonstration(s) per route" in seen[0] and "steps" in seen[1]
    events: list[tuple[str, int]] = []
    protocol = psdm.experiments.protocol.PROTOCOL
    small = dataclasses.replace(protocol, methods=("self-organizing",), demos_per_route=1, aliasing_trials_per_route=1)
    psdm.experiments.run_suite(
        "aliasing", arena=SMALL, seed=0, protocol=small, progress=lambda d, k: events.append((d, k))
    )
    assert events[0] == ("recording demonstrations", 0)
    assert events[1] == ("training 1 methods", 0)
    assert events[2] == ("trained 1 of 1 methods (self-organizing)", 0)
    assert all(k > 0 and d == "trials of self-organizing" for d, k in events[3:])


def test_navigate_without_a_goal_on_an_arena_without_home_takes_the_nearest_route(tmp_path, model):
    no_home = tmp_path / "no_home.toml"
    text = SMALL.read_text()
    no_home.write_text(text[: text.index("[home]")] if "[home]" in text else text)
    x, y, _ = psdm.Arena.load(no_home).start_pose("across")
    out = tmp_path / "run.json"
    r = run("navigate", model, no_home, "--start", f"{x + 0.05},{y},0", "--max-steps", "30", "-o", out)
    assert r.returncode == 0, r.stderr
    assert "going to route 'across', whose start is nearest" in r.stdout and f"wrote {out}" in r.stdout
    doc = json.loads(out.read_text())
    assert doc["goal"] == "across" and "nearest" in doc["goal_chosen"]


def test_help_keeps_the_bracketed_defaults():
    # Rich took "[SDMs; default: 0.05]" for markup and dropped it, leaving stray spaces.
    for cmd, want in (("train", "default: 0.05]"), ("eval", "[default: 12]")):
        r = run(cmd, "--help")
        assert r.returncode == 0 and want in " ".join(r.stdout.split()), r.stdout
