"""The animated replay (psdm.replay): the page's data against the run, the
commands `navigate --html` and `show --html`, and a real browser (Debian's
chromium, headless, through selenium): the robot is drawn at the pose of the step
the slider is moved to, and the console has no errors."""

from __future__ import annotations

import json
import shutil
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import psdm
from psdm.experiments.suites import builtin_arena
from psdm_cli.main import app

from conftest import extra, laser_run

ARENA = str(builtin_arena("aliasing"))
ROBOT_FILL = (0xFF, 0x00, 0xC8)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("replay")
    runner = CliRunner()
    r = runner.invoke(
        app,
        [
            "train",
            ARENA,
            "-o",
            str(d / "m.psdm"),
            "--history",
            "4",
            "--locations",
            "600",
            "--epochs",
            "2",
            "--demos-per-route",
            "2",
            "--quiet",
        ],
    )
    assert r.exit_code == 0, r.output
    x, y, h = psdm.Arena.load(ARENA).start_pose("C")
    args = [
        "navigate",
        str(d / "m.psdm"),
        ARENA,
        "--start",
        f"{x},{y},{h}",
        "--goal",
        "C",
        "--max-steps",
        "300",
        "--seed",
        "2",
    ]
    r = runner.invoke(app, [*args, "-o", str(d / "run.json"), "--html", str(d / "replay.html"), "--verbose"])
    assert r.exit_code == 0, r.output
    assert "time in each behaviour" in r.output and "phases" in r.output
    return d


def _page(page: Path) -> dict:
    """The page's data: what its trials share, and "trials"."""
    text = page.read_text()
    start = text.index('<script type="application/json" id="psdm-data">') + len(
        '<script type="application/json" id="psdm-data">'
    )
    return json.loads(text[start : text.index("</script>", start)])


def _data(page: Path) -> dict:
    """The page's data as the page opens: what its trials share and the first trial shown."""
    data = _page(page)
    return data | data["trials"][data["initial"]]


def test_the_page_is_self_contained_and_carries_the_run(run):
    page = (run / "replay.html").read_text()
    for remote in ("http://", "https://", "<link", "src="):
        assert remote not in page.replace('xmlns="http://www.w3.org/2000/svg"', "").replace(
            '"http://www.w3.org/2000/svg"', ""
        ).replace("http://www.w3.org/1999/xlink", ""), remote
    doc = json.loads((run / "run.json").read_text())
    data = _data(run / "replay.html")
    assert data["poses"] == doc["trajectory"]["poses"]
    np.testing.assert_allclose(data["perceptions"], doc["trajectory"]["perceptions"], atol=1e-5)
    steps = len(doc["trajectory"]["behaviours"])
    rec = doc["trajectory"]["recall"]
    assert len(rec["saliency"]) == steps and rec["k"] == 5
    # The recall summary is what the navigator commanded where it was in charge.
    nav_steps = [i for i, b in enumerate(doc["trajectory"]["behaviours"]) if b == 0]
    np.testing.assert_allclose(
        np.array(rec["fused"])[nav_steps], np.array(doc["trajectory"]["motors"])[nav_steps], atol=2e-5
    )
    # Equation 6: the weighted terms add up to the fused command, once the history is full.
    w, e = np.array(rec["weights"][-1], dtype=float), np.array(rec["estimates"][-1], dtype=float)
    np.testing.assert_allclose((w[:, None] * e).sum(0), rec["fused"][-1], atol=1e-3)
    # Bumps against the arena at each pose.
    arena = psdm.Arena.load(ARENA)
    for i in (0, steps // 2):
        bits = sum(1 << j for j, b in enumerate(arena.sense(tuple(doc["trajectory"]["poses"][i])).bump) if b)
        assert data["bumps"][i] == bits


def test_show_replays_a_run_and_a_results_trajectory(run, tmp_path):
    runner = CliRunner()
    r = runner.invoke(app, ["show", str(run / "run.json"), "--html", str(tmp_path / "again.html")])
    assert r.exit_code == 0, r.output
    assert _data(tmp_path / "again.html")["poses"] == _data(run / "replay.html")["poses"]
    res = tmp_path / "res"
    r = runner.invoke(
        app,
        [
            "eval",
            "--suite",
            "aliasing",
            "--trials",
            "2",
            "--methods",
            "self-organizing,nearest-neighbour",
            "-o",
            str(res),
            "--quiet",
        ],
    )
    assert r.exit_code == 0, r.output
    doc = json.loads((res / "results.json").read_text())
    kept = [t for t in doc["suites"][0]["trajectories"] if t["method"] == "nearest-neighbour"]
    out = tmp_path / "nn.html"
    r = runner.invoke(
        app,
        ["show", str(res / "results.json"), "--html", str(out), "--method", "nearest-neighbour", "--trajectory", "1"],
    )
    assert r.exit_code == 0, r.output
    data = _data(out)
    np.testing.assert_allclose(data["poses"], np.round(np.array(kept[1]["poses"], dtype=float), 4))
    assert data["recall"] is None and "recomputed" in data["readings"]
    # The header states the trial's goal and how it ended.
    assert f"to {kept[1]['route']}: {kept[1]['outcome']}" in data["title"], data["title"]
    # The page holds every kept trajectory of the suite, each method's in order,
    # and opens on the one asked for.
    page = _page(out)
    everything = doc["suites"][0]["trajectories"]
    assert len(page["trials"]) == len(everything)
    assert [t["method"] for t in page["trials"]] == [t["method"] for t in everything]
    for shown, kept_one in zip(page["trials"], everything, strict=True):
        np.testing.assert_allclose(shown["poses"], np.round(np.array(kept_one["poses"], dtype=float), 4))
    assert page["trials"][page["initial"]]["method"] == "nearest-neighbour"
    assert page["trials"][page["initial"]]["label"].startswith("1: to ")
    text = out.read_text()
    assert all(f'id="trial-{i}"' in text for i in range(len(everything)))
    r = runner.invoke(
        app,
        ["show", str(res / "results.json"), "--html", str(out), "--method", "nearest-neighbour", "--trajectory", "99"],
    )
    assert r.exit_code == 2 and "--trajectory 99" in r.output


def _png_pixel(png: bytes, x: int, y: int) -> tuple[int, int, int]:
    """The RGB of one pixel of a PNG screenshot (8-bit RGB or RGBA, no interlace)."""
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(png):
        (n,) = struct.unpack(">I", png[pos : pos + 4])
        kind, body = png[pos + 4 : pos + 8], png[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and ctype in (2, 6)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), width * bpp
    rows, prev = [], bytearray(stride)
    for r in range(height):
        f, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1 : (r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
        if r == y:
            return tuple(line[x * bpp : x * bpp + 3])  # type: ignore[return-value]
    raise AssertionError("pixel outside the image")


def _browser():
    extra("selenium")
    from selenium import webdriver

    binary, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if binary is None or driver is None:
        import os

        if os.environ.get("PSDM_EXTRAS") == "required":
            pytest.fail("no chromium/chromedriver on this machine; the Makefile installs Debian's")
        pytest.skip("no chromium/chromedriver on this machine (Debian's chromium and chromium-driver)")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = binary
    for a in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--window-size=1400,1000",
        "--force-device-scale-factor=1",
    ):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(driver), options=opts)


def test_in_a_real_browser_the_robot_is_drawn_at_the_steps_pose(run):
    data = _data(run / "replay.html")
    browser = _browser()
    try:
        browser.get((run / "replay.html").as_uri())
        steps = browser.execute_script("return window.psdmReplay.steps")
        assert steps == len(data["poses"]) - 1
        for k in (steps // 3, steps - 5):
            # Move the slider as a user would: set it and fire its input event.
            browser.execute_script(
                "const s = document.getElementById('slider'); s.value = arguments[0];"
                "s.dispatchEvent(new Event('input'));",
                k,
            )
            assert browser.execute_script("return window.psdmReplay.step") == k
            x, y, h = data["poses"][k]
            r = data["robot"]
            cx, cy = x + r["body_offset_m"] * np.cos(h), y + r["body_offset_m"] * np.sin(h)
            # The body centre in screen pixels, from the SVG's own transform.
            sx, sy = browser.execute_script(
                "const svg = document.querySelector('#arena svg'), pt = svg.createSVGPoint();"
                "const [px, py] = window.psdmReplay.pixel(arguments[0], arguments[1]); pt.x = px; pt.y = py;"
                "const q = pt.matrixTransform(svg.getScreenCTM()); return [q.x, q.y];",
                cx,
                cy,
            )
            box = browser.execute_script(
                "const b = document.getElementById('robot').getBoundingClientRect();"
                "return [b.x + b.width / 2, b.y + b.height / 2];"
            )
            assert abs(box[0] - sx) < 2 and abs(box[1] - sy) < 2
            # A pixel inside the body, a quarter length behind its centre (the heading
            # line runs from the centre forward): the robot's fill.
            bx, by = browser.execute_script(
                "const svg = document.querySelector('#arena svg'), pt = svg.createSVGPoint();"
                "const [px, py] = window.psdmReplay.pixel(arguments[0], arguments[1]); pt.x = px; pt.y = py;"
                "const q = pt.matrixTransform(svg.getScreenCTM()); return [q.x, q.y];",
                cx - r["length_m"] / 4 * np.cos(h),
                cy - r["length_m"] / 4 * np.sin(h),
            )
            pixel = _png_pixel(browser.get_screenshot_as_png(), round(bx), round(by))
            assert max(abs(a - b) for a, b in zip(pixel, ROBOT_FILL, strict=True)) < 40, (k, pixel)
        # Keyboard: End goes to the last step, Home back to the first.
        from selenium.webdriver.common.keys import Keys

        body = browser.find_element("tag name", "body")
        body.send_keys(Keys.END)
        assert browser.execute_script("return window.psdmReplay.step") == steps
        body.send_keys(Keys.HOME)
        assert browser.execute_script("return window.psdmReplay.step") == 0
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
    finally:
        browser.quit()


HOSTILE_ARENA = '@DATA@ @JS@ @CSS@ <script>window.pwned = "name"</script>'
HOSTILE_ROUTE = '<img src=x onerror="window.pwned = 1">'


def _hostile_arena(tmp_path: Path) -> Path:
    """The example aliasing arena with its name and route A's name carrying markup and
    the page's own template markers."""
    text = Path(ARENA).read_text()
    text = text.replace('name = "aliasing"', f"name = {json.dumps(HOSTILE_ARENA)}", 1)
    text = text.replace('name = "A"', f"name = {json.dumps(HOSTILE_ROUTE)}", 1)
    path = tmp_path / "hostile.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    """A belief navigator's replay on the hostile arena (the belief table lists the
    route names) and a forged run.json replayed through `psdm show --html`."""
    d = tmp_path_factory.mktemp("hostile")
    arena = _hostile_arena(d)
    runner = CliRunner()
    train = ["train", str(arena), "-o", str(d / "m.psdm"), "--history", "2", "--locations", "300"]
    r = runner.invoke(app, [*train, "--demos-per-route", "2", "--destination", "belief", "--quiet"])
    assert r.exit_code == 0, r.output
    x, y, h = psdm.Arena.load(arena).start_pose("C")
    nav = ["navigate", str(d / "m.psdm"), str(arena), "--start", f"{x},{y},{h}", "--goal", "C"]
    r = runner.invoke(app, [*nav, "--max-steps", "60", "-o", str(d / "run.json"), "--html", str(d / "replay.html")])
    assert r.exit_code == 0, r.output
    doc = json.loads((d / "run.json").read_text())
    doc["metrics"]["outcome"], doc["goal"] = HOSTILE_ROUTE, HOSTILE_ROUTE
    (d / "forged.json").write_text(json.dumps(doc))
    r = runner.invoke(app, ["show", str(d / "forged.json"), "--html", str(d / "forged.html")])
    assert r.exit_code == 0, r.output
    return d


def test_names_reach_the_page_as_text_never_as_markup(hostile):
    for page in ("replay.html", "forged.html"):
        text = (hostile / page).read_text()
        # No template marker was expanded inside a name, and the page's data carries
        # no character that could end its <script> element.
        assert text.count('<script type="application/json" id="psdm-data">') == 1
        assert text.count("</script>") == 2
        data = _data(hostile / page)
        assert HOSTILE_ARENA in data["title"]
        assert "<img" not in text.split('id="psdm-data">')[1].split("</script>")[0]
    assert HOSTILE_ROUTE in _data(hostile / "replay.html")["destinations"]


def test_in_a_real_browser_hostile_names_run_no_script(hostile):
    browser = _browser()
    try:
        for page in ("replay.html", "forged.html"):
            browser.get((hostile / page).as_uri())
            steps = browser.execute_script("return window.psdmReplay.steps")
            for k in (0, steps // 2, steps):
                browser.execute_script(
                    "const s = document.getElementById('slider'); s.value = arguments[0];"
                    "s.dispatchEvent(new Event('input'));",
                    k,
                )
            assert browser.execute_script("return window.pwned === undefined"), page
            assert browser.execute_script("return document.querySelectorAll('#panel img, #panel script').length") == 0
            heading = browser.execute_script("return document.querySelector('h1').textContent")
            assert HOSTILE_ARENA in heading, heading
            errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
            assert errors == [], (page, errors)
    finally:
        browser.quit()


@pytest.fixture(scope="module")
def results_page(tmp_path_factory):
    """The replay of a small evaluation's kept trajectories (two methods)."""
    d = tmp_path_factory.mktemp("results-replay")
    runner = CliRunner()
    methods = "self-organizing,nearest-neighbour"
    r = runner.invoke(
        app, ["eval", "--suite", "aliasing", "--trials", "2", "--methods", methods, "-o", str(d), "--quiet"]
    )
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["show", str(d / "results.json"), "--html", str(d / "replay.html"), "--quiet"])
    assert r.exit_code == 0, r.output
    return d / "replay.html"


def test_in_a_real_browser_the_pickers_switch_methods_and_trials(results_page):
    data = _page(results_page)
    browser = _browser()
    try:
        browser.get(results_page.as_uri())
        assert browser.execute_script("return window.psdmReplay.trials") == len(data["trials"]) > 1
        methods = browser.execute_script("return [...document.getElementById('method').options].map(o => o.value)")
        assert methods == list(dict.fromkeys(t["method"] for t in data["trials"]))
        # Pick the other method, then its second trial, as a user would.
        other = methods[1] if data["trials"][data["initial"]]["method"] == methods[0] else methods[0]
        pick = (
            "const s = document.getElementById(arguments[0]); s.value = arguments[1];"
            "s.dispatchEvent(new Event('change'));"
        )
        browser.execute_script(pick, "method", other)
        first = next(i for i, t in enumerate(data["trials"]) if t["method"] == other)
        assert browser.execute_script("return window.psdmReplay.trial") == first
        second = [i for i, t in enumerate(data["trials"]) if t["method"] == other][1]
        browser.execute_script(pick, "trial", str(second))
        assert browser.execute_script("return window.psdmReplay.trial") == second
        assert browser.execute_script("return window.psdmReplay.steps") == len(data["trials"][second]["poses"]) - 1
        # Only the chosen trial's path shows, and the heading names it.
        shown = browser.execute_script(
            "return [...document.querySelectorAll('g.trial')].filter(g => g.getAttribute('visibility') !== 'hidden')"
            ".map(g => g.id)"
        )
        assert shown == [f"trial-{second}"]
        assert (
            browser.execute_script("return document.querySelector('h1').textContent") == data["trials"][second]["title"]
        )
        # The robot stands at that trial's first pose.
        x, y, h = data["trials"][second]["poses"][0]
        r = data["robot"]
        cx, cy = x + r["body_offset_m"] * np.cos(h), y + r["body_offset_m"] * np.sin(h)
        want = browser.execute_script("return window.psdmReplay.pixel(arguments[0], arguments[1])", cx, cy)
        got = browser.execute_script(
            "const b = document.getElementById('robot').getBBox(); return [b.x + b.width / 2, b.y + b.height / 2];"
        )
        assert abs(got[0] - want[0]) < 1.5 and abs(got[1] - want[1]) < 1.5
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
    finally:
        browser.quit()


def test_in_a_real_browser_the_steering_says_which_way(run):
    data = _data(run / "replay.html")
    steer = np.array(data["motors"])[:, 1]
    left, right = int(np.argmax(steer)), int(np.argmin(steer))
    assert steer[left] > 0.01 and steer[right] < -0.01
    browser = _browser()
    try:
        browser.get((run / "replay.html").as_uri())
        for k, side in ((left, "left"), (right, "right")):
            browser.execute_script("window.psdmReplay.setStep(arguments[0])", k)
            assert browser.execute_script("return document.getElementById('steerside').textContent") == side
            bar = browser.execute_script(
                "const b = document.getElementById('steerbar'); return [+b.getAttribute('x'), b.getAttribute('class')]"
            )
            assert (bar[0] >= 60) == (side == "left") and (bar[1] == "right") == (side == "right")
    finally:
        browser.quit()


def test_in_a_real_browser_a_laser_robots_scan_is_drawn_as_its_bins(tmp_path):
    """The replay of a laser robot: one ray per range bin from the body centre, as
    long as the bin's least range, at the bin's angle; no photoreceptor rays, no
    bump marks, the motor rows named v and omega."""
    arena, traj = laser_run(tmp_path, [], 30, ["--html", str(tmp_path / "r.html")])
    browser = _browser()
    try:
        browser.get((tmp_path / "r.html").as_uri())
        k = 10
        browser.execute_script("window.psdmReplay.setStep(arguments[0])", k)
        rays = browser.execute_script(
            "return [...document.querySelectorAll('#rays line.scan')].map(l => "
            "[+l.getAttribute('x1'), +l.getAttribute('y1'), +l.getAttribute('x2'), +l.getAttribute('y2')]);"
        )
        assert len(rays) == 24
        px, py, heading = traj["poses"][k]
        for j, (x1, y1, x2, y2) in enumerate(rays):
            a = heading + arena.scan_bin_angles[j]
            v = traj["perceptions"][k][j]
            want = browser.execute_script(
                "const P = window.psdmReplay.pixel;"
                "return [P(arguments[0], arguments[1]), P(arguments[2], arguments[3])];",
                px,
                py,
                px + v * np.cos(a),
                py + v * np.sin(a),
            )
            np.testing.assert_allclose([x1, y1, x2, y2], [*want[0], *want[1]], atol=0.5)
        assert browser.execute_script("return document.querySelectorAll('#bumps circle').length") == 0
        assert browser.find_element("id", "m1name").text == "omega"
        errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
        assert errors == []
    finally:
        browser.quit()
