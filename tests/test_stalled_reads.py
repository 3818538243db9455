"""Ctrl-C answers while psdm waits on a stalled mount: every user file (arena,
model, log, document) is read on a thread of its own, so the command still ends
with "psdm: interrupted" and exit status 130. The stalled mount is a FUSE file
system whose reads never answer (tests/stall_fs.py); it needs root and
/dev/fuse, and the test is skipped, with the reason, without them."""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from psdm.examples import example_arena_path

HERE = Path(__file__).resolve().parent
NAMES = ("arena.toml", "model.psdm", "demo.csv", "demo.npz", "run.json")


def _can_mount() -> str | None:
    if not os.path.exists("/dev/fuse"):
        return "no /dev/fuse"
    if os.geteuid() != 0:
        return "mounting a FUSE file system needs root"
    return None


@pytest.fixture
def stalled(tmp_path_factory) -> Iterator[Path]:
    why = _can_mount()
    if why is not None:  # a property of the machine, not an extra to install: skipped
        pytest.skip(f"a stalled mount cannot be made here: {why}")
    mnt = tmp_path_factory.mktemp("stalled")
    server = subprocess.Popen(
        [sys.executable, str(HERE / "stall_fs.py"), str(mnt), *NAMES], stdout=subprocess.PIPE, text=True
    )
    try:
        assert server.stdout is not None
        line = server.stdout.readline().strip()
        if line != "ready":
            server.wait(5)
            pytest.skip(f"a stalled mount cannot be made here: the FUSE server said {line!r}")
        yield mnt
    finally:
        server.kill()  # aborts the connection: any read still waiting fails
        server.wait()
        libc = ctypes.CDLL(None, use_errno=True)
        libc.umount2(str(mnt).encode(), 2)  # MNT_DETACH
        if server.stdout is not None:
            server.stdout.close()


@contextlib.contextmanager
def _started(args: list[str]) -> Iterator[subprocess.Popen[str]]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "psdm_cli", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


def _interrupted(args: list[str]) -> tuple[int, str, float]:
    """Starts psdm, presses Ctrl-C once it waits on the stalled read, and returns
    its exit status, its stderr and how long it took to end after the signal."""
    with _started(args) as proc:
        time.sleep(2.0)  # past start-up; the read is waiting by now
        assert proc.poll() is None, proc.communicate()
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        try:
            _, err = proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            return -1, "still waiting 10 s after Ctrl-C", time.monotonic() - t0
        return proc.returncode, err, time.monotonic() - t0


@pytest.mark.parametrize(
    "command",
    [
        "train ARENA -o OUT/m.psdm",  # the arena: Rust
        "navigate MODEL EXAMPLE --start 1,1.2,0.4 -o OUT/run.json",  # the model file: Rust
        "train --log CSV -o OUT/m.psdm",  # a log: Python
        "train --log NPZ -o OUT/m.psdm",
        "show RUN -o OUT/run.svg",  # a document: Python
        "eval --suite homing --arena ARENA -o OUT/res",  # eval's arena
    ],
)
def test_ctrl_c_ends_a_command_that_waits_on_a_stalled_file(stalled, tmp_path, command):
    subs = {
        "ARENA": stalled / "arena.toml",
        "MODEL": stalled / "model.psdm",
        "CSV": stalled / "demo.csv",
        "NPZ": stalled / "demo.npz",
        "RUN": stalled / "run.json",
        "EXAMPLE": example_arena_path("aliasing"),
        "OUT": tmp_path,
    }
    args = []
    for word in command.split():
        for key, value in subs.items():
            word = word.replace(key, str(value))
        args.append(word)
    code, err, took = _interrupted(args)
    assert code == 130, (code, err)
    assert err.strip().splitlines()[-1] == "psdm: interrupted", err
    assert took < 3.0, took
    assert list(tmp_path.iterdir()) == [], "an interrupted command left output"
