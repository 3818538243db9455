"""Results on disk: results.json (docs/results-format.md), summary.md and SVG figures."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import drawsvg as dw
import numpy as np

import psdm
from psdm.atomic import write_atomic
from psdm.documents import generates_arenas
from psdm.experiments.aggregate import AGG_HEADER, aggregate_rows, aggregates, arena_labels, record_label
from psdm.experiments.charts import success_chart
from psdm.filenames import file_stem
from psdm.jsonout import dumps
from psdm.render import render_arena, save_svg

#: 2: many seeds and arenas in one document, and their "aggregates".
SCHEMA_VERSION = 2


def results_document(
    suites: Sequence[dict[str, Any]],
    *,
    command: str,
    elapsed_secs: float | None = None,
    cache: dict[str, Any] | None = None,
    executor: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """One record per (suite, arena, seed) that ran, and the aggregates over seeds:
    results.json but its figures, which `write_results` adds. `elapsed_secs`
    defaults to the records' own sum, `executor` to the local one; `cache` is
    None (no navigator cache) or its dir, hits and misses."""
    return {
        "schema_version": SCHEMA_VERSION,
        "psdm_version": psdm.__version__,
        "command": command,
        "suites": list(suites),
        "aggregates": aggregates(suites),
        "elapsed_secs": sum(s["elapsed_secs"] for s in suites) if elapsed_secs is None else elapsed_secs,
        "cache": cache,
        "executor": {"name": "local"} if executor is None else executor,
    }


def several(doc: dict[str, Any]) -> bool:
    """Whether the document holds more than one record of some suite (seeds or arenas)."""
    names = [s["suite"] for s in doc["suites"]]
    return len(names) != len(set(names))


def _pct(x: float) -> str:
    return f"{100 * x:.0f}%"


def table_rows(suite: dict[str, Any]) -> list[list[str]]:
    """One row per method and start set (the printed and the markdown table); a
    method told the goal (its name ends in "-goal", as in every record, the sweep's
    too, which lists no methods) is marked so."""
    rows = []
    for r in suite["results"]:
        lo, hi = r["success_ci95"]
        t = r["mean_time_to_goal_secs"]
        rows.append(
            [
                (f"L={r['shared_length_m']:g} " if "shared_length_m" in r else "") + r["start_set"],
                r["method"] + (" (told the goal)" if r["method"].endswith(("-goal", "-graph")) else ""),
                f"{_pct(r['success_rate'])} [{_pct(lo)}, {_pct(hi)}]",
                _pct(r["wrong_goal_rate"]),
                "-" if t is None else f"{t:.1f}",
                f"{r['collisions_per_trial']:.2f}",
                _pct(r["avoidance_share"]),
                f"{r['spl']:.2f}",
            ]
        )
    return rows


HEADER = [
    "start set",
    "method",
    "success [95% CI]",
    "wrong goal",
    "time (s)",
    "collisions",
    "avoid",
    "SPL",
]


def markdown(doc: dict[str, Any]) -> str:
    out = [f"# psdm results\n\n`{doc['command']}` (psdm {doc['psdm_version']})\n"]
    for s in doc["suites"]:
        arena = s.get("arena", {}).get("name", "generated fork arenas")
        out.append(f"\n## {s['suite']} ({arena}, seed {s['seed']}, {s['elapsed_secs']:.0f} s)\n")
        out.append("| " + " | ".join(HEADER) + " |")
        out.append("|" + "---|" * len(HEADER))
        out.extend("| " + " | ".join(r) + " |" for r in table_rows(s))
        if s.get("per_route"):
            out.append("\nWhere each route's trials ended (goal reached or outcome):\n")
            out.append("| method | start set | route | reached |")
            out.append("|---|---|---|---|")
            for pr in s["per_route"]:
                reached = ", ".join(f"{k}: {v}" for k, v in sorted(pr["reached"].items()))
                # Records written before the told start sets had only route starts.
                out.append(f"| {pr['method']} | {pr.get('start_set', 'route-starts')} | {pr['route']} | {reached} |")
    if several(doc):
        out.append("\n## Over seeds and arenas\n")
        out.append("Pooled: the successes of every seed over all their trials, with the Wilson interval.\n")
        out.append("| " + " | ".join(AGG_HEADER) + " |")
        out.append("|" + "---|" * len(AGG_HEADER))
        out.extend("| " + " | ".join(r) + " |" for r in aggregate_rows(doc["aggregates"]))
    return "\n".join(out) + "\n"


def figures(doc: dict[str, Any], out_dir: Path, names: list[str] | None = None) -> list[str]:
    """Per suite, the success chart (the sweep: its plot of success against L), and
    per method the arena with the kept trajectories. Each name is appended to
    `names` as soon as its file is written (so a caller knows what to remove if a
    later one fails); returns the list."""
    names = [] if names is None else names
    many = several(doc)
    labels = arena_labels(doc["suites"])
    for s in doc["suites"]:
        # With several records of a suite (seeds, arenas), each record's figures
        # carry its arena and seed: SUITE-ARENA-sSEED-..., the arena's label (its
        # name, and its hash where names are shared) as a safe file-name component.
        arena_stem = file_stem(record_label(s, labels)) if s.get("arena") else "forks"
        tag = f"{s['suite']}-{arena_stem}-s{s['seed']}" if many else s["suite"]
        if generates_arenas(s):
            name = f"{tag}.svg" if many else "sweep.svg"
            save_svg(sweep_plot(s), out_dir / name)
            names.append(name)
            continue
        name = f"{tag}-success.svg"
        save_svg(success_chart(s), out_dir / name)
        names.append(name)
        arena = psdm.Arena.from_toml(s["arena"]["toml"], s["arena"]["source"])
        methods = sorted({t["method"] for t in s["trajectories"]}, key=[m["name"] for m in s["methods"]].index)
        dt = float(arena.config["robot"]["dt_secs"])
        told = {x["name"] for x in s["methods"] if x.get("told_goal")}
        for m in methods:
            traj = [t for t in s["trajectories"] if t["method"] == m]
            name = f"{tag}-{m}.svg"
            caption = method_caption(s, m, len(traj))
            save_svg(
                render_arena(arena, trajectories=traj, title=f"{s['suite']}: {m}", caption=caption), out_dir / name
            )
            names.append(name)
            # Told the goal, the belief is the told goal throughout: nothing to draw.
            shown = [] if m in told else belief_examples(traj)
            if shown:
                name = f"{tag}-{m}-belief.svg"
                save_svg(belief_plot(shown, dt, title=f"{s['suite']}: {m}"), out_dir / name)
                names.append(name)
    if many:
        over_seeds_charts(doc, out_dir, names)
    return names


def over_seeds_charts(doc: dict[str, Any], out_dir: Path, names: list[str]) -> list[str]:
    """Per suite and arena (the sweep excepted), the success chart of the pooled
    rates over the seeds: SUITE-ARENA-over-seeds.svg, appended to `names`."""
    methods = {m["name"]: m for s in doc["suites"] for m in s.get("methods", [])}
    for suite, arena in dict.fromkeys((a["suite"], a["arena"]) for a in doc["aggregates"]):
        rows = [a for a in doc["aggregates"] if a["suite"] == suite and a["arena"] == arena]
        if any("shared_length_m" in a for a in rows):  # the sweep's rows, one per shared length
            continue
        seeds = sorted({x for a in rows for x in a["seeds"]})
        record = {
            "suite": f"{suite} on {arena}, pooled over seeds {seeds}",
            "results": rows,
            "methods": list(methods.values()),
        }
        name = f"{suite}-{file_stem(str(arena))}-over-seeds.svg"
        save_svg(success_chart(record), out_dir / name)
        names.append(name)
    return names


def method_caption(suite: dict[str, Any], method: str, drawn: int) -> str:
    """A method figure's caption: its success rate in each start set, of how many
    trials, and how many of them the figure draws."""
    rows = [r for r in suite["results"] if r["method"] == method]
    rates = ", ".join(f"{r['start_set']} {_pct(r['success_rate'])} of {r['n']}" for r in rows)
    total = sum(int(r["n"]) for r in rows)
    return f"success: {rates}; {drawn} of the {total} trials drawn"


def belief_examples(traj: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One success and one failure (where there is one) among kept trajectories
    that carry a belief."""
    with_belief = [t for t in traj if t.get("beliefs")]
    ok = [t for t in with_belief if t["outcome"] == "success"]
    bad = [t for t in with_belief if t["outcome"] != "success"]
    return ok[:1] + bad[:1]


COLOURS = [
    "#444444",
    "#1b9e77",
    "#d95f02",
    "#7570b3",
    "#e7298a",
    "#66a61e",
    "#e6ab02",
    "#a6761d",
    "#1f78b4",
    "#b2182b",
]


def sweep_plot(s: dict[str, Any], width: float = 720, height: float = 440) -> dw.Drawing:
    """Success against the shared length L, one line per method."""
    lengths = sorted({r["shared_length_m"] for r in s["results"]})
    methods: list[str] = []
    for r in s["results"]:
        if r["method"] not in methods:
            methods.append(r["method"])
    left, right, top, bottom = 60.0, 210.0, 30.0, 50.0
    pw, ph = width - left - right, height - top - bottom
    xmax = max(lengths) or 1.0
    d = dw.Drawing(width, height, id_prefix="sweep")
    d.append(dw.Rectangle(0, 0, width, height, fill="white"))

    def px(L: float, v: float) -> tuple[float, float]:
        return left + pw * L / xmax, top + ph * (1 - v)

    axes = dw.Group(id="axes", stroke="black")
    axes.append(dw.Line(left, top + ph, left + pw, top + ph))
    axes.append(dw.Line(left, top, left, top + ph))
    d.append(axes)
    for v in (0, 0.25, 0.5, 0.75, 1.0):
        x, y = px(0, v)
        d.append(dw.Text(f"{v:.0%}", 12, x - 40, y + 4))
    for L in lengths:
        x, y = px(L, 0)
        d.append(dw.Text(f"{L:g}", 12, x - 6, y + 18))
    d.append(dw.Text("shared stretch L (m)", 13, left + pw / 2 - 60, height - 10))
    d.append(dw.Text("success", 13, 8, top - 10))
    lines = dw.Group(id="lines")
    for i, m in enumerate(methods):
        pts: list[float] = []
        for L in lengths:
            rate = [r["success_rate"] for r in s["results"] if r["method"] == m and r["shared_length_m"] == L]
            if rate:
                pts.extend(px(L, rate[0]))
        colour = COLOURS[i % len(COLOURS)]
        line = dw.Lines(*pts, fill="none", stroke=colour)
        line.args["stroke-width"] = 2
        line.args["class"] = m
        lines.append(line)
        ly = top + 16 * i
        lines.append(dw.Line(left + pw + 15, ly, left + pw + 40, ly, stroke=colour))
        lines.append(dw.Text(m, 11, left + pw + 45, ly + 4))
    d.append(lines)
    return d


def belief_plot(
    trajectories: list[dict[str, Any]], dt_secs: float, *, title: str = "", width: float = 720, panel: float = 180
) -> dw.Drawing:
    """The belief over destinations against time, one panel per trajectory (its
    route, outcome and the goal it reached in the panel's title)."""
    left, right, top, gap = 60.0, 150.0, 30.0, 50.0
    height = top + len(trajectories) * (panel + gap) + 10
    pw = width - left - right
    d = dw.Drawing(width, height, id_prefix="belief", font_family="sans-serif")
    d.append(dw.Rectangle(0, 0, width, height, fill="white"))
    d.append(dw.Text(title, 14, left, 18))
    for k, t in enumerate(trajectories):
        b = np.asarray(t["beliefs"], dtype=float)
        names = t["destinations"]
        y0 = top + k * (panel + gap) + 20
        tmax = max(len(b) * dt_secs, dt_secs)
        what = f"route {t['route']}: {t['outcome']}" + (f" (reached {t['reached']})" if t.get("reached") else "")
        d.append(dw.Text(what, 12, left, y0 - 6))
        axes = dw.Group(stroke="black")
        axes.append(dw.Line(left, y0 + panel, left + pw, y0 + panel))
        axes.append(dw.Line(left, y0, left, y0 + panel))
        d.append(axes)
        for v in (0, 0.5, 1.0):
            d.append(dw.Text(f"{v:g}", 11, left - 28, y0 + panel * (1 - v) + 4))
        for sec in np.linspace(0, tmax, 5):
            d.append(dw.Text(f"{sec:.0f}", 11, left + pw * sec / tmax - 6, y0 + panel + 16))
        d.append(dw.Text("time (s)", 11, left + pw / 2 - 20, y0 + panel + 32))
        for g, name in enumerate(names):
            pts: list[float] = []
            for i, v in enumerate(b[:, g]):
                pts.extend((left + pw * (i + 1) * dt_secs / tmax, y0 + panel * (1 - v)))
            colour = COLOURS[(g + 1) % len(COLOURS)]
            line = dw.Lines(*pts, fill="none", stroke=colour)
            line.args["stroke-width"] = 2
            line.args["class"] = f"belief-{name}"
            d.append(line)
            ly = y0 + 16 * g
            d.append(dw.Line(left + pw + 15, ly, left + pw + 40, ly, stroke=colour))
            d.append(dw.Text(f"P({name})", 11, left + pw + 45, ly + 4))
    return d


def write_results(doc: dict[str, Any], out_dir: Path) -> list[str]:
    """Writes the figures, summary.md and, last, results.json into out_dir (each
    atomically). If any of them fails (a full disk, Ctrl-C), what this call wrote is
    removed again: a results.json in out_dir always comes with its own figures."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written: list[str] = []
    try:
        names = list(figures(doc, out_dir, written))
        doc["figures"] = names
        text = dumps(doc, str(out_dir / "results.json")).encode()
        write_atomic(out_dir / "summary.md", markdown(doc).encode())
        written.append("summary.md")
        write_atomic(out_dir / "results.json", text)
    except BaseException:
        for name in written:
            (out_dir / name).unlink(missing_ok=True)
        raise
    return names
