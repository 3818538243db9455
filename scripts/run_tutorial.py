"""Runs docs/tutorial.md's Python blocks in order, in one namespace, in an empty
directory, and copies the figures the tutorial shows into FIGURES_DIR:

    python scripts/run_tutorial.py docs/figures

tests/test_tutorial.py runs the same blocks (`run_blocks`) and checks what they
wrote."""

from __future__ import annotations

import os
import re
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

TUTORIAL = Path(__file__).resolve().parents[1] / "docs" / "tutorial.md"
#: The figures the tutorial shows: the file its blocks write -> its name in docs/figures.
SHOWN = {"tutorial-run.svg": "tutorial-run.svg", "results/aliasing-success.svg": "tutorial-success.svg"}


def blocks(text: str | None = None) -> list[str]:
    """The tutorial's Python blocks, in order."""
    return re.findall(r"```python\n(.*?)```", TUTORIAL.read_text() if text is None else text, flags=re.S)


def run_blocks(where: Path) -> dict[str, Any]:
    """Runs every block in `where` (the working directory meanwhile); returns the namespace."""
    here = os.getcwd()
    os.chdir(where)
    namespace: dict[str, Any] = {"__name__": "tutorial"}
    try:
        for i, block in enumerate(blocks()):
            exec(compile(block, f"docs/tutorial.md block {i}", "exec"), namespace)  # noqa: S102
    finally:
        os.chdir(here)
    return namespace


def main(figures: Path) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run_blocks(Path(tmp))
        for made, shown in SHOWN.items():
            shutil.copyfile(Path(tmp) / made, figures / shown)
            print(f"{figures / shown}")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
