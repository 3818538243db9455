"""SVG figures in the style of the seed's figures 4 and 5: the floor in grey
shades, obstacles white, the home as an X, training routes dashed, and the
robot's paths coloured by the behaviour in control, with a legend and a scale bar.
Written with drawsvg (a real SVG writer)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import drawsvg as dw
import numpy as np

from psdm._psdm import Arena
from psdm.atomic import write_atomic

#: Colour of each behaviour (index = the code in ``TrialResult.behaviours``).
BEHAVIOUR_COLOURS = ("#1f5fbf", "#e08a00", "#c4161c")
BEHAVIOUR_NAMES = ("navigation", "avoidance", "recovery")
ROUTE_COLOUR = "#111111"
MARGIN_M = 0.8


def _grey(g: float) -> str:
    v = int(round(255 * min(max(g, 0.0), 1.0)))
    return f"rgb({v},{v},{v})"


def _field(obj: Any, name: str) -> Any:
    return obj[name] if isinstance(obj, Mapping) else getattr(obj, name)


class _Frame:
    """World metres to SVG pixels: y up in the world, down in SVG."""

    def __init__(self, arena: Arena, px_per_m: float):
        w, h = arena.size
        xs = [0.0, w, arena.light[0], *(b[0] for b in arena.beacons)]
        ys = [0.0, h, arena.light[1], *(b[1] for b in arena.beacons)]
        self.x0, self.x1 = min(xs) - MARGIN_M, max(xs) + MARGIN_M
        self.y0, self.y1 = min(ys) - MARGIN_M, max(ys) + MARGIN_M
        self.s = px_per_m
        self.legend_h = 70.0
        self.width = (self.x1 - self.x0) * self.s
        self.height = (self.y1 - self.y0) * self.s + self.legend_h

    def p(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.x0) * self.s, (self.y1 - y) * self.s

    def pts(self, xy: Iterable[Sequence[float]]) -> list[float]:
        out: list[float] = []
        for x, y in xy:
            out.extend(self.p(x, y))
        return out


def render_arena(
    arena: Arena,
    *,
    trajectories: Iterable[Any] = (),
    routes: Sequence[str] | None = None,
    title: str | None = None,
    px_per_m: float = 60.0,
) -> dw.Drawing:
    """The arena with its training routes (all by default) and trajectories: objects
    or mappings with ``poses`` (N, 3) and ``behaviours`` (N - 1,)."""
    f = _Frame(arena, px_per_m)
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
    route_group = dw.Group(id="routes")
    for name in names:
        wp = arena.waypoints(name)
        line = dw.Lines(*f.pts(wp), fill="none", stroke=ROUTE_COLOUR, stroke_dasharray="8,6")
        line.args["stroke-width"] = 2
        route_group.append(line)
        sx, sy = f.p(*wp[0])
        route_group.append(dw.Circle(sx, sy, 4, fill=ROUTE_COLOUR))
        route_group.append(dw.Text(name, 14, sx + 6, sy - 6, fill=ROUTE_COLOUR))
        gx, gy, gr = arena.goal(name)
        route_group.append(dw.Circle(*f.p(gx, gy), gr * f.s, fill="none", stroke=ROUTE_COLOUR, stroke_dasharray="3,3"))
    d.append(route_group)
    paths = dw.Group(id="trajectories")
    for t in trajectories:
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
            paths.append(dw.Circle(*f.p(*poses[0, :2]), 3, fill=BEHAVIOUR_COLOURS[0]))
    d.append(paths)
    if arena.home is not None:
        hx, hy, hr = arena.home
        cx, cy = f.p(hx, hy)
        r = max(hr * f.s, 8)
        home = dw.Group(id="home", stroke="black")
        home.args["stroke-width"] = 4
        home.append(dw.Line(cx - r, cy - r, cx + r, cy + r))
        home.append(dw.Line(cx - r, cy + r, cx + r, cy - r))
        d.append(home)
    lx, ly, _ = arena.light
    d.append(dw.Circle(*f.p(lx, ly), 9, fill="#ffd400", stroke="black", id="light"))
    beacons = dw.Group(id="beacons")
    for bx, by, _ in arena.beacons:
        x, y = f.p(bx, by)
        beacons.append(dw.Lines(x, y - 8, x + 7, y + 5, x - 7, y + 5, close=True, fill="#7b1fa2"))
    d.append(beacons)
    _legend(d, f, title or arena.name, home=arena.home is not None)
    return d


def _legend(d: dw.Drawing, f: _Frame, title: str, *, home: bool) -> None:
    g = dw.Group(id="legend", font_family="sans-serif")
    y = f.height - f.legend_h + 22
    x = 10.0
    g.append(dw.Text(title, 16, x, y, font_weight="bold"))
    y += 24
    items: list[tuple[str, str, str | None]] = [(BEHAVIOUR_COLOURS[i], BEHAVIOUR_NAMES[i], None) for i in range(3)]
    items.append((ROUTE_COLOUR, "training route", "8,6"))
    for colour, label, dash in items:
        line = dw.Line(x, y - 5, x + 28, y - 5, stroke=colour, stroke_dasharray=dash or "none")
        line.args["stroke-width"] = 3
        g.append(line)
        g.append(dw.Text(label, 13, x + 34, y))
        x += 44 + 8 * len(label)
    if home:
        g.append(dw.Text("X home", 13, x, y, font_weight="bold"))
    # Scale bar: 1 m.
    sx = f.width - f.s - 20
    sy = f.height - f.legend_h + 18
    bar = dw.Line(sx, sy, sx + f.s, sy, stroke="black")
    bar.args["stroke-width"] = 4
    bar.args["id"] = "scale-bar"
    g.append(bar)
    g.append(dw.Text("1 m", 13, sx + f.s / 2 - 10, sy + 18))
    d.append(g)


def save_svg(drawing: dw.Drawing, path: str | os.PathLike[str]) -> None:
    """Writes a drawing atomically."""
    write_atomic(path, drawing.as_svg().encode())
