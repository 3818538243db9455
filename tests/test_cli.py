"""The command line: the console script is installed and answers."""

from __future__ import annotations

import subprocess
import sys

import psdm


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "psdm_cli", *args], capture_output=True, text=True, check=False)


def test_version():
    r = _run("--version")
    assert r.returncode == 0
    assert r.stdout.strip() == f"psdm {psdm.__version__}"


def test_help_lists_commands():
    r = _run("--help")
    assert r.returncode == 0
    assert "info" in r.stdout


def test_info_prints_defaults():
    r = _run("info")
    assert r.returncode == 0
    assert f"model format {psdm.FORMAT_VERSION}" in r.stdout
    assert f"temperature_end = {psdm.DEFAULTS['temperature_end']}" in r.stdout
