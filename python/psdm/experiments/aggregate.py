"""Many seeds and arenas in one evaluation: the aggregate rows of a results
document, one per (suite, arena, method, start set [, shared length]) over the
seeds it ran (docs/results-format.md, "aggregates")."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from psdm.experiments.stats import wilson

#: Resamples of the between-seed bootstrap, and the seed of its generator (the
#: interval is the same at every run).
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


def seed_bootstrap(successes: Sequence[int], trials: Sequence[int]) -> list[float] | None:
    """The 95% interval of the pooled success rate under resampling the seeds (each
    seed's successes and trials together, with replacement): how much the result
    moves from one set of seeds to another, which the pooled Wilson interval (the
    trials of every seed as independent) does not say. None for a single seed."""
    if len(successes) < 2:
        return None
    k, n = np.asarray(successes, dtype=float), np.asarray(trials, dtype=float)
    pick = np.random.default_rng(BOOTSTRAP_SEED).integers(0, len(k), size=(BOOTSTRAP_RESAMPLES, len(k)))
    rates = k[pick].sum(axis=1) / n[pick].sum(axis=1)
    lo, hi = np.percentile(rates, [2.5, 97.5])
    return [float(lo), float(hi)]


def arena_labels(records: Sequence[dict[str, Any]]) -> dict[str | None, str]:
    """The name each record's arena is shown and filed under, by its content hash:
    the arena's name, or, where different arenas share a name, the name and the
    first 8 hex digits of the hash ("merge (3fa2c1d0)"), so that they are never
    pooled together and their figures never collide. The sweep's generated arenas
    (no single arena: hash None) are "fork arenas"."""
    names: dict[str, set[str]] = {}
    for s in records:
        a = s.get("arena")
        if a:
            names.setdefault(str(a.get("name")), set()).add(_identity(a))
    labels: dict[str | None, str] = {None: "fork arenas"}
    for name, hashes in names.items():
        for h in hashes:
            labels[h] = name if len(hashes) == 1 else f"{name} ({h[:8]})"
    return labels


def _identity(arena: dict[str, Any]) -> str:
    """An arena's content hash; a record written without one is known by its name."""
    return str(arena.get("sha256") or f"name:{arena.get('name')}")


def record_label(record: dict[str, Any], labels: dict[str | None, str]) -> str:
    """A record's arena label (see `arena_labels`)."""
    a = record.get("arena")
    return labels[_identity(a)] if a else labels[None]


def _key(suite: dict[str, Any], row: dict[str, Any], labels: dict[str | None, str]) -> tuple[Any, ...]:
    a = suite.get("arena")
    sha = a.get("sha256") if a else None
    return (
        suite["suite"],
        record_label(suite, labels),
        sha,
        row["method"],
        row["start_set"],
        row.get("shared_length_m"),
    )


def aggregates(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (suite, arena by its content, method, start set, shared length): the seeds, the mean,
    min and max of the per-seed success rates, the pooled successes over the
    seeds with their Wilson interval and their between-seed bootstrap interval
    (`seed_bootstrap`), and the pooled wrong-goal rate."""
    labels = arena_labels(records)
    groups: dict[tuple[Any, ...], list[tuple[int, dict[str, Any]]]] = {}
    for s in records:
        for r in s["results"]:
            groups.setdefault(_key(s, r, labels), []).append((int(s["seed"]), r))
    out = []
    for (suite, arena, sha, method, start_set, length), rows in groups.items():
        rates = [r["success_rate"] for _, r in rows]
        k, n = sum(r["successes"] for _, r in rows), sum(r["n"] for _, r in rows)
        wrong = sum(round(r["wrong_goal_rate"] * r["n"]) for _, r in rows)
        lo, hi = wilson(k, n)
        row: dict[str, Any] = {"suite": suite, "arena": arena, "method": method, "start_set": start_set}
        if sha is not None:
            row["arena_sha256"] = sha
        if length is not None:
            row["shared_length_m"] = length
        out.append(
            row
            | {
                "seeds": [seed for seed, _ in rows],
                "n": n,
                "successes": k,
                "success_rate": k / n if n else 0.0,
                "success_ci95": [lo, hi],
                "success_seed_ci95": seed_bootstrap([r["successes"] for _, r in rows], [r["n"] for _, r in rows]),
                "success_mean": sum(rates) / len(rates),
                "success_min": min(rates),
                "success_max": max(rates),
                "wrong_goal_rate": wrong / n if n else 0.0,
            }
        )
    return out


AGG_HEADER = [
    "suite",
    "arena",
    "start set",
    "method",
    "seeds",
    "pooled success [95% CI]",
    "between seeds [95%]",
    "mean",
    "min-max",
    "wrong goal",
]


def aggregate_rows(aggs: Sequence[dict[str, Any]]) -> list[list[str]]:
    """The printed and the markdown table of the aggregates."""

    def pct(x: float) -> str:
        return f"{100 * x:.0f}%"

    rows = []
    for a in aggs:
        lo, hi = a["success_ci95"]
        boot = a.get("success_seed_ci95")
        seeds = a["seeds"]
        run = len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1))
        span = f"{seeds[0]}-{seeds[-1]}" if run else ",".join(map(str, seeds))
        rows.append(
            [
                a["suite"],
                a["arena"],
                (f"L={a['shared_length_m']:g} " if "shared_length_m" in a else "") + a["start_set"],
                a["method"],
                span,
                f"{pct(a['success_rate'])} [{pct(lo)}, {pct(hi)}]",
                "-" if boot is None else f"[{pct(boot[0])}, {pct(boot[1])}]",
                pct(a["success_mean"]),
                f"{pct(a['success_min'])}-{pct(a['success_max'])}",
                pct(a["wrong_goal_rate"]),
            ]
        )
    return rows
