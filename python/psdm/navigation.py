"""The navigator: a memory behind its perception and motor scalers, the robot's
navigation controller (docs/memories.md has its equations). A face over a native
handle; it pickles through its model file."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any, Literal, TypeAlias

import numpy as np
import numpy.typing as npt

from psdm import _psdm
from psdm._psdm import ParameterError
from psdm.memories import (
    Demos,
    Memory,
    _through_file,
    demonstration_pair,
    is_demonstration,
    model_bytes,
    native,
    wrap,
)
from psdm.world import Demonstration, Layout

_Floats: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_Path: TypeAlias = str | os.PathLike[str]
DestinationMode: TypeAlias = Literal["belief", "goal", "graph", "recognise"]


def _training_demo(i: int, item: Any) -> tuple[Any, Any, Any, Any, Any]:
    """(perception, motor, pose, route, layout) of demonstration `i`: a (P, M) pair,
    or an object with `.perception` and `.motor` and, where it has them, `.pose`
    and `.route` (a Demonstration also states its layout)."""
    perception, motor = demonstration_pair(i, item)
    if not is_demonstration(item):
        return perception, motor, None, None, None
    layout = item.layout if isinstance(item, Demonstration) else None
    return perception, motor, getattr(item, "pose", None), getattr(item, "route", None), layout


def _training_demos(data: Any) -> list[tuple[Any, Any, Any, Any, Any]]:
    if is_demonstration(data):
        return [_training_demo(0, data)]
    if hasattr(data, "ndim"):
        raise ParameterError(
            "demonstrations: expected a list of demonstrations ((P, M) pairs or Demonstration objects), not one array"
        )
    return [_training_demo(i, d) for i, d in enumerate(data)]


class Navigator:
    """A memory behind its perception and motor scalers: the robot's navigation
    controller.

    `Navigator(memory, ...)` wraps a copy of `memory` with scalers: the memory sees
    (perception - center) / scale, and its output o is turned into the motor
    command o * motor_scale + motor_center. Defaults: identity. With `context_lag`
    L > 0 the memory is addressed with the scaled perception and the one L steps
    back (input_dim 2 n); with 0 (the default, the seed's navigator) with the
    perception alone (n). The perception has `layout`'s values (default: the
    seed's 16). `Navigator.fit` builds one from demonstrations.
    """

    __slots__ = ("_native",)

    def __init__(
        self,
        memory: Memory,
        *,
        perception_center: _Floats | None = None,
        perception_scale: _Floats | None = None,
        motor_center: _Floats | None = None,
        motor_scale: _Floats | None = None,
        context_lag: int = 0,
        layout: Layout | None = None,
    ) -> None:
        handle = native(memory)
        scalers = (perception_center, perception_scale, motor_center, motor_scale)
        self._native = _psdm.Navigator(handle, *scalers, context_lag, layout)

    @classmethod
    def _of(cls, handle: Any) -> Navigator:
        out = object.__new__(cls)
        out._native = handle
        return out

    @staticmethod
    def fit(
        memory: Memory,
        demonstrations: Demos,
        *,
        epochs: int = 1,
        context_lag: int = 0,
        destination: DestinationMode | str | None = None,
        destination_radius_m: float | None = None,
        layout: Layout | None = None,
    ) -> Navigator:
        """Fits scalers on the demonstrations (per-dimension mean and standard deviation
        of perceptions and motors), then fits `memory` in place on the scaled data
        (with `context_lag` > 0: on the context addresses), and returns the navigator
        around a copy of it.

        `destination`: None (the seed's navigator), "belief" (the destination code in
        the address comes from the route belief, inferred from the perceptions alone),
        "goal" (told the goal by `set_goal` or `run_trial(goal=...)`) or "graph" (told
        the goal, and localising itself on a graph of the demonstrations to plan
        across them; each demonstration needs `.pose` at every step) or "recognise"
        (a baseline, not told: the destination nearest the first 3 s of perceptions,
        by vote, then held as if told). Destinations are the groups of
        demonstrations that end within `destination_radius_m` of each other, so each
        demonstration needs `.pose`; the fitted memory then has one more input
        dimension per destination. docs/memories.md has the equations.

        `layout`: what the perception's values are, (name, start, stop, unit) per
        group as `Arena.perception_layout` gives it; default: the demonstrations'
        own (Demonstration objects), else the seed's for a memory of 16 (32 with a
        context) inputs, else one group. The model file records it.
        """
        handle = native(memory)
        demos = _training_demos(demonstrations)
        if layout is None and demos and demos[0][4] is not None:
            layout = demos[0][4]
        nav = _psdm.Navigator.fit(handle, demos, epochs, context_lag, destination, destination_radius_m, layout)
        memory._replaced()
        return Navigator._of(nav)

    def _info(self) -> dict[str, Any]:
        return self._native.info()

    @property
    def layout(self) -> Layout:
        """What the perception's values are: (name, start, stop, unit) per group."""
        return list(self._info()["layout"])

    @property
    def context_lag(self) -> int:
        """Steps back of the perception that joins the current one in the memory's
        address (0: the perception alone)."""
        return int(self._info()["context_lag"])

    @property
    def destination(self) -> DestinationMode | None:
        """None, "belief", "goal", "graph" or "recognise": where the destination code in the address comes from."""
        return self._info()["destination"]  # type: ignore[no-any-return]

    @property
    def destinations(self) -> list[tuple[str, tuple[float, float]]]:
        """The destinations, as (name, (x, y)): the route names of the demonstrations
        that end there and their mean final position. Empty without destinations."""
        return list(self._info()["destinations"])

    @property
    def noise_floor(self) -> float | None:
        """The route belief's noise floor tau (scaled perception units); None without destinations."""
        return self._info()["noise_floor"]  # type: ignore[no-any-return]

    @property
    def belief(self) -> _F64 | None:
        """The belief over destinations after the last step (None without destinations)."""
        return self._native.array("belief")  # type: ignore[no-any-return]

    def set_goal(self, goal: _Floats) -> None:
        """Tells the navigator the goal (x, y, radius); only a navigator fitted with
        destination="goal" uses it, the others ignore it."""
        self._native.set_goal(goal)

    def act(self, perception: _Floats) -> _F64:
        """The motor command (speed, steering) for a raw perception (n,); extends the history."""
        return self._native.act(perception)  # type: ignore[no-any-return]

    def predict(self, perceptions: _Floats, *, goal: _Floats | None = None) -> _F64:
        """The commands (T, 2) for a sequence of raw perceptions (T, n), from an empty
        history (and, with `goal`, told that goal); the navigator's own state is left
        untouched."""
        return self._native.predict(perceptions, goal)  # type: ignore[no-any-return]

    def recall(self, perceptions: _Floats, *, goal: _Floats | None = None, k: int = 5) -> dict[str, npt.NDArray[Any]]:
        """What the navigator recalls along a sequence of raw perceptions (T, n), from an
        empty history (told `goal` if given), as `predict` runs it: a dict of "top"
        (T, k) location indices (-1: fewer than k with saliency > 0), "saliency" (T, k),
        "where" (T, k, 2) where each was learned (NaN if not known), "weights" (T, H)
        and "estimates" (T, H, 2) the terms equation 6 fused, newest first (NaN
        while the history fills; one term for a plain memory), and "commands" (T, 2)."""
        return self._native.recall(perceptions, goal, k)

    @property
    def location_xy(self) -> _F64 | None:
        """Where on the training routes each location was learned (m, 2): the position of
        the training step whose address is nearest the location's; None if the
        demonstrations had no poses."""
        return self._native.array("location_xy")  # type: ignore[no-any-return]

    @property
    def graph_nodes(self) -> _F64 | None:
        """The graph navigator's route graph: its nodes' (x, y, heading), (K, 3); None
        for the other navigators."""
        return self._native.array("graph_nodes")  # type: ignore[no-any-return]

    @property
    def landmarks(self) -> dict[str, Any] | None:
        """The graph navigator's landmarks, fitted on the demonstrations: {"light": (x,
        y, intensity), "beacons": [(x, y, intensity), ...]}; None for the others
        and for a perception without the seed's photoreceptors and IR receivers."""
        found = self._info().get("landmarks")
        return None if found is None else dict(found)

    def predict_many(self, sequences: Sequence[_Floats], *, goals: Sequence[_Floats] | None = None) -> list[_F64]:
        """`predict` for a list of sequences (each (T_i, n)), in parallel; `goals`: one
        (x, y, radius) per sequence for a navigator told the goal."""
        return self._native.predict_many(list(sequences), None if goals is None else list(goals))

    def reset(self) -> None:
        """Clears the perception history and the belief (a told goal stays)."""
        self._native.reset()

    @property
    def perception_center(self) -> _F64:
        """The perception scaler's centre (n,): the memory sees (p - center) / scale."""
        return self._native.array("perception_center")  # type: ignore[no-any-return]

    @property
    def perception_scale(self) -> _F64:
        """The perception scaler's scale (n,)."""
        return self._native.array("perception_scale")  # type: ignore[no-any-return]

    @property
    def motor_center(self) -> _F64:
        """The motor scaler's centre (2,): the command is o * scale + center."""
        return self._native.array("motor_center")  # type: ignore[no-any-return]

    @property
    def motor_scale(self) -> _F64:
        """The motor scaler's scale (2,)."""
        return self._native.array("motor_scale")  # type: ignore[no-any-return]

    @property
    def memory(self) -> Memory:
        """A copy of the memory: a SelfOrganizingSDM, PredictiveSDM or NearestNeighbour."""
        return wrap(self._native.memory())  # type: ignore[no-any-return]

    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Saves the memory and the navigator's header in one model file (under the
        header's user metadata "navigator"; `metadata` is stored beside it)."""
        self._native.save(os.fspath(path), metadata)

    @staticmethod
    def load(path: _Path) -> Navigator:
        """Loads a navigator saved by `save` (or by `psdm train`)."""
        return Navigator._of(_psdm.Navigator.load(os.fspath(path)))

    @staticmethod
    def load_metadata(path: _Path) -> Any:
        """The metadata stored beside the navigator's header by `save(metadata=...)`."""
        return _psdm.Navigator.load_metadata(os.fspath(path))

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        return _navigator_from_bytes, (model_bytes(self),)


def _navigator_from_bytes(blob: bytes) -> Navigator:
    return _through_file(blob, Navigator.load)  # type: ignore[no-any-return]


def address_dim(context_lag: int, perception_dim: int = _psdm.PERCEPTION_DIM) -> int:
    """The input_dim of the memory a navigator with this `context_lag` drives, for
    perceptions of `perception_dim` values (the seed's 16): n for the perception
    alone (0), 2 n for the perception and the one `context_lag` back. A navigator
    with destinations adds one dimension per destination when it fits.
    """
    return _psdm.address_dim(context_lag, perception_dim)
