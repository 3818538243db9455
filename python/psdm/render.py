"""SVG figures in the style of the seed's figures 4 and 5: the floor in grey
shades, obstacles white, the home as a house, training routes dashed, and the
robot's paths coloured by the behaviour in control, with a legend and a scale bar.
Written with drawsvg (a real SVG writer)."""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Mapping, Sequence
from functools import partial
from typing import Any

import drawsvg as dw
import numpy as np

from psdm._psdm import ParameterError
from psdm.atomic import write_atomic
from psdm.world import Arena

#: Colour of each behaviour (index = the code in ``TrialResult.behaviours``).
BEHAVIOUR_COLOURS = ("#1f5fbf", "#e08a00", "#c4161c")
BEHAVIOUR_NAMES = ("navigation", "avoidance", "recovery")
ROUTE_COLOUR = "#111111"
#: The graph navigator's nodes (render_arena(graph=...)).
GRAPH_COLOUR = "#7a9cc6"
MARGIN_M = 0.8
LIGHT_COLOUR = "#ffd400"
BEACON_COLOUR = "#7b1fa2"
#: Colour of the start marker of each start set (others: the navigation colour).
START_SET_COLOURS = {"near-route": "#1f5fbf", "anywhere": "#00897b"}
#: The mark drawn where a trajectory ends, per outcome: (shape, colour, legend label).
OUTCOME_MARKS = {
    "success": ("disc", "#2e7d32", "success"),
    "wrong_goal": ("cross", "#c4161c", "wrong goal"),
    "timeout": ("square", "#555555", "timeout"),
    "stuck": ("diamond", "#6d4c41", "stuck"),
    "collisions": ("star", "#e08a00", "collisions"),
}
#: Approximate width of one character of sans-serif text per pixel of font size.
CHAR_W = 0.6


def _grey(g: float) -> str:
    v = int(round(255 * min(max(g, 0.0), 1.0)))
    return f"rgb({v},{v},{v})"


def _field(obj: Any, name: str) -> Any:
    return obj[name] if isinstance(obj, Mapping) else getattr(obj, name)


class _Frame:
    """World metres to SVG pixels: y up in the world, down in SVG."""

    def __init__(self, arena: Arena, px_per_m: float, *, caption: bool = False):
        w, h = arena.size
        sources = [*([arena.light] if arena.light else []), *arena.beacons]
        xs = [0.0, w, *(s[0] for s in sources)]
        ys = [0.0, h, *(s[1] for s in sources)]
        self.x0, self.x1 = min(xs) - MARGIN_M, max(xs) + MARGIN_M
        self.y0, self.y1 = min(ys) - MARGIN_M, max(ys) + MARGIN_M
        self.s = px_per_m
        self.caption_h = 20.0 if caption else 0.0  # a caption line under the title
        self.legend_h = 118.0 + self.caption_h
        self.width = (self.x1 - self.x0) * self.s
        self.height = (self.y1 - self.y0) * self.s + self.legend_h

    def p(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x0) * self.s, (self.y1 - y) * self.s

    def label(self, text: str, size: float, x: float, y: float, **kw: Any) -> dw.Text:
        """Text at (x, y) pixels, moved left of x if it would run past the right
        edge and kept below the top: no label leaves the figure."""
        width = CHAR_W * size * len(text)
        if x + width > self.width - 2:
            x = max(2.0, x - width - 12)
        return dw.Text(text, size, x, max(y, size), **kw)

    def beside(self, text: str, size: float, right_of: float, left_of: float, wall_m: float) -> float:
        """Where a label starts: at `right_of` pixels, or ending at `left_of` where
        it would cross the arena's right wall (at `wall_m` metres)."""
        width = CHAR_W * size * len(text)
        if right_of + width <= self.p(wall_m, 0)[0] - 4:
            return right_of
        return max(2.0, left_of - width)

    def pts(self, xy: Iterable[Sequence[float]]) -> list[float]:
        out: list[float] = []
        for x, y in xy:
            out.extend(self.p(x, y))
        return out


def frame_of(arena: Arena, px_per_m: float = 60.0) -> tuple[float, float, float]:
    """How `render_arena` maps metres to its pixels: (x0, y1, s) with
    px = ((x - x0) s, (y1 - y) s)."""
    f = _Frame(arena, px_per_m)
    return f.x0, f.y1, f.s


def render_arena(
    arena: Arena,
    *,
    trajectories: Iterable[Any] = (),
    routes: Sequence[str] | None = None,
    title: str | None = None,
    px_per_m: float = 60.0,
    graph: Any = None,
    grouped: bool = False,
    caption: str | None = None,
) -> dw.Drawing:
    """The arena with its training routes (all by default) and trajectories: objects
    or mappings with ``poses`` (N, 3) and ``behaviours`` (N - 1,). `graph`: the
    graph navigator's nodes, (K, 2) or (K, 3) (`Navigator.graph_nodes`), drawn as
    dots under the trajectories: the places its plans run through. `grouped`: each
    trajectory in a group of its own (id "trial-i", class "trial"), each with its
    own labels, for a page that shows one at a time (the replay). `caption`: a
    line under the title (the evaluation's figures: the success rates and how many
    trials are drawn)."""
    f = _Frame(arena, px_per_m, caption=caption is not None)
    d = dw.Drawing(f.width, f.height, id_prefix="psdm")
    d.append(dw.Rectangle(0, 0, f.width, f.height, fill="white"))
    w, h = arena.size
    floor = dw.Group(id="floor")
    floor.append(dw.Rectangle(*f.p(0, h), w * f.s, h * f.s, fill=_grey(arena.floor_grey)))
    for (x0, y0, x1, y1), g in arena.patches:
        x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, w), min(y1, h)
        if x1 > x0 and y1 > y0:
            floor.append(dw.Rectangle(*f.p(x0, y1), (x1 - x0) * f.s, (y1 - y0) * f.s, fill=_grey(g)))
    d.append(floor)
    walls = dw.Rectangle(*f.p(0, h), w * f.s, h * f.s, fill="none", stroke="black")
    walls.args["stroke-width"] = 4
    walls.args["id"] = "walls"
    d.append(walls)
    obstacles = dw.Group(id="obstacles")
    for poly in arena.obstacles:
        obstacles.append(dw.Lines(*f.pts(poly), close=True, fill="white", stroke="black"))
    d.append(obstacles)
    names = arena.route_names if routes is None else list(routes)
    route_group = dw.Group(id="routes", font_family="sans-serif")
    for name in names:
        wp = arena.waypoints(name)
        line = dw.Lines(*f.pts(wp), fill="none", stroke=ROUTE_COLOUR, stroke_dasharray="8,6")
        line.args["stroke-width"] = 2
        route_group.append(line)
        sx, sy = f.p(*wp[0])
        route_group.append(dw.Circle(sx, sy, 4, fill=ROUTE_COLOUR))
        route_group.append(f.label(name, 14, f.beside(name, 14, sx + 6, sx - 6, w), sy - 6, fill=ROUTE_COLOUR))
        gx, gy, gr = arena.goal(name)
        goal = dw.Circle(*f.p(gx, gy), gr * f.s, fill="none", stroke=ROUTE_COLOUR, stroke_dasharray="3,3")
        goal.args["class"] = "goal-region"
        route_group.append(goal)
    # One label per goal region: routes that end in the same place share it, and
    # a goal at home is the home's label.
    goals: dict[tuple[float, float, float], list[str]] = {}
    for name in names:
        goals.setdefault(tuple(round(v, 6) for v in arena.goal(name)), []).append(name)  # type: ignore[arg-type]
    for (gx, gy, gr), shared in goals.items():
        if arena.home is not None and np.hypot(gx - arena.home[0], gy - arena.home[1]) <= arena.home[2]:
            continue
        gpx, gpy = f.p(gx, gy)
        text = f"goal {', '.join(shared)}"
        lx = f.beside(text, 12, gpx + gr * f.s + 3, gpx - gr * f.s - 3, w)
        route_group.append(f.label(text, 12, lx, gpy + 4, fill=ROUTE_COLOUR))
    d.append(route_group)
    if graph is not None:
        nodes = np.asarray(graph, dtype=float)
        if nodes.ndim != 2 or nodes.shape[1] not in (2, 3) or not np.isfinite(nodes[:, :2]).all():
            raise ParameterError(f"graph: expected (K, 2) or (K, 3) finite positions, got shape {nodes.shape}")
        dots = dw.Group(id="graph", fill=GRAPH_COLOUR)
        for x, y in nodes[:, :2]:
            dots.append(dw.Circle(*f.p(x, y), 1.3))
        d.append(dots)
    paths = dw.Group(id="trajectories")
    start_sets: set[str] = set()
    labelled: set[str] = set()  # a wrong goal is named once, however many paths end there
    all_paths = paths
    for n, t in enumerate(trajectories):
        if grouped:
            paths = dw.Group(id=f"trial-{n}")
            paths.args["class"] = "trial"
            all_paths.append(paths)
            labelled = set()
        poses = np.asarray(_field(t, "poses"), dtype=float)
        beh = np.asarray(_field(t, "behaviours"), dtype=int)
        start = 0
        for i in range(1, len(beh) + 1):
            if i == len(beh) or beh[i] != beh[start]:
                seg = poses[start : i + 1, :2]
                if len(seg) >= 2:
                    line = dw.Lines(*f.pts(seg), fill="none", stroke=BEHAVIOUR_COLOURS[beh[start]])
                    line.args["stroke-width"] = 2
                    line.args["class"] = BEHAVIOUR_NAMES[beh[start]]
                    paths.append(line)
                start = i
        if len(poses):
            start_set = _optional(t, "start_set")
            if start_set:
                start_sets.add(str(start_set))
            colour = START_SET_COLOURS.get(str(start_set), BEHAVIOUR_COLOURS[0])
            marker = dw.Circle(*f.p(*poses[0, :2]), 3.5, fill=colour)
            marker.args["class"] = f"start start-{start_set}" if start_set else "start"
            paths.append(marker)
            outcome = _optional(t, "outcome")
            if outcome in OUTCOME_MARKS:
                reached = _optional(t, "reached")
                paths.append(_end_mark(f, poses[-1, :2], str(outcome), reached, label=reached not in labelled))
                labelled.add(reached)
    d.append(all_paths)
    if arena.home is not None:
        hx, hy, hr = arena.home
        cx, cy = f.p(hx, hy)
        r = max(hr * f.s, 8)
        home = dw.Group(id="home")
        home.append(_house(cx, cy, r))
        d.append(home)
        d.append(f.label("home", 13, cx + r + 4, cy - r, font_weight="bold", font_family="sans-serif"))
    if arena.light:
        lx, ly, _ = arena.light
        d.append(dw.Circle(*f.p(lx, ly), 9, fill=LIGHT_COLOUR, stroke="black", id="light"))
    beacons = dw.Group(id="beacons")
    for bx, by, _ in arena.beacons:
        beacons.append(_triangle(*f.p(bx, by)))
    d.append(beacons)
    _legend(
        d,
        f,
        title or arena.name,
        home=arena.home is not None,
        sources=(arena.light is not None, bool(arena.beacons)),
        start_sets=start_sets,
        caption=caption,
    )
    return d


def _optional(t: Any, name: str) -> Any:
    """A trajectory's field if it has one (mappings from results.json, TrialResults)."""
    if isinstance(t, Mapping):
        return t.get(name)
    return getattr(t, name, None)


def _dot(colour: str, x: float, y: float) -> dw.Circle:
    return dw.Circle(x, y, 3.5, fill=colour)


def _house(x: float, y: float, r: float) -> dw.Lines:
    """The home: a house (a square under a roof) centred on (x, y), r pixels from
    its centre to its walls; not a cross, which marks a wrong goal."""
    house = dw.Lines(
        x - r, y + r, x + r, y + r, x + r, y - 0.1 * r, x, y - r, x - r, y - 0.1 * r,
        close=True, fill="white", stroke="black",
    )  # fmt: skip
    house.args["stroke-width"] = 2.5
    return house


def _triangle(x: float, y: float) -> dw.Lines:
    return dw.Lines(x, y - 8, x + 7, y + 5, x - 7, y + 5, close=True, fill=BEACON_COLOUR)


def _mark(shape: str, colour: str, x: float, y: float) -> dw.DrawingElement:
    """One outcome mark centred on (x, y) pixels."""
    r = 6.0
    if shape == "disc":
        return dw.Circle(x, y, r, fill=colour, stroke="white")
    if shape == "cross":
        g = dw.Group(stroke=colour)
        g.args["stroke-width"] = 3
        g.append(dw.Line(x - r, y - r, x + r, y + r))
        g.append(dw.Line(x - r, y + r, x + r, y - r))
        return g
    if shape == "square":
        sq = dw.Rectangle(x - r, y - r, 2 * r, 2 * r, fill="white", stroke=colour)
        sq.args["stroke-width"] = 2.5
        return sq
    if shape == "diamond":
        return dw.Lines(x, y - r - 1, x + r + 1, y, x, y + r + 1, x - r - 1, y, close=True, fill=colour)
    pts = []  # a five-pointed star
    for i in range(10):
        a = np.pi / 2 + i * np.pi / 5
        rr = r + 1.5 if i % 2 == 0 else (r + 1.5) / 2.4
        pts += [x + rr * np.cos(a), y - rr * np.sin(a)]
    return dw.Lines(*pts, close=True, fill=colour)


def _end_mark(f: _Frame, xy: Any, outcome: str, reached: Any, *, label: bool) -> dw.Group:
    shape, colour, name = OUTCOME_MARKS[outcome]
    x, y = f.p(float(xy[0]), float(xy[1]))
    g = dw.Group()
    g.args["class"] = f"end end-{outcome}"
    g.append(dw.Title(f"{name}: {reached}" if outcome == "wrong_goal" and reached else name))
    g.append(_mark(shape, colour, x, y))
    if outcome == "wrong_goal" and reached and label:
        g.append(f.label(f"at {reached}", 12, x + 8, y - 8, fill=colour, font_family="sans-serif"))
    return g


def _legend(
    d: dw.Drawing,
    f: _Frame,
    title: str,
    *,
    home: bool,
    sources: tuple[bool, bool] = (True, True),
    start_sets: set[str],
    caption: str | None = None,
) -> None:
    """Everything the figure draws, in three rows under the title: the paths by
    behaviour and the routes; the light and beacons (those the arena has), goal
    regions and start markers; the outcome marks at the paths' ends."""
    g = dw.Group(id="legend", font_family="sans-serif")
    top = f.height - f.legend_h
    g.append(dw.Text(title, 16, 10, top + 22, font_weight="bold"))
    if caption is not None:
        g.append(dw.Text(caption, 12, 10, top + 40, fill="#333333", id="caption"))
    top += f.caption_h

    def row(y: float, items: list[tuple[Any, str]]) -> None:
        x = 10.0
        for draw, label in items:
            g.append(draw(x + 12, y - 5))
            g.append(dw.Text(label, 13, x + 30, y))
            x += 42 + CHAR_W * 13 * len(label)

    def line(colour: str, dash: str | None = None) -> Any:
        def draw(x: float, y: float) -> dw.Line:
            ln = dw.Line(x - 12, y, x + 14, y, stroke=colour, stroke_dasharray=dash or "none")
            ln.args["stroke-width"] = 3
            return ln

        return draw

    first = [(line(BEHAVIOUR_COLOURS[i]), BEHAVIOUR_NAMES[i]) for i in range(3)]
    first.append((line(ROUTE_COLOUR, "8,6"), "training route"))
    if home:
        first.append((lambda x, y: _house(x, y, 7), "home"))
    row(top + 46, first)
    second: list[tuple[Any, str]] = [
        *([(lambda x, y: dw.Circle(x, y, 7, fill=LIGHT_COLOUR, stroke="black"), "light")] if sources[0] else []),
        *([(lambda x, y: _triangle(x, y + 1), "IR beacon")] if sources[1] else []),
        (lambda x, y: dw.Circle(x, y, 7, fill="none", stroke=ROUTE_COLOUR, stroke_dasharray="3,3"), "goal region"),
        (lambda x, y: dw.Circle(x, y, 3.5, fill=BEHAVIOUR_COLOURS[0]), "start"),
    ]
    if len(start_sets & set(START_SET_COLOURS)) > 1:  # the start sets apart, when several are drawn
        second[-1:] = [(partial(_dot, c), f"start ({n})") for n, c in START_SET_COLOURS.items() if n in start_sets]
    row(top + 72, second)
    row(top + 98, [(partial(_mark, shape, c), label) for shape, c, label in OUTCOME_MARKS.values()])
    # Scale bar: 1 m.
    sx = f.width - f.s - 20
    sy = f.height - f.legend_h + 18  # beside the title, above any caption
    bar = dw.Line(sx, sy, sx + f.s, sy, stroke="black")
    bar.args["stroke-width"] = 4
    bar.args["id"] = "scale-bar"
    g.append(bar)
    g.append(dw.Text("1 m", 13, sx + f.s / 2 - 10, sy + 18))
    d.append(g)


#: The attributes of the drawn SVG that hold numbers only (coordinates, sizes, paths).
_NUMERIC_NAMES = (
    "x|y|x1|y1|x2|y2|cx|cy|r|rx|ry|width|height|d|points|transform|viewBox|stroke-width|font-size"
    "|data-rate|data-x-lo|data-x-hi"
)
_NUMERIC = re.compile(rf'\s({_NUMERIC_NAMES})="([^"]*)"')
#: What a NaN or an infinity becomes in one of them.
_NOT_FINITE = re.compile(r"inf|nan", re.IGNORECASE)


def save_svg(drawing: dw.Drawing, path: str | os.PathLike[str]) -> None:
    """Writes a drawing atomically. A drawing with a coordinate that is not finite
    (from a document that holds 1e999 or NaN where a number goes) is refused: every
    viewer would draw it wrong or not at all."""
    text = drawing.as_svg()
    for _, value in _NUMERIC.findall(text):
        if _NOT_FINITE.search(value):
            raise ParameterError(f"{path}: the figure would hold a coordinate that is not finite ({value[:60]!r})")
    write_atomic(path, text.encode())
