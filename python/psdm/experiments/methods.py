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
    #: Seconds back of the perception that joins the current one in the address (0: none).
    context_secs: float = 0.0
    #: The destination code in the address: None (none), "belief" (inferred from the
    #: perceptions alone), "goal" (told the goal; the method's name ends in "-goal")
    #: "graph" (told the goal, with the route graph; the name ends in "-graph") or
    #: "recognise" (the baseline: recognised from the first seconds, then held).
    destination: str | None = None
    #: beta of equation 4, or None for psdm's default (docs/memories.md). The methods
    #: beyond the seed keep BEYOND_SEED_BETA, the gain they were built and measured
    #: with; the seed's methods take the default, chosen for banks that predict.
    beta: float | None = None
    #: How fit starts the memory (`init`), or None for psdm's default ("samples":
    #: bank i at the motor i steps later). The methods beyond the seed keep
    #: "samples-current" (every bank at the current motor), as they were built.
    init: str | None = None

    def describe(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "history": self.history,
            "gamma": self.gamma,
            "context_secs": self.context_secs,
            "destination": self.destination,
            "told_goal": self.told_goal,
            "beta": self.beta,
            "init": self.init,
        }

    @property
    def told_goal(self) -> bool:
        """Whether a trial tells the method its goal."""
        return self.destination in TOLD

    def context_lag(self, dt_secs: float) -> int:
        """The context lag in steps of the arena's time step."""
        return round(self.context_secs / dt_secs) if self.context_secs > 0 else 0


#: The destinations that tell the navigator the trial's goal.
TOLD = ("goal", "graph")

#: The gain of equation 4 and the start of the banks of the methods beyond the
#: seed (the context address and the destination navigator): the values they were
#: built and measured with. Their fusion is then mostly a moving average of the
#: Markov policy over the history, which measured better for them than banks that
#: predict (docs/results.md, "The seed's banks").
BEYOND_SEED_BETA = 0.2
BEYOND_SEED_INIT = "samples-current"


def methods_for(protocol: Protocol = PROTOCOL) -> list[Method]:
    out = [
        Method("nearest-neighbour", "nearest-neighbour"),
        Method("self-organizing", "self-organizing"),
    ]
    for h in protocol.histories:
        for g in ("uniform", "learned"):
            out.append(Method(f"predictive-h{h}-{g}", "predictive", h, g))
    # The context address, beyond the seed: the same memories with the perception of
    # context_secs back in the address.
    c = protocol.context_secs
    b, i = BEYOND_SEED_BETA, BEYOND_SEED_INIT
    out.append(Method("nearest-neighbour-ctx", "nearest-neighbour", context_secs=c))
    out.append(Method("self-organizing-ctx", "self-organizing", context_secs=c, beta=b, init=i))
    out.append(Method("predictive-h2-learned-ctx", "predictive", 2, "learned", context_secs=c, beta=b, init=i))
    # The destination navigator, beyond the seed: the seed's predictive memory with a
    # destination code in its address; the route belief infers it from the
    # perceptions alone ("-belief"), or the navigator is told the goal ("-goal").
    out.append(Method("predictive-h8-uniform-belief", "predictive", 8, "uniform", destination="belief", beta=b, init=i))
    # The baseline beside it: the destination recognised from the first 3 s (the
    # nearest demonstrations vote), then held and acted on as if told.
    out.append(
        Method("predictive-h8-uniform-recognise", "predictive", 8, "uniform", destination="recognise", beta=b, init=i)
    )
    out.append(Method("predictive-h8-uniform-goal", "predictive", 8, "uniform", destination="goal", beta=b, init=i))

    if not protocol.methods:
        return out
    out += OPT_IN
    known = {m.name for m in out}
    for name in protocol.methods:
        if name not in known:
            raise psdm.ParameterError(f"method {name!r}: expected one of {', '.join(m.name for m in out)}")
    return [m for m in out if m.name in protocol.methods]


#: Methods that run only when named (`--methods`): the graph navigator, the
#: told-goal navigator with a route graph over the demonstrations on which it
#: localises itself and plans (docs/memories.md, "The graph navigator"). It is
#: not among the defaults: it needs the demonstrations' poses, and its step costs
#: about four and a half times the told-goal navigator's (docs/performance.md); from
#: anywhere and kidnapped it reaches the goal it is told far more often
#: (docs/results.md, "From anywhere and kidnapped").
OPT_IN = [
    Method(
        "predictive-h8-uniform-graph",
        "predictive",
        8,
        "uniform",
        destination="graph",
        beta=BEYOND_SEED_BETA,
        init=BEYOND_SEED_INIT,
    )
]


METHODS = methods_for()


def new_memory(
    kind: str,
    *,
    locations: int,
    seed: int,
    history: int = 0,
    gamma: str | list[float] = "uniform",
    context_lag: int = 0,
    perception_dim: int = psdm.PERCEPTION_DIM,
    **params: Any,
) -> psdm.NearestNeighbour | psdm.SelfOrganizingSDM | psdm.PredictiveSDM:
    """A fresh memory of `kind` ("nearest-neighbour" | "self-organizing" |
    "predictive") for a navigator with this `context_lag` of perceptions of
    `perception_dim` values (its input_dim is `psdm.address_dim(context_lag,
    perception_dim)`); `params` go to the SDM constructors."""
    n = psdm.address_dim(context_lag, perception_dim)
    if kind == "nearest-neighbour":
        return psdm.NearestNeighbour(input_dim=n)
    if kind == "self-organizing":
        return psdm.SelfOrganizingSDM(locations=locations, input_dim=n, seed=seed, **params)
    return psdm.PredictiveSDM(locations=locations, input_dim=n, history=history, gamma=gamma, seed=seed, **params)


def locations_for(demos: Sequence[psdm.Demonstration], locations: int | None) -> int:
    """The number of memory locations: `locations`, or when None one location per
    training pair (the protocol's default, see docs/experiments.md)."""
    if locations is not None:
        return locations
    return max(1, sum(len(d) for d in demos))


def build_navigator(
    method: Method,
    demos: Sequence[psdm.Demonstration],
    *,
    seed: int,
    dt_secs: float,
    protocol: Protocol = PROTOCOL,
) -> psdm.Navigator:
    """Trains the method's memory on the demonstrations behind the fitted scalers."""
    lag = method.context_lag(dt_secs)
    beta = protocol.beta if protocol.beta is not None else method.beta
    mem = new_memory(
        method.kind,
        locations=locations_for(demos, protocol.locations),
        seed=seed,
        history=method.history,
        gamma=method.gamma,
        context_lag=lag,
        perception_dim=demos[0].perception.shape[1],
        **({} if beta is None or method.kind == "nearest-neighbour" else {"beta": beta}),
        **({} if method.init is None else {"init": method.init}),
    )
    return psdm.Navigator.fit(mem, demos, epochs=protocol.epochs, context_lag=lag, destination=method.destination)
