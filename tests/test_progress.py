"""Progress without a terminal: plain lines on stderr, before the command ends."""

from __future__ import annotations

import io
import re
import subprocess
import sys

from psdm.examples import example_arena_path
from psdm_cli.progress import ProgressLines

LINE = re.compile(r"^psdm (eval|train): .+ \(\d+ s\)$")


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_lines_come_at_most_every_few_seconds_the_first_and_last_always():
    out, clock = io.StringIO(), Clock()
    with ProgressLines("eval", out, every=5.0, first=0.0, clock=clock) as bar:
        task = bar.add_task("aliasing", total=10)
        for step in range(9):  # 9 updates within 4 s: rate-limited
            clock.t = 0.5 * step
            bar.update(task, advance=1, description=f"trials {step}")
        clock.t = 6.0
        bar.update(task, advance=0, description="trials 9")  # 5 s since the last line
        clock.t = 6.5
        bar.update(task, advance=1)  # the last step is always written
    lines = out.getvalue().splitlines()
    assert lines == [
        "psdm eval: aliasing 0/10 (0 s)",
        "psdm eval: trials 9 9/10 (6 s)",
        "psdm eval: trials 9 10/10 (6 s)",
    ]
    assert all(LINE.match(line) for line in lines)


def test_a_pending_phase_is_written_when_the_command_ends():
    out, clock = io.StringIO(), Clock()
    with ProgressLines("train", out, every=5.0, first=1.0, clock=clock) as bar:
        bar.phase("recording")  # too soon: within the first second
        clock.t = 1.5
        bar.phase("training")
        clock.t = 2.0
        bar.phase("measuring")  # too soon after the last line
    assert out.getvalue().splitlines() == ["psdm train: training (2 s)", "psdm train: measuring (2 s)"]


def test_a_command_that_fails_at_once_writes_no_progress_line():
    out, clock = io.StringIO(), Clock()
    try:
        with ProgressLines("train", out, clock=clock) as bar:
            bar.phase("reading 1 bag(s)")
            clock.t = 0.2
            raise ValueError("a bad bag")
    except ValueError:
        pass
    assert out.getvalue() == ""


def test_eval_through_a_pipe_prints_progress_before_it_ends(tmp_path):
    # The told-goal method's long trials from anywhere: seconds of work after the first line.
    args = ["eval", "--suite", "aliasing", "--trials", "20", "--no-cache", "-o", str(tmp_path)]
    args += ["--methods", "predictive-h8-uniform-goal"]
    with subprocess.Popen(
        [sys.executable, "-m", "psdm_cli", *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    ) as proc:
        assert proc.stderr is not None
        first = proc.stderr.readline().rstrip("\n")
        running = proc.poll() is None
        rest = proc.stderr.read()
    assert proc.returncode == 0, rest
    total = re.fullmatch(r"psdm eval: aliasing.* 0/(\d+) \(\d+ s\)", first)
    assert total, first
    assert running, "the first progress line came only when eval had ended"
    lines = [first, *rest.splitlines()]
    assert all(LINE.match(line) for line in lines), lines
    n = total.group(1)
    assert lines[-1].startswith("psdm eval: aliasing: trials of ") and f" {n}/{n} " in lines[-1]


def test_train_through_a_pipe_names_its_phases(tmp_path):
    arena = example_arena_path("homing")
    args = ["train", str(arena), "-o", str(tmp_path / "m.psdm"), "--demos-per-route", "2"]
    done = subprocess.run([sys.executable, "-m", "psdm_cli", *args], capture_output=True, text=True, check=True)
    lines = done.stderr.splitlines()
    assert lines and all(LINE.match(line) for line in lines), lines
    assert lines[-1].startswith("psdm train: measuring the training error")
    quiet = subprocess.run([sys.executable, "-m", "psdm_cli", *args, "--quiet"], capture_output=True, text=True)
    assert quiet.returncode == 0 and quiet.stderr == ""
