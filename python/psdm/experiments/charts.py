"""The success chart of a suite: per method and start set, the success rate as a
bar with its 95% Wilson interval and the wrong-goal share beside it, the seed's
methods and the methods beyond the seed (context address, destination code)
grouped apart."""

from __future__ import annotations

from typing import Any

import drawsvg as dw

SUCCESS_COLOUR = "#1f5fbf"
WRONG_COLOUR = "#c4161c"
ROW_H = 20.0
PLOT_W = 360.0
#: Approximate width of one character of 12 px sans-serif text.
CHAR_W = 7.2


def beyond_seed(method: dict[str, Any]) -> bool:
    """Whether a method is one this project adds to the seed's (a context address
    or a destination code in the address)."""
    return bool(method.get("context_secs")) or method.get("destination") is not None


def success_chart(s: dict[str, Any]) -> dw.Drawing:
    """The chart of one suite record of results.json (any suite but the sweep,
    whose chart is its line plot)."""
    info = {m["name"]: m for m in s["methods"]}
    groups = [
        ("the seed's methods", [r for r in s["results"] if not beyond_seed(info.get(r["method"], {}))]),
        ("beyond the seed", [r for r in s["results"] if beyond_seed(info.get(r["method"], {}))]),
    ]
    groups = [(title, rows) for title, rows in groups if rows]
    labels = {id(r): _label(r, info) for _, rows in groups for r in rows}
    label_w = 30 + CHAR_W * max((len(t) for t in labels.values()), default=10)
    top = 50.0
    height = top + ROW_H * (sum(len(rows) + 1.5 for _, rows in groups)) + 60
    width = label_w + PLOT_W + 120
    d = dw.Drawing(width, height, id_prefix="success")
    d.append(dw.Rectangle(0, 0, width, height, fill="white"))
    g = dw.Group(font_family="sans-serif")
    g.append(dw.Text(f"{s['suite']}: success per method and start set", 16, 10, 24, font_weight="bold"))
    x0 = label_w

    def px(v: float) -> float:
        return x0 + PLOT_W * max(0.0, min(1.0, v))

    y = top
    for title, rows in groups:
        g.append(dw.Text(title, 13, 10, y + 12, font_weight="bold"))
        y += ROW_H
        for r in rows:
            g.append(dw.Text(labels[id(r)], 12, 10, y + 13))
            bar = dw.Rectangle(x0, y + 3, px(r["success_rate"]) - x0, ROW_H - 6, fill=SUCCESS_COLOUR)
            bar.args["class"] = "success"
            bar.args["data-rate"] = f"{r['success_rate']:.6g}"
            bar.append_title(f"{r['successes']} of {r['n']}")
            g.append(bar)
            wrong = r.get("wrong_goal_rate") or 0.0
            if wrong > 0:
                wb = dw.Rectangle(px(r["success_rate"]), y + 3, PLOT_W * wrong, ROW_H - 6, fill=WRONG_COLOUR)
                wb.args["class"] = "wrong-goal"
                wb.args["data-rate"] = f"{wrong:.6g}"
                g.append(wb)
            lo, hi = r["success_ci95"]
            ci = dw.Group(stroke="black")
            ci.args["class"] = "ci95"
            ci.args["data-x-lo"] = f"{px(lo):.3f}"
            ci.args["data-x-hi"] = f"{px(hi):.3f}"
            mid = y + ROW_H / 2
            ci.append(dw.Line(px(lo), mid, px(hi), mid))
            ci.append(dw.Line(px(lo), mid - 4, px(lo), mid + 4))
            ci.append(dw.Line(px(hi), mid - 4, px(hi), mid + 4))
            g.append(ci)
            g.append(dw.Text(f"{r['success_rate']:.0%} ({r['successes']}/{r['n']})", 12, x0 + PLOT_W + 8, y + 13))
            y += ROW_H
        y += ROW_H / 2
    axis = dw.Group(stroke="#999999")
    for v in (0.0, 0.25, 0.5, 0.75, 1.0):
        axis.append(dw.Line(px(v), top, px(v), y))
        g.append(dw.Text(f"{v:.0%}", 11, px(v) - 10, y + 14))
    d.append(axis)
    ly = y + 34
    g.append(dw.Rectangle(10, ly - 10, 14, 10, fill=SUCCESS_COLOUR))
    g.append(dw.Text("success", 12, 30, ly))
    g.append(dw.Rectangle(100, ly - 10, 14, 10, fill=WRONG_COLOUR))
    g.append(dw.Text("wrong goal", 12, 120, ly))
    g.append(dw.Line(215, ly - 5, 245, ly - 5, stroke="black"))
    g.append(dw.Text("95% interval (Wilson)", 12, 252, ly))
    d.append(g)
    return d


def _label(r: dict[str, Any], info: dict[str, dict[str, Any]]) -> str:
    told = " (told the goal)" if info.get(r["method"], {}).get("told_goal") else ""
    return f"{r['method']}{told}, {r['start_set']}"
