"""The simulator from Python: arenas, sensing, recording, trials, navigators."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import psdm

ROOT = Path(__file__).resolve().parents[1]
ARENAS = ROOT / "examples" / "arenas"


@pytest.fixture(scope="module")
def homing() -> psdm.Arena:
    return psdm.Arena.load(ARENAS / "homing.toml")


@pytest.fixture(scope="module")
def aliasing() -> psdm.Arena:
    return psdm.Arena.load(ARENAS / "aliasing.toml")


OPEN = """
name = "open"
[arena]
size = [20.0, 20.0]
[light]
position = [10.0, 10.0]
intensity = 2.0
"""


def test_photoreceptors_follow_cos_over_r_squared():
    """Independent numpy computation of every horizontal receptor's reading."""
    a = psdm.Arena.from_toml(OPEN)
    cfg = a.config
    off = cfg["robot"]["body_offset_m"]
    rad = cfg["sensors"]["photo_mount_radius_m"]
    angles = np.radians(cfg["sensors"]["photo_angles_deg"])
    rng = np.random.default_rng(0)
    for _ in range(20):
        x, y, h = rng.uniform(2, 18), rng.uniform(2, 18), rng.uniform(-np.pi, np.pi)
        r = a.sense((x, y, h))
        centre = np.array([x + off * np.cos(h), y + off * np.sin(h)])
        for i, ang in enumerate(angles):
            d = np.array([np.cos(h + ang), np.sin(h + ang)])
            v = np.array([10.0, 10.0]) - (centre + rad * d)
            dist = np.linalg.norm(v)
            expected = max(0.0, 2.0 * (d @ v) / dist / dist**2)
            assert r.photo[i] == pytest.approx(expected, rel=1e-12, abs=1e-15)
        ref = cfg["sensors"]["reference_intensity"]
        np.testing.assert_allclose(r.perception[:6], np.log10(1 + r.photo / ref), rtol=1e-12)
        np.testing.assert_array_equal(r.perception[6:12], r.tilted)
        np.testing.assert_allclose(r.perception[12:], np.log10(1 + r.ir / ref), rtol=1e-12)


def test_sense_shapes_and_noise(homing):
    r = homing.sense((2.0, 2.0, 0.3))
    assert r.bump.shape == (5,) and r.bump.dtype == bool
    assert r.photo.shape == (6,) and r.tilted.shape == (6,) and r.ir.shape == (4,)
    assert r.perception.shape == (16,)
    a = homing.sense((2.0, 2.0, 0.3), noise=True, seed=1)
    b = homing.sense((2.0, 2.0, 0.3), noise=True, seed=1)
    c = homing.sense((2.0, 2.0, 0.3), noise=True, seed=2)
    np.testing.assert_array_equal(a.perception, b.perception)
    assert not np.array_equal(a.perception, c.perception)
    assert not np.array_equal(a.perception, r.perception)


@pytest.mark.parametrize("name", ["homing", "aliasing"])
def test_teacher_records_every_route(name):
    arena = psdm.Arena.load(ARENAS / f"{name}.toml")
    for route in arena.route_names:
        d = arena.record(route, noise=True, seed=4)
        assert d.reached_goal and d.collisions == 0
        assert d.route == route
        T = len(d)
        assert d.pose.shape == (T, 3) and d.perception.shape == (T, 16) and d.motor.shape == (T, 2)
        gx, gy, gr = arena.goal(route)
        res = psdm.run_trial(arena, psdm.Teacher(arena, route), arena.start_pose(route), goal=route)
        assert res.outcome == "success" and res.collisions == 0
        assert np.hypot(res.poses[-1, 0] - gx, res.poses[-1, 1] - gy) <= gr


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_log_round_trip(tmp_path, aliasing, suffix):
    d = aliasing.record("B", noise=True, seed=9)
    path = tmp_path / f"demo{suffix}"
    psdm.save_log(d, path)
    back = psdm.load_log(path)
    assert back == d
    for name in ("time", "pose", "perception", "motor"):
        np.testing.assert_array_equal(getattr(back, name), getattr(d, name))


def test_log_errors(tmp_path, aliasing):
    d = aliasing.record("A", max_steps=5)
    bad = tmp_path / "bad.csv"
    bad.write_text(d.to_csv().replace("heading", "yaw"))
    with pytest.raises(psdm.LogError, match="bad.csv: missing column 'heading'"):
        psdm.load_log(bad)
    npz = tmp_path / "bad.npz"
    np.savez(npz, perception=d.perception)
    with pytest.raises(psdm.LogError, match=r"bad.npz: missing array\(s\) \['motor', 'pose'\]"):
        psdm.load_log(npz)
    with pytest.raises(psdm.LogError, match="unknown log format '.txt'"):
        psdm.load_log(tmp_path / "x.txt")
    P = d.perception.copy()
    P[1, 3] = np.nan
    with pytest.raises(psdm.LogError, match="step 1, column 'photo_3'"):
        psdm.Demonstration(P, d.motor)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ('[[routes]]\nname = "A"\nwaypoints = [[1.0, 1.0]]\n', r"routes\[0\] 'A': has 1 waypoint"),
        ('[[routes]]\nname = "A"\nwaypoints = [[1.0, 1.0], [25.0, 1.0]]\n', "outside the walls"),
        ("[floor]\ngrey = 2.0\n", r"floor.grey: grey = 2: a grey level must lie in \[0, 1\]"),
        (
            "[[beacons]]\nposition = [3.0, 3.0]\n",
            r"beacons\[0\].position: \[3.0, 3.0\] lies inside",
        ),
        ("[robot]\nwheelbase = 0.3\n", "unknown field `wheelbase`"),
    ],
)
def test_arena_errors(edit, message):
    text = OPEN + "[[obstacles]]\ncenter = [3.0, 3.0]\nside = 1.0\n" + edit
    with pytest.raises(psdm.ArenaError, match=message):
        psdm.Arena.from_toml(text, "mine.toml")


def test_missing_arena_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="none.toml"):
        psdm.Arena.load(tmp_path / "none.toml")


def test_trial_arguments(homing, aliasing):
    with pytest.raises(psdm.ParameterError, match="start: pose .* inside a wall or an obstacle"):
        psdm.run_trial(homing, psdm.Teacher(homing, "south"), (3.0, 3.0, 0.0))
    with pytest.raises(psdm.ParameterError, match="'Z' is not a route of arena 'aliasing'"):
        psdm.Teacher(aliasing, "Z")
    with pytest.raises(psdm.ParameterError, match="has no \\[home\\]"):
        psdm.run_trial(aliasing, psdm.Teacher(aliasing, "A"), aliasing.start_pose("A"))


def test_callable_controller_and_layers(homing):
    """A controller that drives straight ahead: the layers take over near obstacles."""
    calls = []

    class Straight:
        def reset(self) -> None:
            calls.append("reset")

        def __call__(self, perception, pose):
            assert perception.shape == (16,) and pose.shape == (3,)
            return (0.3, 0.0)

    res = psdm.run_trial(homing, Straight(), (1.5, 3.0, 0.0), goal=(9.0, 9.0, 0.3), max_steps=300)
    assert calls == ["reset"]
    assert res.steps > 0 and res.poses.shape == (res.steps + 1, 3)
    assert set(np.unique(res.behaviours)) <= {0, 1, 2}
    assert res.avoidance_steps > 0  # it met the obstacle at (3, 3) or a wall
    np.testing.assert_array_equal(res.motors[res.behaviours == 0], [[0.3, 0.0]] * int(np.sum(res.behaviours == 0)))

    def broken(perception, pose):
        raise RuntimeError("controller failed")

    with pytest.raises(RuntimeError, match="controller failed"):
        psdm.run_trial(homing, broken, (1.5, 3.0, 0.0))


def test_wrong_goal_is_reported(aliasing):
    teacher = psdm.Teacher(aliasing, "A")
    res = psdm.run_trial(aliasing, teacher, aliasing.start_pose("A"), goal="B", other_goals=["A"])
    assert res.outcome == "wrong_goal" and res.reached == "A" and not res.success


SCRIPT = """
import hashlib, numpy as np, psdm
a = psdm.Arena.load({path!r})
demos = [a.record(r, noise=True, seed=i) for i, r in enumerate(a.route_names)]
nav = psdm.Navigator.fit(psdm.PredictiveSDM(locations=128, history=4), demos)
starts = np.array([a.start_pose(r) for r in a.route_names] * 3)
res = psdm.run_trials(a, nav, starts, goal="home", seeds=7, max_steps=200)
h = hashlib.sha256()
for r in res:
    h.update(r.poses.tobytes()); h.update(r.behaviours.tobytes())
print(h.hexdigest())
"""


def test_trial_batches_same_with_one_and_two_threads():
    code = SCRIPT.format(path=str(ARENAS / "homing.toml"))
    out = []
    for threads in ("1", "2"):
        env = dict(os.environ, RAYON_NUM_THREADS=threads)
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out.append(r.stdout.strip())
    assert len(out[0]) == 64 and out[0] == out[1]


def test_navigator_round_trip(tmp_path, aliasing):
    demos = [aliasing.record(r) for r in aliasing.route_names]
    mem = psdm.PredictiveSDM(locations=64, history=3)
    nav = psdm.Navigator.fit(mem, demos, epochs=2)
    assert mem.fitted  # fitted in place
    P = np.concatenate([d.perception for d in demos])
    M = np.concatenate([d.motor for d in demos])
    np.testing.assert_allclose(nav.perception_center, P.mean(0))
    # A constant column (the teacher's cruise speed) gets scale 1.
    std = M.std(0)
    np.testing.assert_allclose(nav.motor_scale, np.where(std > 1e-12, std, 1.0))
    nav.save(tmp_path / "nav.psdm", metadata={"routes": aliasing.route_names})
    back = psdm.Navigator.load(tmp_path / "nav.psdm")
    assert psdm.Navigator.load_metadata(tmp_path / "nav.psdm") == {"routes": aliasing.route_names}
    for p in demos[0].perception[:20]:
        np.testing.assert_array_equal(back.act(p), nav.act(p))
    # The navigator's action is the memory's on scaled input, scaled back.
    nav.reset()
    direct = mem.predict((demos[1].perception - nav.perception_center) / nav.perception_scale)
    acts = np.stack([nav.act(p) for p in demos[1].perception])
    np.testing.assert_allclose(acts, direct * nav.motor_scale + nav.motor_center, atol=1e-12)
    with pytest.raises(psdm.ModelFileError, match="without navigator scalers"):
        mem.save(tmp_path / "plain.psdm")
        psdm.Navigator.load(tmp_path / "plain.psdm")


def test_nearest_neighbour_lookup(tmp_path, aliasing):
    demos = [aliasing.record(r) for r in aliasing.route_names]
    table = psdm.NearestNeighbour()
    nav = psdm.Navigator.fit(table, demos)
    assert len(table) == sum(len(d) for d in demos)
    # A stored perception answers with its own motor.
    d = demos[2]
    for t in (0, 10, 30):
        np.testing.assert_allclose(nav.act(d.perception[t]), d.motor[t], atol=1e-12)
    # Against a brute-force numpy lookup on scaled data.
    Z = (d.perception - nav.perception_center) / nav.perception_scale
    K = table.keys
    idx = [int(np.argmin(np.sum((K - z) ** 2, axis=1))) for z in Z[:40]]
    np.testing.assert_array_equal(table.predict(Z[:40]), table.values[idx])
    table.save(tmp_path / "nn.psdm")
    back = psdm.load(tmp_path / "nn.psdm")
    assert isinstance(back, psdm.NearestNeighbour)
    np.testing.assert_array_equal(back.keys, table.keys)
    res = psdm.run_trial(aliasing, nav, aliasing.start_pose("C"), goal="C", seed=1)
    assert res.steps > 0


def test_the_perception_layout_is_what_the_readings_are_made_of():
    """psdm.PERCEPTION_LAYOUT names each slice of the perception: the photo and IR
    values are log10(1 + I / reference) of the raw intensities, the tilted ones the
    greys as read (docs/simulator.md)."""
    arena = psdm.example_arena("aliasing")
    ref = arena.config["sensors"]["reference_intensity"]
    r = arena.sense((3.0, 4.0, 0.7))
    groups = {name: (start, stop) for name, start, stop, _ in psdm.PERCEPTION_LAYOUT}
    assert list(groups) == ["photo", "tilted", "ir"]
    assert groups["photo"][0] == 0 and groups["ir"][1] == len(r.perception) == 16
    raw = {"photo": np.log10(1 + r.photo / ref), "tilted": r.tilted, "ir": np.log10(1 + r.ir / ref)}
    for name, (start, stop) in groups.items():
        np.testing.assert_allclose(r.perception[start:stop], raw[name], rtol=1e-12, err_msg=name)


def test_a_demonstration_of_another_perception_is_refused_by_name():
    """Navigator.fit compares each Demonstration's layout with the navigator's,
    whether the two differ in their values' names or in their number."""
    rng = np.random.default_rng(0)
    m = rng.normal(size=(30, 2))
    plain = psdm.Demonstration(rng.normal(size=(30, 16)), m, layout=[("x", 0, 16, "1")])
    with pytest.raises(psdm.ParameterError, match=r"demonstrations\[0\]: its perception is .*; the navigator's is"):
        psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=8), [plain], layout=psdm.PERCEPTION_LAYOUT)
    short = psdm.Demonstration(rng.normal(size=(30, 8)), m)
    seed = psdm.Demonstration(rng.normal(size=(30, 16)), m)
    with pytest.raises(psdm.ParameterError, match=r"demonstrations\[1\]: its perception is"):
        psdm.Navigator.fit(psdm.SelfOrganizingSDM(locations=8), [seed, short])
