"""The aliasing suite on a generated family of arenas that no default was tuned on
(docs/results.md, "Generality"): curved shared stretches, three routes sharing one
stretch, an obstacle beside the merge, a merge with a crossing route, a long
vertical split. Each kind is drawn with a seeded jitter of its geometry, light,
beacons and floor, so `--variants` gives new arenas. With `--body laser` the same
routes are driven by a TurtleBot3-like robot (differential drive, a 360-beam
scanner binned to 24, no light sensors, as the example lidar arenas), among
seeded boxes that keep clear of the routes.

    .venv/bin/python scripts/generality.py [--variants 2] [--seeds 0-2] [--methods A,B]
        [--body seed|laser]
        [--write DIR]   # keep the generated arena files and the eval's results there
        [--executor ray]

The arenas are written as files and run by one call of
`psdm.experiments.evaluate` (the aliasing suite over every arena and seed, the
user's navigator cache unless PSDM_CACHE=off, any executor); results.json goes
beside them and the table is its aggregates.

Prints one markdown table: per arena (kind-variant), start set and method, the
success over the seeds (25 trials per route each), its between-seed bootstrap
interval and the worst seed.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from psdm.experiments import evaluate
from psdm.experiments.cache import NavigatorCache, default_dir
from psdm.experiments.executor import RayExecutor
from psdm.experiments.report import write_results
from psdm_cli.flags import eval_protocol, parse_seeds

KINDS = ("curved", "three-share", "obstacle-merge", "merge-cross", "vertical-4m")

#: The laser body: the example lidar arenas' (TurtleBot3 Burger-like).
LASER_BODY = """
[robot]
drive = "differential"
max_speed_m_per_s = 0.22
max_turn_rate_rad_per_s = 2.84
length_m = 0.14
width_m = 0.18
body_offset_m = 0.0
sensors = [{ kind = "range", beams = 360, bins = 24 }]  # 0.12-3.5 m, 1 cm noise: the defaults

[behaviours]
cruise_speed_m_per_s = 0.2
avoid_speed_m_per_s = 0.08
recovery_speed_m_per_s = 0.1
lookahead_m = 0.4
"""


def _clear(p: tuple[float, float], routes: dict[str, list], margin: float) -> bool:
    """Whether a point is further than `margin` from every route segment."""
    for pts in routes.values():
        for (ax, ay), (bx, by) in zip(pts[:-1], pts[1:], strict=True):
            dx, dy = bx - ax, by - ay
            f = min(1.0, max(0.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / max(dx * dx + dy * dy, 1e-12)))
            if math.hypot(p[0] - ax - f * dx, p[1] - ay - f * dy) < margin:
                return False
    return True


def _laser_toml(
    name: str, size: tuple[float, float], rng: np.random.Generator, routes: dict[str, list], obstacles
) -> str:
    """The arena for the laser body: the routes and obstacles, and 10 seeded boxes
    (side 0.4-0.9 m) at least 1 m from every route and 0.5 m inside the walls."""
    w, h = size
    boxes = list(obstacles)
    for _ in range(2000):
        if len(boxes) >= len(obstacles) + 10:
            break
        side = float(rng.uniform(0.4, 0.9))
        c = (float(rng.uniform(0.5 + side, w - 0.5 - side)), float(rng.uniform(0.5 + side, h - 0.5 - side)))
        far = all(math.hypot(c[0] - b[0][0], c[1] - b[0][1]) > 1.2 for b in boxes)
        if far and _clear(c, routes, 1.0 + side / 2):
            boxes.append((c, side))
    lines = [f'name = "{name}"', "", "[arena]", f"size = [{w:.2f}, {h:.2f}]", LASER_BODY]
    return "\n".join([*lines, *_placed(boxes, routes)]) + "\n"


def _toml(name: str, size: tuple[float, float], rng: np.random.Generator, routes: dict[str, list], obstacles) -> str:
    w, h = size
    light = (float(rng.uniform(0.3, 0.7)) * w, h + float(rng.uniform(0.3, 0.8)))
    split = float(rng.uniform(0.3, 0.7)) * w
    lines = [
        f'name = "{name}"',
        "",
        "[arena]",
        f"size = [{w:.2f}, {h:.2f}]",
        "",
        "[floor]",
        f"grey = {rng.uniform(0.45, 0.55):.2f}",
        f"patches = [ {{ rect = [0.0, 0.0, {split:.2f}, {h:.2f}], grey = {rng.uniform(0.25, 0.4):.2f} }} ]",
        "",
        "[light]",
        f"position = [{light[0]:.2f}, {light[1]:.2f}]",
    ]
    for x, y in ((0.0, 0.0), (w, 0.0), (w, h), (0.0, h)):
        lines += ["", "[[beacons]]", f"position = [{x:.2f}, {y:.2f}]"]
    return "\n".join([*lines, *_placed(obstacles, routes)]) + "\n"


def _placed(obstacles, routes: dict[str, list]) -> list[str]:
    """The TOML lines of square obstacles ((x, y), side) and of routes."""
    lines: list[str] = []
    for (x, y), side in obstacles:
        lines += ["", "[[obstacles]]", f"center = [{x:.2f}, {y:.2f}]", f"side = {side:.2f}"]
    for r, pts in routes.items():
        wp = ", ".join(f"[{x:.2f}, {y:.2f}]" for x, y in pts)
        lines += ["", "[[routes]]", f'name = "{r}"', f"waypoints = [{wp}]"]
    return lines


def arena_toml(kind: str, variant: int, body: str = "seed") -> str:
    """The TOML of one generated arena, for the seed's car or the laser body."""
    emit = _laser_toml if body == "laser" else _toml
    rng = np.random.default_rng(1000 + 17 * KINDS.index(kind) + variant)
    j = lambda s=0.2: float(rng.uniform(-s, s))  # noqa: E731
    name = f"{kind}-{variant}"
    if kind == "curved":
        # Two starts merge onto an arc of about 3 m, then split to two goals.
        cx, cy, r = 6.0 + j(), 1.0 + j(), 4.0 + j(0.3)
        arc = [
            (cx + r * math.cos(a), cy + r * math.sin(a)) for a in np.linspace(math.radians(150), math.radians(105), 4)
        ]
        end = arc[-1]
        routes = {
            "A": [(1.0, 6.5 + j()), arc[0], *arc[1:], (end[0] + 2.5, end[1] + 2.0 + j())],
            "B": [(1.0, 1.5 + j()), arc[0], *arc[1:], (end[0] + 3.0, end[1] - 1.5 + j())],
        }
        return emit(name, (12.0, 8.5), rng, routes, [])
    if kind == "three-share":
        y = 4.5 + j()
        x0, x1 = 3.5 + j(), 6.5 + j()
        routes = {
            "A": [(1.0, 8.0 + j()), (x0, y), (x1, y), (10.5, 8.0 + j())],
            "B": [(1.0, y + j()), (x0 - 1.0, y), (x0, y), (x1, y), (11.0, y + j(0.3))],
            "C": [(1.0, 1.0 + j()), (x0, y), (x1, y), (10.5, 1.0 + j())],
        }
        return emit(name, (12.0, 9.0), rng, routes, [])
    if kind == "obstacle-merge":
        y, mx, L = 4.0 + j(), 3.5 + j(), 2.0 + j(0.3)
        routes = {
            "A": [(1.0, 7.0 + j()), (mx, y), (mx + L, y), (mx + L + 2.5, 7.0 + j())],
            "B": [(1.0, 1.0 + j()), (mx, y), (mx + L, y), (mx + L + 2.5, 1.0 + j())],
        }
        return emit(name, (11.0, 8.0), rng, routes, [((mx + 0.8, y - 1.0 + j(0.1)), 0.6)])
    if kind == "merge-cross":
        y, mx, L = 4.0 + j(), 3.0 + j(), 2.0 + j(0.2)
        cx = mx + L / 2 + j()
        routes = {
            "A": [(1.0, 6.8 + j()), (mx, y), (mx + L, y), (mx + L + 2.5, 6.8 + j())],
            "B": [(1.0, 1.2 + j()), (mx, y), (mx + L, y), (mx + L + 2.5, 1.2 + j())],
            "C": [(cx, 7.3), (cx + 0.3 * j(1), 0.8)],
        }
        return emit(name, (11.0, 8.0), rng, routes, [])
    if kind == "vertical-4m":
        x, my, L = 4.5 + j(), 2.5 + j(), 4.0
        routes = {
            "A": [(1.0, 0.8), (x, my), (x, my + L), (1.5 + j(), my + L + 2.2)],
            "B": [(8.0, 0.8), (x, my), (x, my + L), (7.5 + j(), my + L + 2.2)],
        }
        return emit(name, (9.0, 11.0), rng, routes, [])
    raise ValueError(kind)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variants", type=int, default=2)
    ap.add_argument("--seeds", default="0-2", help="as psdm eval --seeds")
    ap.add_argument(
        "--methods",
        default="self-organizing,predictive-h8-uniform,predictive-h16-uniform,predictive-h2-learned-ctx,"
        "predictive-h8-uniform-belief,predictive-h8-uniform-goal",
    )
    ap.add_argument("--write", type=Path, default=None)
    ap.add_argument("--body", choices=("seed", "laser"), default="seed")
    ap.add_argument("--executor", default="local", help="as psdm eval --executor")
    a = ap.parse_args()
    out_dir = a.write or Path(tempfile.mkdtemp(prefix="psdm-generality-"))
    out_dir.mkdir(parents=True, exist_ok=True)
    arenas = []
    for kind in KINDS:
        for v in range(a.variants):
            path = out_dir / f"{kind}-{v}.toml"
            path.write_text(arena_toml(kind, v, a.body))
            arenas.append(path)
    # One evaluation over every generated arena and seed; its aggregates are the table.
    protocol, _ = eval_protocol(methods=a.methods, demos_per_route=None, locations=None)
    cache = None if os.environ.get("PSDM_CACHE") == "off" else NavigatorCache(default_dir())
    executor = RayExecutor() if a.executor == "ray" else None
    command = f"scripts/generality.py --variants {a.variants} --seeds {a.seeds} --methods {a.methods} --body {a.body}"
    doc = evaluate(
        ["aliasing"],
        arenas=arenas,
        seeds=parse_seeds(a.seeds),
        protocol=protocol,
        cache=cache,
        executor=executor,
        command=command,
    )
    write_results(doc, out_dir / "results")
    print("| arena | start set | method | success (all seeds) | between seeds [95%] | worst seed |")
    print("|---|---|---|---|---|---|")
    for g in doc["aggregates"]:
        share = f"{100 * g['success_rate']:.0f}% ({g['successes']}/{g['n']})"
        boot = g.get("success_seed_ci95")
        between = "-" if boot is None else f"[{100 * boot[0]:.0f}%, {100 * boot[1]:.0f}%]"
        worst = f"{100 * g['success_min']:.0f}%"
        print(f"| {g['arena']} | {g['start_set']} | {g['method']} | {share} | {between} | {worst} |")


if __name__ == "__main__":
    main()
