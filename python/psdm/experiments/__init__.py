"""The seed's experiments as reproducible suites: homing (figure 4), aliasing
(figure 5) and the aliasing sweep over generated fork arenas. The protocol is
fixed in ``protocol.py`` and documented in docs/experiments.md."""

from psdm.experiments.evaluate import evaluate
from psdm.experiments.methods import METHODS, Method, build_navigator
from psdm.experiments.protocol import PROTOCOL, Protocol
from psdm.experiments.suites import SUITES, run_suite

__all__ = ["METHODS", "PROTOCOL", "SUITES", "Method", "Protocol", "build_navigator", "evaluate", "run_suite"]
