"""Many seeds and arenas in one `psdm eval`, their aggregates, and the cache of
trained navigators: a second eval with other --trials loads instead of training,
gives the same results, and a corrupt entry is retrained with a warning."""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import jsonschema
import pytest

import psdm
from psdm.experiments.aggregate import aggregates
from psdm.experiments.cache import NavigatorCache, using
from psdm.experiments.stats import wilson
from psdm.experiments.suites import builtin_arena, run_suite
from psdm_cli.flags import parse_seeds

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = psdm.results_schema()
SMALL = ROOT / "tests" / "data" / "small.toml"
FAST = ["--methods", "self-organizing,nearest-neighbour", "--demos-per-route", "2", "--trials", "3"]


def psdm_cli(*args: object, env: dict | None = None) -> subprocess.CompletedProcess:
    """The command line, in the caller's environment with `env` on top; a value of
    None removes that variable (the user's own PSDM_CACHE_DIR, say)."""
    e = dict(os.environ) | (env or {})
    e = {k: v for k, v in e.items() if v is not None}
    return subprocess.run([sys.executable, "-m", "psdm_cli", *map(str, args)], capture_output=True, text=True, env=e)


def _strip(d):
    """A results document without what differs from run to run: timings, the
    command, the cache's counts."""
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if "secs" not in k and k not in ("command", "cache")}
    if isinstance(d, list):
        return [_strip(x) for x in d]
    return d


def test_seeds_parse_as_ranges_and_lists():
    assert parse_seeds("0-4") == [0, 1, 2, 3, 4]
    assert parse_seeds("7") == [7]
    assert parse_seeds("0-2,9,1") == [0, 1, 2, 9]
    for bad in ("4-1", "x", "-1", "", "1-"):
        with pytest.raises(psdm.ParameterError, match="--seeds"):
            parse_seeds(bad)


def test_one_eval_over_seeds_and_arenas_is_each_run_and_their_aggregate(tmp_path):
    other = tmp_path / "other.toml"
    other.write_text(SMALL.read_text().replace('name = "small"', 'name = "other"'))
    out = tmp_path / "many"
    r = psdm_cli(
        "eval",
        "--suite",
        "aliasing",
        "--seeds",
        "0-1",
        "--arena",
        SMALL,
        "--arena",
        other,
        *FAST,
        "-o",
        out,
        "--no-cache",
    )
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "results.json").read_text())
    jsonschema.validate(doc, SCHEMA)
    assert [(s["arena"]["name"], s["seed"]) for s in doc["suites"]] == [
        ("small", 0),
        ("small", 1),
        ("other", 0),
        ("other", 1),
    ]
    # Each record is the single run of its seed and arena.
    alone = psdm_cli(
        "eval", "--suite", "aliasing", "--seed", "1", "--arena", SMALL, *FAST, "-o", tmp_path / "one", "--no-cache"
    )
    assert alone.returncode == 0, alone.stderr
    one = json.loads((tmp_path / "one" / "results.json").read_text())["suites"][0]
    assert _strip(doc["suites"][1]) == _strip(one)
    # The aggregates pool the seeds, per arena, method and start set.
    assert len(doc["aggregates"]) == 2 * 2  # arenas x methods (one start set)
    for a in doc["aggregates"]:
        rows = [
            r
            for s in doc["suites"]
            if s["arena"]["name"] == a["arena"]
            for r in s["results"]
            if r["method"] == a["method"]
        ]
        assert a["seeds"] == [0, 1] and a["n"] == sum(r["n"] for r in rows)
        assert a["successes"] == sum(r["successes"] for r in rows)
        assert a["success_ci95"] == list(wilson(a["successes"], a["n"]))
        assert a["success_min"] == min(r["success_rate"] for r in rows)
    assert "over seeds and arenas" in r.stdout and "Over seeds and arenas" in (out / "summary.md").read_text()
    assert {"aliasing-small-over-seeds.svg", "aliasing-other-over-seeds.svg"} <= set(doc["figures"])
    assert all((out / f).exists() for f in doc["figures"])


def test_a_second_eval_loads_the_navigators_and_gives_the_same_results(tmp_path):
    cache = tmp_path / "cache"
    first = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "a", "--cache", cache)
    assert first.returncode == 0, first.stderr
    assert "0 trained navigators from the cache, 2 trained" in first.stdout
    entries = sorted(cache.rglob("*.psdm"))
    assert len(entries) == 2
    again = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "b", "--cache", cache)
    assert again.returncode == 0 and "2 trained navigators from the cache, 0 trained" in again.stdout
    a, b = (json.loads((tmp_path / d / "results.json").read_text()) for d in ("a", "b"))
    assert _strip(a) == _strip(b) and b["cache"]["hits"] == 2
    # Other --trials: the same navigators, loaded.
    more = psdm_cli(
        "eval", "--suite", "aliasing", "--arena", SMALL, *FAST[:-1], "5", "-o", tmp_path / "c", "--cache", cache
    )
    assert "2 trained navigators from the cache" in more.stdout
    # Another seed or another method is another key.
    seed1 = psdm_cli(
        "eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "--seed", "1", "-o", tmp_path / "d", "--cache", cache
    )
    assert "0 trained navigators from the cache, 2 trained" in seed1.stdout
    # A corrupt entry: a warning, trained again, the same results.
    for e in entries:
        e.write_bytes(e.read_bytes()[:100])
    bad = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "e", "--cache", cache)
    assert bad.returncode == 0, bad.stderr
    assert "CacheWarning" in bad.stderr and "training again" in bad.stderr
    assert _strip(json.loads((tmp_path / "e" / "results.json").read_text())) == _strip(a)
    assert all(psdm.Navigator.load(e) for e in entries)  # rewritten whole
    # A misplaced entry (one method's file at the other's key): refused, trained again.
    entries[0].write_bytes(entries[1].read_bytes())
    moved = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "f", "--cache", cache)
    assert moved.returncode == 0 and "stored under key" in moved.stderr, moved.stderr
    assert "1 trained navigators from the cache, 1 trained" in moved.stdout
    assert _strip(json.loads((tmp_path / "f" / "results.json").read_text())) == _strip(a)


def test_no_cache_trains_afresh_and_the_default_lives_in_the_users_cache(tmp_path):
    env = {"PSDM_CACHE": "", "PSDM_CACHE_DIR": None, "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "a", env=env)
    assert r.returncode == 0, r.stderr
    assert len(list((tmp_path / "xdg" / "psdm" / "navigators").rglob("*.psdm"))) == 2
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "b", "--no-cache", env=env)
    assert "from the cache" not in r.stdout
    assert json.loads((tmp_path / "b" / "results.json").read_text())["cache"] is None
    r = psdm_cli("eval", "--suite", "aliasing", "--no-cache", "--cache", tmp_path, "-o", tmp_path / "c")
    assert r.returncode == 2 and "cannot go together" in r.stderr


def test_the_cache_key_follows_the_code_and_the_data(tmp_path):
    cache = NavigatorCache(tmp_path)
    base = dict(arena="a", seed=0, demos="d", method={"name": "m"}, training={"epochs": 1})
    k = cache.key(**base)
    assert k == cache.key(**base)
    for change in (
        dict(seed=1),
        dict(demos="e"),
        dict(method={"name": "n"}),
        dict(training={"epochs": 2}),
        dict(arena="b"),
    ):
        assert cache.key(**(base | change)) != k
    with using(cache):
        record = run_suite("aliasing", arena=SMALL, trials=2, protocol=_fast())
    assert cache.misses == len(record["methods"]) and cache.hits == 0
    assert builtin_arena("aliasing").exists()


def _fast():
    from dataclasses import replace

    from psdm.experiments import PROTOCOL

    return replace(PROTOCOL, methods=("self-organizing",), demos_per_route=2)


def test_aggregates_of_one_record_are_its_rows():
    rec = {
        "suite": "aliasing",
        "seed": 3,
        "arena": {"name": "x"},
        "results": [
            {
                "method": "m",
                "start_set": "route-starts",
                "n": 10,
                "successes": 7,
                "success_rate": 0.7,
                "wrong_goal_rate": 0.2,
            }
        ],
    }
    (a,) = aggregates([rec])
    assert a["seeds"] == [3] and a["success_rate"] == a["success_mean"] == a["success_min"] == 0.7
    assert a["wrong_goal_rate"] == pytest.approx(0.2)


def test_a_cache_that_cannot_be_written_warns_and_the_eval_goes_on(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "a", "--cache", blocked / "c")
    assert r.returncode == 0, r.stderr
    assert "cannot be written" in r.stderr and (tmp_path / "a" / "results.json").exists()


def test_warnings_print_as_one_line(tmp_path):
    cache = tmp_path / "cache"
    assert (
        psdm_cli(
            "eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "a", "--cache", cache
        ).returncode
        == 0
    )
    for e in cache.rglob("*.psdm"):
        e.write_bytes(b"not a model file")
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "b", "--cache", cache)
    assert r.returncode == 0, r.stderr
    # Beside the cache's line and the progress lines (no terminal here), only one-line warnings.
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert lines[0] == f"cache: {cache} (--no-cache trains afresh)"
    warnings = [x for x in lines[1:] if not x.startswith("psdm eval: ")]
    assert warnings and all(x.startswith("psdm: warning: CacheWarning: cache entry ") for x in warnings), r.stderr


def test_temporaries_of_killed_writers_are_removed_once_stale(tmp_path):
    cache = NavigatorCache(tmp_path)
    nav = psdm.Navigator.load(_one_model(tmp_path))
    key = "ab" + "0" * 62
    d = cache.path(key).parent
    d.mkdir(parents=True)
    stale, fresh = d / f".{key}.psdm.tmp-123-0", d / f".{key}.psdm.tmp-124-0"
    stale.write_bytes(b"half a model")
    fresh.write_bytes(b"being written now")
    old = time.time() - 2 * 3600
    os.utime(stale, (old, old))
    cache.store(key, nav, {"name": "m"})
    assert not stale.exists() and fresh.exists() and cache.path(key).exists()


def _one_model(tmp_path):
    path = tmp_path / "m.psdm"
    r = psdm_cli(
        "train", SMALL, "-o", path, "--memory", "self-organizing", "--locations", "16", "--demos-per-route", "1"
    )
    assert r.returncode == 0, r.stderr
    return path


def test_psdm_cache_is_off_or_an_error_and_eval_says_where_its_cache_is(tmp_path):
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "a", env={"PSDM_CACHE": "/x"})
    assert r.returncode == 2 and "PSDM_CACHE='/x'" in r.stderr and "PSDM_CACHE_DIR" in r.stderr
    cache = tmp_path / "c"
    r = psdm_cli("eval", "--suite", "aliasing", "--arena", SMALL, *FAST, "-o", tmp_path / "b", "--cache", cache)
    assert r.returncode == 0 and f"(cache: {cache})" in r.stdout, r.stdout


def test_the_between_seed_bootstrap_against_its_exact_distribution():
    from psdm.experiments.aggregate import seed_bootstrap

    assert seed_bootstrap([7], [10]) is None
    assert seed_bootstrap([3, 3, 3], [10, 10, 10]) == [0.3, 0.3]
    # Two seeds at 0% and 100%: a resample is 0 (1/4), 1/2 (1/2) or 1 (1/4).
    assert seed_bootstrap([0, 10], [10, 10]) == [0.0, 1.0]
    # Three seeds: the 27 equally likely resamples give the pooled rate exactly;
    # 2,000 draws put the percentiles within one step of the exact quantiles.
    k, n = [2, 5, 9], [10, 10, 10]
    exact = sorted(sum(k[i] for i in c) / 30 for c in itertools.product(range(3), repeat=3))
    lo, hi = seed_bootstrap(k, n)
    assert exact[0] <= lo <= exact[2] and exact[-3] <= hi <= exact[-1]
