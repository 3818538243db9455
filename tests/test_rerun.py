"""psdm.rerun: `psdm navigate --rerun` and `psdm show run.json --rerun` write a
Rerun recording; read back with Rerun's own dataframe API (a local server over the
.rrd), it holds the run's poses, sensors, motors and behaviours at every step."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

import psdm
from psdm.experiments.suites import builtin_arena

from conftest import extra, laser_run

rr = extra("rerun")
extra("datafusion")  # Rerun's dataframe API (rerun-sdk[catalog]) reads the recording back
from psdm_cli.main import app  # noqa: E402

ARENA = str(builtin_arena("aliasing"))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("rerun")
    runner = CliRunner()
    model = d / "m.psdm"
    r = runner.invoke(
        app,
        [
            "train",
            ARENA,
            "-o",
            str(model),
            "--memory",
            "self-organizing",
            "--locations",
            "300",
            "--epochs",
            "1",
            "--demos-per-route",
            "1",
            "--quiet",
        ],
    )
    assert r.exit_code == 0, r.output
    x, y, h = psdm.Arena.load(ARENA).start_pose("B")
    args = ["navigate", str(model), ARENA, "--start", f"{x},{y},{h}", "--goal", "B", "--max-steps", "80", "--seed", "4"]
    r = runner.invoke(app, [*args, "-o", str(d / "run.json"), "--rerun", str(d / "run.rrd"), "--quiet"])
    assert r.exit_code == 0, r.output
    return d


def _table(path):
    with rr.server.Server(datasets={"d": [str(path)]}) as server:
        client = server.client()  # kept alive until the query has run
        dataset = client.get_dataset("d")
        return dataset.reader(index="sim_time").to_pandas()


def test_the_recording_holds_every_step_of_the_run(run):
    doc = json.loads((run / "run.json").read_text())
    traj = doc["trajectory"]
    poses, steps = np.array(traj["poses"]), len(traj["behaviours"])
    assert steps > 10
    t = _table(run / "run.rrd")
    dt = psdm.Arena.load(ARENA).config["robot"]["dt_secs"]
    secs = t["sim_time"].dt.total_seconds().to_numpy()
    np.testing.assert_allclose(secs, np.arange(steps + 1) * dt)
    k = steps // 2
    row = t.iloc[k]
    np.testing.assert_allclose(row["/world/robot/position:Points2D:positions"][0], poses[k, :2], rtol=1e-6)
    assert row["/robot/pose/heading_rad:Scalars:scalars"][0] == pytest.approx(poses[k, 2])
    for j, name in ((0, "photo_0"), (7, "tilted_1"), (15, "ir_3")):
        assert row[f"/sensors/perception/{name}:Scalars:scalars"][0] == pytest.approx(traj["perceptions"][k][j])
    assert row["/motor/steering_rad:Scalars:scalars"][0] == pytest.approx(traj["motors"][k][1])
    assert row["/behaviour/layer:Scalars:scalars"][0] == traj["behaviours"][k]
    for path in (
        "/world/arena/walls:LineStrips2D:strips",
        "/world/arena/light:Points2D:positions",
        "/world/arena/routes/B:LineStrips2D:strips",
    ):
        assert path in t.columns
    assert {f"/sensors/bump/{i}:Scalars:scalars" for i in range(5)} <= set(t.columns)
    # Every step has its row of scalars; the last pose has no step after it.
    assert t["/motor/speed_m_per_s:Scalars:scalars"].notna().sum() == steps


def test_show_writes_the_same_recording_from_run_json(run, tmp_path):
    r = CliRunner().invoke(app, ["show", str(run / "run.json"), "--rerun", str(tmp_path / "again.rrd"), "--json"])
    assert r.exit_code == 0, r.output
    a, b = _table(run / "run.rrd"), _table(tmp_path / "again.rrd")
    assert list(a.columns) == list(b.columns) and len(a) == len(b)
    cols = [c for c in a.columns if c.endswith(":scalars") or c.endswith(":positions")]
    for c in cols:
        assert a[c].astype(str).tolist() == b[c].astype(str).tolist(), c


def test_what_cannot_be_recorded_is_a_one_line_error(run, tmp_path):
    doc = json.loads((run / "run.json").read_text())
    del doc["trajectory"]["perceptions"]
    old = tmp_path / "old.json"
    old.write_text(json.dumps(doc))
    runner = CliRunner()
    r = runner.invoke(app, ["show", str(old), "--rerun", str(tmp_path / "x.rrd")])
    assert r.exit_code == 2 and "perceptions" in r.output and len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "x.rrd").exists()
    r = runner.invoke(app, ["show", str(run / "run.json")])
    assert r.exit_code == 2 and "--rerun" in r.output


@pytest.mark.parametrize("field", ["motors", "perceptions", "behaviours"])
def test_non_numeric_data_is_a_one_line_error(run, tmp_path, field):
    doc = json.loads((run / "run.json").read_text())
    doc["trajectory"][field][1] = ["a", None] if field != "behaviours" else "x"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    r = CliRunner().invoke(app, ["show", str(bad), "--rerun", str(tmp_path / "x.rrd")])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit)
    assert not (tmp_path / "x.rrd").exists()


def test_a_laser_robots_recording_holds_its_scan_as_points(tmp_path):
    """A laser body: its 24 range bins as scalars and as a point cloud in the world
    (each bin's least range along its middle angle from the body centre), the
    differential drive's (v, omega), no bump switches."""
    arena, traj = laser_run(tmp_path, ["--memory", "self-organizing"], 40, ["--rerun", str(tmp_path / "run.rrd")])
    t = _table(tmp_path / "run.rrd")
    k = 5
    row = t.iloc[k]
    ranges = np.array(traj["perceptions"][k])
    assert row["/sensors/perception/range_3:Scalars:scalars"][0] == pytest.approx(ranges[3])
    pose = np.array(traj["poses"][k])
    angles = pose[2] + arena.scan_bin_angles
    seen = ranges < 3.5
    want = np.stack([pose[0] + ranges * np.cos(angles), pose[1] + ranges * np.sin(angles)], axis=1)[seen]
    np.testing.assert_allclose(np.asarray(row["/world/robot/scan:Points2D:positions"].tolist()), want, atol=1e-4)
    assert row["/motor/omega_rad_per_s:Scalars:scalars"][0] == pytest.approx(traj["motors"][k][1])
    assert not any(c.startswith("/sensors/bump/") for c in t.columns)
    assert "/world/arena/light:Points2D:positions" not in t.columns
