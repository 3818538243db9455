"""The command line's flags parsed into what the library takes: `--seeds` text
into seeds, `psdm eval`'s protocol overrides into a Protocol. Errors name the
flag."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import psdm
from psdm.experiments.methods import OPT_IN, methods_for
from psdm.experiments.protocol import PROTOCOL, Protocol
from psdm.experiments.seeds import SEED_MAX

#: The most seeds one range of --seeds may name (the command line bounds runs further).
MAX_SEED_RANGE = 1_000_000


def parse_seeds(text: str) -> list[int]:
    """ "0-4" (a range, both ends), "0,2,7", or a mix ("0-2,9"): the seeds, in order, once each."""
    seeds: list[int] = []
    try:
        for part in text.split(","):
            part = part.strip()
            if "-" in part[1:]:
                lo, hi = part.split("-", 1)
                a, b = int(lo), int(hi)
                if b < a:
                    raise ValueError
                if b - a >= MAX_SEED_RANGE:  # never build a list of billions of seeds
                    raise psdm.ParameterError(
                        f"--seeds {text!r}: the range {a}-{b} holds {b - a + 1} seeds; at most {MAX_SEED_RANGE:,}"
                    )
                seeds.extend(range(a, b + 1))
            else:
                seeds.append(int(part))
    except psdm.ParameterError:
        raise
    except ValueError:
        raise psdm.ParameterError(f"--seeds {text!r}: expected a range A-B, a list A,B,C or both (0-4,9)") from None
    bad = [s for s in seeds if not 0 <= s <= SEED_MAX]
    if not seeds or bad:
        what = f"seed {bad[0]} is out of range; " if bad else ""
        raise psdm.ParameterError(f"--seeds {text!r}: {what}seeds are integers from 0 to {SEED_MAX}, as for --seed")
    return list(dict.fromkeys(seeds))


def eval_protocol(
    *, methods: str | None, demos_per_route: int | None, locations: int | None, epochs: int | None = None
) -> tuple[Protocol, str]:
    """The suites' protocol with `psdm eval`'s overrides (None: the protocol's value),
    and the overrides as command-line text for the results' `command`."""
    changes: dict[str, Any] = {}
    text = ""
    for field, value in (("demos_per_route", demos_per_route), ("locations", locations), ("epochs", epochs)):
        if value is None:
            continue
        flag = "--" + field.replace("_", "-")
        if value < 1:
            raise psdm.ParameterError(f"{flag} {value}: expected an integer >= 1")
        changes[field] = value
        text += f" {flag} {value}"
    if methods is not None:
        names = tuple(v.strip() for v in methods.split(",") if v.strip())
        known = [m.name for m in methods_for(PROTOCOL) + OPT_IN]
        for name in names:
            if name not in known:
                raise psdm.ParameterError(f"--methods: {name!r} is not a method (expected some of {', '.join(known)})")
        if not names:
            raise psdm.ParameterError("--methods: expected at least one method name")
        changes["methods"] = names
        text += f" --methods {','.join(names)}"
    return replace(PROTOCOL, **changes), text
