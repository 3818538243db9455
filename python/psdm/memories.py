"""The memories: Kanerva's binary SDM (seed section 2.1), the self-organizing SDM
(section 3), the predictive SDM (section 4) and the nearest-neighbour lookup table
(the seed's straw man). Each class is a thin face over a native handle
(``psdm._psdm``), which holds the state and runs every computation with the GIL
released. A memory pickles through its model file (checksummed, checked on load).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterable, Sequence
from typing import Any, Literal, Protocol, TypeAlias, TypeVar

import numpy as np
import numpy.typing as npt

from psdm import _psdm
from psdm._psdm import ParameterError

_Floats: TypeAlias = npt.ArrayLike
_Bits: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_Path: TypeAlias = str | os.PathLike[str]


class _HasArrays(Protocol):
    @property
    def perception(self) -> _Floats: ...
    @property
    def motor(self) -> _Floats: ...


Demos: TypeAlias = _Floats | _HasArrays | Iterable[tuple[_Floats, _Floats] | _HasArrays]


def is_demonstration(x: object) -> bool:
    """Whether `x` is a demonstration object: it has `.perception` and `.motor`."""
    return hasattr(x, "perception") and hasattr(x, "motor")


def demonstration_pair(i: int, item: Any) -> tuple[Any, Any]:
    """(perceptions, motors) of demonstration `i`: a (P, M) pair or an object with
    ``.perception`` and ``.motor``."""
    if is_demonstration(item):
        return item.perception, item.motor
    if isinstance(item, tuple) and len(item) == 2:
        return item[0], item[1]
    raise ParameterError(
        f"demonstration {i}: expected a (perceptions, motors) pair or an object with .perception and .motor"
    )


def demonstration_pairs(data: Any, motors: Any = None) -> list[tuple[Any, Any]]:
    """One demonstration `(P, M)` or an iterable of (P, M) pairs and objects with
    ``.perception`` and ``.motor``, as a list of (perceptions, motors) pairs."""
    if motors is not None:
        return [(data, motors)]
    if is_demonstration(data):
        return [demonstration_pair(0, data)]
    if hasattr(data, "ndim"):
        raise ParameterError("motors: missing; call fit(P, M) with both arrays, or fit([(P1, M1), (P2, M2), ...])")
    return [demonstration_pair(i, item) for i, item in enumerate(data)]


def _from_model_bytes(blob: bytes) -> Any:
    return _through_file(blob, load)


def _through_file(blob: bytes, loader: Any) -> Any:
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "model.psdm")
        with open(path, "wb") as f:
            f.write(blob)
        return loader(path)


def model_bytes(obj: Any) -> bytes:
    """The model file of a memory or a navigator, as bytes."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "model.psdm")
        obj.save(path)
        with open(path, "rb") as f:
            return f.read()


class _Saved:
    """What every memory shares: the native handle, its metadata and model file.
    What a memory's own calls cannot change (its sizes) is read from the handle
    once."""

    _native: Any

    def _fixed(self, name: str) -> Any:
        """One of the handle's values the memory cannot change (its sizes), read once."""
        fixed = self.__dict__.get("_fixed_info")
        if fixed is None:
            fixed = self.__dict__["_fixed_info"] = self._native.info()
        return fixed[name]

    def _replaced(self) -> None:
        """The handle now holds another memory (`Navigator.fit` fitted one of wider
        input in its place): its sizes are read again."""
        self.__dict__.pop("_fixed_info", None)

    @property
    def metadata(self) -> Any:
        """Free-form JSON metadata saved with the model (None if there is none)."""
        return self._native.metadata()

    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Writes the model to one safetensors file, atomically; `metadata` is any
        JSON-serialisable object stored in the header (None: what it carries)."""
        self._native.save(os.fspath(path), metadata)

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        return _from_model_bytes, (model_bytes(self),)


class KanervaSDM(_Saved):
    """Kanerva's sparse distributed memory (seed section 2.1): m random hard
    locations of `address_bits` bits; `data_bits` defaults to `address_bits` (an
    autoassociative memory); activation radius D inclusive."""

    def __init__(
        self, *, locations: int, address_bits: int, radius: int, data_bits: int | None = None, seed: int = 0
    ) -> None:
        self._native = _psdm.KanervaSDM(locations, address_bits, radius, data_bits, seed)

    @staticmethod
    def kernel() -> Literal["avx512", "avx2", "portable"]:
        """The Hamming-distance kernel this CPU runs the scans with: "avx512"
        (VPOPCNTDQ), "avx2" or "portable" (`PSDM_HAMMING` forces one it supports).
        Every kernel gives the same results.
        """
        return _psdm.KanervaSDM.kernel()  # type: ignore[return-value]

    def write(self, address: _Bits, data: _Bits) -> int:
        """Adds the bipolar word to every location within the radius; returns how many."""
        return int(self._native.write(address, data, 1))

    def read(self, address: _Bits, *, iterations: int = 1) -> npt.NDArray[np.uint8]:
        """Reads the word (data_bits,) at an address; with iterations > 1, feeds it back
        until a fixed point or the count runs out.
        """
        return self._native.read(address, iterations, 1)  # type: ignore[no-any-return]

    def activated(self, address: _Bits) -> npt.NDArray[np.int64]:
        """Indices of the locations within the radius of an address, ascending."""
        return self._native.activated(address)  # type: ignore[no-any-return]

    def distances(self, address: _Bits) -> npt.NDArray[np.uint32]:
        """Hamming distances (m,) from an address to every location."""
        return self._native.distances(address)  # type: ignore[no-any-return]

    def write_many(self, addresses: _Bits, data: _Bits) -> npt.NDArray[np.int64]:
        """Writes N rows in order; returns the number of locations written per row."""
        return self._native.write(addresses, data, 2)  # type: ignore[no-any-return]

    def read_many(self, addresses: _Bits, *, iterations: int = 1) -> npt.NDArray[np.uint8]:
        """Reads N addresses (N, address_bits) -> (N, data_bits)."""
        return self._native.read(addresses, iterations, 2)  # type: ignore[no-any-return]

    @property
    def locations(self) -> int:
        """m, the number of hard locations."""
        return int(self._fixed("locations"))

    @property
    def address_bits(self) -> int:
        """n, the bits of an address."""
        return int(self._fixed("address_bits"))

    @property
    def data_bits(self) -> int:
        """k, the bits of a stored word."""
        return int(self._fixed("data_bits"))

    @property
    def radius(self) -> int:
        """The activation radius D (Hamming distance, inclusive)."""
        return int(self._fixed("radius"))

    @property
    def seed(self) -> int:
        """The seed the hard locations were drawn with."""
        return int(self._fixed("seed"))

    @property
    def addresses(self) -> npt.NDArray[np.uint8]:
        """The hard locations' addresses (m, address_bits) as 0/1 uint8, a read-only copy."""
        return self._native.array("addresses")  # type: ignore[no-any-return]

    @property
    def counters(self) -> npt.NDArray[np.int32]:
        """The counters (m, data_bits), a read-only copy."""
        return self._native.array("counters")  # type: ignore[no-any-return]

    def __repr__(self) -> str:
        i = self._native.info()
        return (
            f"KanervaSDM(locations={i['locations']}, address_bits={i['address_bits']}, "
            f"data_bits={i['data_bits']}, radius={i['radius']}, seed={i['seed']})"
        )


_Self = TypeVar("_Self", bound="_SDM")


class _SDM(_Saved):
    """The surface the self-organizing and predictive memories share (seed sections
    3 and 4): one native handle, a predictive SDM (history 0 for section 3's)."""

    def fit(
        self: _Self, data: Demos, motors: _Floats | None = None, *, epochs: int = 1, warm_start: bool = False
    ) -> _Self:
        """Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
        re-initialising from the data first unless `warm_start`. Returns self.
        """
        self._native.fit(demonstration_pairs(data, motors), epochs, warm_start)
        return self

    def initialize(self: _Self, data: Demos, motors: _Floats | None = None) -> _Self:
        """Draws the initial state from the data (what `fit` does first). Returns self."""
        self._native.initialize(demonstration_pairs(data, motors))
        return self

    def partial_fit(self: _Self, p: _Floats, m: _Floats) -> _Self:
        """Online training on one step (p (n,), m (k,)) or consecutive steps
        (P (T, n), M (T, k)) at the current temperature. Returns self.
        """
        self._native.partial_fit(p, m, 2 if np.ndim(p) == 2 else 1)
        return self

    def act(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """One navigation step: the action (k,) for perception p; extends the history."""
        return self._native.step("act", p, temperature)  # type: ignore[no-any-return]

    def predict(self, perceptions: _Floats, *, temperature: float | None = None) -> _F64:
        """The actions (T, k) for a sequence of perceptions (T, n), from an empty history."""
        return self._native.predict(perceptions, temperature)  # type: ignore[no-any-return]

    def reset(self) -> None:
        """Clears the perception history (start of a new trial or demonstration)."""
        self._native.reset()

    def saliency(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """The saliency vector P (m,) of perception p (equation 2)."""
        return self._native.step("saliency", p, temperature)  # type: ignore[no-any-return]

    @property
    def addresses(self) -> _F64:
        """Sensory addresses w (m, n), a read-only copy."""
        return self._native.array("addresses")  # type: ignore[no-any-return]

    @property
    def counts(self) -> _F64:
        """Counters n_j (m,), a read-only copy."""
        return self._native.array("counts")  # type: ignore[no-any-return]

    @property
    def temperature(self) -> float:
        """The temperature of the next training step; the recall temperature."""
        return float(self._native.info()["temperature"])

    @property
    def steps_trained(self) -> int:
        """Training steps taken so far (every pair of every epoch, and partial_fit steps)."""
        return int(self._native.info()["steps_trained"])

    @property
    def fitted(self) -> bool:
        """Whether `fit` has run."""
        return bool(self._native.info()["fitted"])

    @property
    def locations(self) -> int:
        """m, the number of locations."""
        return int(self._fixed("locations"))

    @property
    def input_dim(self) -> int:
        """n, the length of an address."""
        return int(self._fixed("input_dim"))

    @property
    def output_dim(self) -> int:
        """k, the length of a motor command."""
        return int(self._fixed("output_dim"))

    def get_params(self) -> dict[str, Any]:
        """Every constructor parameter, as a dict."""
        return dict(self._native.params())

    def __repr__(self) -> str:
        i = self._native.info()
        return (
            f"{type(self).__name__}(locations={i['locations']}, input_dim={i['input_dim']}, "
            f"output_dim={i['output_dim']}, history={i['history']}, temperature={i['temperature']}, "
            f"steps_trained={i['steps_trained']})"
        )


def _given(**kwargs: Any) -> dict[str, Any]:
    return {k: v for k, v in kwargs.items() if v is not None}


_Schedule: TypeAlias = Literal["geometric", "linear"]
_Init: TypeAlias = Literal["random", "samples", "samples-current"]


class SelfOrganizingSDM(_SDM):
    """Self-organizing SDM (seed section 3): soft competitive learning, output eq. 5.
    Every argument left None takes its documented default (``psdm.DEFAULTS``)."""

    def __init__(
        self,
        locations: int | None = None,
        input_dim: int | None = None,
        output_dim: int | None = None,
        *,
        seed: int | None = None,
        temperature_start: float | None = None,
        temperature_end: float | None = None,
        schedule: _Schedule | None = None,
        beta: float | None = None,
        initial_count: float | None = None,
        init: _Init | None = None,
    ) -> None:
        args = _given(
            locations=locations,
            input_dim=input_dim,
            output_dim=output_dim,
            seed=seed,
            temperature_start=temperature_start,
            temperature_end=temperature_end,
            schedule=schedule,
            beta=beta,
            initial_count=initial_count,
            init=init,
        )
        self._native = _psdm.Sdm(args, 0, None, True)

    @property
    def motors(self) -> _F64:
        """Motor prototypes m_j (m, k), a read-only copy."""
        return self._native.array("banks")[0]  # type: ignore[no-any-return]


class PredictiveSDM(_SDM):
    """Predictive SDM (seed section 4): motor banks per time offset, fused by gamma
    (eq. 6). Every argument left None takes its documented default
    (``psdm.DEFAULTS``)."""

    def __init__(
        self,
        locations: int | None = None,
        input_dim: int | None = None,
        output_dim: int | None = None,
        history: int | None = None,
        *,
        seed: int | None = None,
        temperature_start: float | None = None,
        temperature_end: float | None = None,
        schedule: _Schedule | None = None,
        beta: float | None = None,
        initial_count: float | None = None,
        init: _Init | None = None,
        gamma: Literal["uniform", "learned"] | Sequence[float] | _Floats | None = None,
    ) -> None:
        args = _given(
            locations=locations,
            input_dim=input_dim,
            output_dim=output_dim,
            seed=seed,
            temperature_start=temperature_start,
            temperature_end=temperature_end,
            schedule=schedule,
            beta=beta,
            initial_count=initial_count,
            init=init,
        )
        self._native = _psdm.Sdm(args, history, gamma, False)

    def bank_estimates(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """Each bank's estimate (H, k) for perception p, without touching the history."""
        return self._native.step("bank_estimates", p, temperature)  # type: ignore[no-any-return]

    @property
    def history(self) -> int:
        """How many past perceptions (offsets 1..history) predict the current action;
        the memory has history + 1 motor banks.
        """
        return int(self._fixed("history"))

    @property
    def banks(self) -> _F64:
        """Motor banks (H, m, k), H = history + 1, a read-only copy."""
        return self._native.array("banks")  # type: ignore[no-any-return]

    @property
    def gamma(self) -> _F64:
        """Fusion weights gamma (H,), a read-only copy."""
        return self._native.array("gamma")  # type: ignore[no-any-return]

    @property
    def gamma_mode(self) -> Literal["uniform", "given", "learned"]:
        """ "uniform", "given" or "learned"."""
        return self._native.info()["gamma_mode"]  # type: ignore[no-any-return]


class NearestNeighbour(_Saved):
    """Stores every training pair; answers with the motor of the closest stored perception."""

    def __init__(self, input_dim: int = _psdm.PERCEPTION_DIM, output_dim: int = 2) -> None:
        self._native = _psdm.NearestNeighbour(input_dim, output_dim)

    def fit(self, data: Demos, motors: _Floats | None = None) -> NearestNeighbour:
        """Stores the pairs of one demonstration `fit(P, M)` or several. Returns self."""
        self._native.fit(demonstration_pairs(data, motors))
        return self

    def act(self, p: _Floats) -> _F64:
        """The motor (k,) of the stored perception nearest to p."""
        return self._native.predict(p, "p", 1)  # type: ignore[no-any-return]

    def predict(self, perceptions: _Floats) -> _F64:
        """The motors (T, k) for perceptions (T, n)."""
        return self._native.predict(perceptions, "perceptions", 2)  # type: ignore[no-any-return]

    def reset(self) -> None:
        """Nothing to clear: the table keeps no history."""

    @property
    def input_dim(self) -> int:
        """n, the length of a perception."""
        return int(self._fixed("input_dim"))

    @property
    def output_dim(self) -> int:
        """k, the length of a motor command."""
        return int(self._fixed("output_dim"))

    def __len__(self) -> int:
        return int(self._native.info()["stored"])

    @property
    def keys(self) -> _F64:
        """Stored perceptions (N, n), a read-only copy."""
        return self._native.array("keys")  # type: ignore[no-any-return]

    @property
    def values(self) -> _F64:
        """Stored motors (N, k), a read-only copy."""
        return self._native.array("values")  # type: ignore[no-any-return]

    def __repr__(self) -> str:
        i = self._native.info()
        return f"NearestNeighbour(input_dim={i['input_dim']}, output_dim={i['output_dim']}, stored={i['stored']})"


AnyMemory: TypeAlias = KanervaSDM | SelfOrganizingSDM | PredictiveSDM | NearestNeighbour
Memory: TypeAlias = SelfOrganizingSDM | PredictiveSDM | NearestNeighbour


def wrap(handle: Any) -> Any:
    """The memory class around a native handle: the one place that chooses a
    class by the handle's kind."""
    if isinstance(handle, _psdm.Sdm):
        obj: Any = object.__new__(SelfOrganizingSDM if handle.info()["self_organizing"] else PredictiveSDM)
    elif isinstance(handle, _psdm.KanervaSDM):
        obj = object.__new__(KanervaSDM)
    else:
        obj = object.__new__(NearestNeighbour)
    obj._native = handle
    return obj


def native(memory: object, what: str = "memory") -> Any:
    """The handle of a memory a navigator or a trial drives."""
    if isinstance(memory, SelfOrganizingSDM | PredictiveSDM | NearestNeighbour):
        return memory._native
    raise ParameterError(f"{what}: expected a SelfOrganizingSDM, a PredictiveSDM or a NearestNeighbour")


def load(path: _Path) -> AnyMemory:
    """Loads a model file written by `save`: a KanervaSDM, SelfOrganizingSDM, PredictiveSDM
    or NearestNeighbour.
    """
    return wrap(_psdm.load(os.fspath(path)))  # type: ignore[no-any-return]
