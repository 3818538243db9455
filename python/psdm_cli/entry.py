"""The `psdm` executable: the Typer app, with Ctrl-C during start-up (importing
numpy and the extension takes about half a second) reported as everywhere else:
"psdm: interrupted" and exit status 130, not a traceback."""

from __future__ import annotations

import sys


def main() -> None:
    try:
        from psdm_cli.main import app

        app()
    except KeyboardInterrupt:
        print("psdm: interrupted", file=sys.stderr)
        sys.exit(130)
