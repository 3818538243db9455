"""Every Python block of the README runs as pasted, in a fresh directory."""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_the_readme_has_python_blocks():
    assert len(BLOCKS) >= 2


@pytest.mark.parametrize("i", range(len(BLOCKS)))
def test_a_readme_block_runs_as_pasted(i, tmp_path):
    here = os.getcwd()
    os.chdir(tmp_path)  # no repository files on hand: only what the package ships
    try:
        exec(compile(BLOCKS[i], f"README.md block {i}", "exec"), {})  # noqa: S102
    finally:
        os.chdir(here)


def test_the_bundled_arenas_are_listed_and_printed():
    import json
    import subprocess
    import sys

    import psdm

    names = psdm.example_arena_names()
    assert names == ["aliasing", "branching", "homing", "lidar-aliasing", "lidar-homing"]
    assert psdm.example_arena("aliasing").name == "aliasing"
    with pytest.raises(psdm.ParameterError, match="expected one of aliasing, branching, homing, lidar-aliasing"):
        psdm.example_arena("nope")
    cli = [sys.executable, "-m", "psdm_cli", "arenas"]
    listed = json.loads(subprocess.run([*cli, "--json"], capture_output=True, text=True, check=True).stdout)
    assert [r["name"] for r in listed["arenas"]] == names
    shown = subprocess.run([*cli, "--show", "homing"], capture_output=True, text=True, check=True).stdout
    assert psdm.Arena.from_toml(shown, "shown").name == "homing"
