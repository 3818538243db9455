"""The methods every suite compares, trained on the same demonstrations."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import psdm
from psdm.experiments.protocol import PROTOCOL, Protocol


@dataclass(frozen=True)
class Method:
    name: str
    kind: str  # "nearest-neighbour" | "self-organizing" | "predictive"
    history: int = 0
    gamma: str = "uniform"

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "history": self.history, "gamma": self.gamma}


def methods_for(protocol: Protocol = PROTOCOL) -> list[Method]:
    out = [
        Method("nearest-neighbour", "nearest-neighbour"),
        Method("self-organizing", "self-organizing"),
    ]
    for h in protocol.histories:
        for g in ("uniform", "learned"):
            out.append(Method(f"predictive-h{h}-{g}", "predictive", h, g))
    return out


METHODS = methods_for()


def make_memory(
    method: Method, *, seed: int, protocol: Protocol = PROTOCOL
) -> psdm.NearestNeighbour | psdm.SelfOrganizingSDM | psdm.PredictiveSDM:
    if method.kind == "nearest-neighbour":
        return psdm.NearestNeighbour()
    if method.kind == "self-organizing":
        return psdm.SelfOrganizingSDM(locations=protocol.locations, seed=seed)
    return psdm.PredictiveSDM(locations=protocol.locations, history=method.history, gamma=method.gamma, seed=seed)


def build_navigator(
    method: Method,
    demos: Sequence[psdm.Demonstration],
    *,
    seed: int,
    protocol: Protocol = PROTOCOL,
) -> psdm.Navigator:
    """Trains the method's memory on the demonstrations behind the fitted scalers."""
    return psdm.Navigator.fit(make_memory(method, seed=seed, protocol=protocol), demos, epochs=protocol.epochs)
