"""Run by `make wheel-check` with the wheel's own venv: the psdm it imports is the
installed wheel (not the source tree), and the main job it ran there wrote a
results.json that the packaged schema accepts, with figures and a replay.

    python scripts/check_wheel.py RESULTS_DIR
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import psdm


def main(results: Path) -> None:
    where = Path(psdm.__file__).resolve()
    assert Path(sys.prefix).resolve() in where.parents, f"psdm imported from {where}, not the wheel"
    want = ["aliasing", "branching", "homing", "lidar-aliasing", "lidar-homing"]
    assert psdm.example_arena_names() == want, psdm.example_arena_names()
    assert psdm.example_arena("lidar-homing").drive == "differential"
    doc = json.loads((results / "results.json").read_text())
    schema = psdm.results_schema()
    missing = [key for key in schema["required"] if key not in doc]
    assert not missing, f"results.json lacks {missing}"
    for figure in doc["figures"]:
        assert (results / figure).stat().st_size > 0, figure
    assert (results / "replay.html").stat().st_size > 0
    rows = [row for suite in doc["suites"] for row in suite["results"]]
    print(f"wheel: psdm {psdm.__version__} from {where.parent}; {len(rows)} rows, {len(doc['figures'])} figures")


if __name__ == "__main__":
    main(Path(sys.argv[1]))
