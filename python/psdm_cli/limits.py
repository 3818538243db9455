"""Bounds on the size of one run: a typo (`--trials 1000000000`) is one clear error
before any work, not a run that never ends. `--no-limits` lifts them. The limits
are far above anything the suites or a user's study need (docs/experiments.md)."""

from __future__ import annotations

from psdm_cli.errors import fail

#: Largest value of each option in one run without --no-limits.
LIMITS = {
    "--trials": 10_000,
    "--seeds": 1_000,  # how many seeds
    "--arena": 1_000,  # how many arenas
    "--epochs": 1_000,
    "--demos-per-route": 1_000,
    "--locations": 5_000_000,
    "--max-steps": 1_000_000,
    "--history": 1_000,
}

NO_LIMITS_HELP = "Lift the bounds on --trials, --seeds, --epochs, ... (docs/experiments.md, 'Limits')."


def check_limits(values: dict[str, int | None], *, lifted: bool) -> None:
    """Fails (exit 2, one line) for the first option above its limit, unless lifted."""
    if lifted:
        return
    for flag, value in values.items():
        if value is not None and value > LIMITS[flag]:
            raise fail(f"{flag} {value}: more than {LIMITS[flag]:,}, the limit of one run; give --no-limits to run it")
