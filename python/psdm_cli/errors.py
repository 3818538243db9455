"""One line on stderr and exit status 2 for bad input; a traceback is a bug."""

from __future__ import annotations

import functools
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import typer

import psdm
from psdm.experiments.seeds import SEED_MAX as _SEED_MAX

F = TypeVar("F", bound=Callable[..., Any])


def fail(message: str) -> typer.Exit:
    print(f"psdm: error: {message}", file=sys.stderr)
    return typer.Exit(code=2)


#: Seeds are integers in [0, 2^32) (psdm.experiments.aggregate.SEED_MAX, which
#: --seeds shares).
SEED_MAX = _SEED_MAX


def check_seed(seed: int) -> None:
    """One clear error for a seed outside [0, 2^32)."""
    if not 0 <= seed <= SEED_MAX:
        raise fail(f"--seed {seed}: expected an integer from 0 to {SEED_MAX}")


def one_line_errors(fn: F) -> F:
    """Turns psdm's errors and file errors into one line and exit status 2, and
    Ctrl-C into "psdm: interrupted" and exit status 130 (128 + SIGINT), as a shell
    reports it. Every output is written atomically, so none is left half-written."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return fn(*args, **kwargs)
        except KeyboardInterrupt:
            print("psdm: interrupted", file=sys.stderr)
            raise typer.Exit(code=130) from None
        except (psdm.PsdmError, OSError) as e:
            raise fail(str(e).splitlines()[0] if str(e) else type(e).__name__) from None

    return wrapper  # type: ignore[return-value]
