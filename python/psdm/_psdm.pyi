"""Type stubs of the native module psdm._psdm."""

import os
from collections.abc import Callable, Iterable, Sequence
from typing import Any, Literal, Protocol, TypeAlias, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Arena",
    "ArenaError",
    "DEFAULTS",
    "Demonstration",
    "DimensionError",
    "EmptyInputError",
    "FORMAT_VERSION",
    "MAX_ARENA_BYTES",
    "PERCEPTION_DIM",
    "PERCEPTION_LAYOUT",
    "KanervaSDM",
    "LogError",
    "ModelFileError",
    "ModelVersionError",
    "Navigator",
    "NearestNeighbour",
    "NonFiniteError",
    "ParameterError",
    "PredictiveSDM",
    "PsdmError",
    "Readings",
    "SelfOrganizingSDM",
    "Teacher",
    "Episode",
    "TrialResult",
    "__version__",
    "load",
    "run_trial",
    "run_trials",
    "address_dim",
    "simd_level",
    "set_threads",
    "get_threads",
    "max_threads",
    "threads_in_use",
    "request_stop",
    "clear_stop",
]

__version__: str
FORMAT_VERSION: int
#: The largest arena file psdm reads (bytes).
MAX_ARENA_BYTES: int
#: The seed's perception: how many values it holds.
PERCEPTION_DIM: int
#: The seed's perception vector's groups, in order: (name, start, stop, what a value is).
PERCEPTION_LAYOUT: list[tuple[str, int, int, str]]
_Layout: TypeAlias = list[tuple[str, int, int, str]]
DEFAULTS: dict[str, Any]

_Floats: TypeAlias = npt.ArrayLike
_Bits: TypeAlias = npt.ArrayLike
_F64: TypeAlias = npt.NDArray[np.float64]
_Path: TypeAlias = str | os.PathLike[str]

class _Demonstration(Protocol):
    @property
    def perception(self) -> _Floats: ...
    @property
    def motor(self) -> _Floats: ...

_Demos: TypeAlias = _Floats | _Demonstration | Iterable[tuple[_Floats, _Floats] | _Demonstration]

class PsdmError(ValueError):
    """Root of every error psdm raises for bad input."""

class DimensionError(PsdmError):
    """An array of the wrong shape or length."""

class ParameterError(PsdmError):
    """A parameter outside its documented range."""

class NonFiniteError(PsdmError):
    """NaN or infinity in an input array."""

class EmptyInputError(PsdmError):
    """No data where some is needed."""

class ModelFileError(PsdmError):
    """A model file that is truncated, foreign or inconsistent."""

class ModelVersionError(ModelFileError):
    """A model file written by a newer psdm."""

class ArenaError(PsdmError):
    """An arena file that is malformed or inconsistent."""

class LogError(PsdmError):
    """A teleoperation log that cannot be read."""

@final
class KanervaSDM:
    """Kanerva's sparse distributed memory (seed section 2.1)."""
    def __new__(
        cls,
        *,
        locations: int,
        address_bits: int,
        radius: int,
        data_bits: int | None = None,
        seed: int = 0,
    ) -> KanervaSDM: ...
    @staticmethod
    def kernel() -> Literal["avx512", "avx2", "portable"]:
        """The Hamming-distance kernel this CPU runs the scans with: "avx512"
        (VPOPCNTDQ), "avx2" or "portable" (`PSDM_HAMMING` forces one it supports).
        Every kernel gives the same results.
        """
    def write(self, address: _Bits, data: _Bits) -> int:
        """Adds the bipolar word to every location within the radius; returns how many."""
    def read(self, address: _Bits, *, iterations: int = 1) -> npt.NDArray[np.uint8]:
        """Reads the word (data_bits,) at an address; with iterations > 1, feeds it back
        until a fixed point or the count runs out.
        """
    def activated(self, address: _Bits) -> npt.NDArray[np.int64]:
        """Indices of the locations within the radius of an address, ascending."""
    def distances(self, address: _Bits) -> npt.NDArray[np.uint32]:
        """Hamming distances (m,) from an address to every location."""
    def write_many(self, addresses: _Bits, data: _Bits) -> npt.NDArray[np.int64]:
        """Writes N rows in order; returns the number of locations written per row."""
    def read_many(self, addresses: _Bits, *, iterations: int = 1) -> npt.NDArray[np.uint8]:
        """Reads N addresses (N, address_bits) -> (N, data_bits)."""
    @property
    def locations(self) -> int:
        """m, the number of hard locations."""
    @property
    def address_bits(self) -> int:
        """n, the bits of an address."""
    @property
    def data_bits(self) -> int:
        """k, the bits of a stored word."""
    @property
    def radius(self) -> int:
        """The activation radius D (Hamming distance, inclusive)."""
    @property
    def seed(self) -> int:
        """The seed the hard locations were drawn with."""
    @property
    def addresses(self) -> npt.NDArray[np.uint8]:
        """The hard locations' addresses (m, address_bits) as 0/1 uint8, a read-only copy."""
    @property
    def counters(self) -> npt.NDArray[np.int32]:
        """The counters (m, data_bits), a read-only copy."""
    @property
    def metadata(self) -> Any:
        """Free-form JSON metadata saved with the model (None if there is none)."""
    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Writes the memory to one safetensors file, atomically."""

class _Memory:
    def fit(
        self,
        data: _Demos,
        motors: _Floats | None = None,
        *,
        epochs: int = 1,
        warm_start: bool = False,
    ) -> _Memory:
        """Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
        re-initialising from the data first unless `warm_start`. Returns self.
        """
    def initialize(self, data: _Demos, motors: _Floats | None = None) -> _Memory:
        """Draws the initial state from the data (what `fit` does first). Returns self."""
    def partial_fit(self, p: _Floats, m: _Floats) -> _Memory:
        """Online training on one step (p (n,), m (k,)) or consecutive steps
        (P (T, n), M (T, k)) at the current temperature. Returns self.
        """
    def act(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """One navigation step: the action (k,) for perception p; extends the history."""
    def predict(self, perceptions: _Floats, *, temperature: float | None = None) -> _F64:
        """The actions (T, k) for a sequence of perceptions (T, n), from an empty history."""
    def reset(self) -> None:
        """Clears the perception history (start of a new trial or demonstration)."""
    def saliency(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """The saliency vector P (m,) of perception p (equation 2)."""
    @property
    def addresses(self) -> _F64:
        """Sensory addresses w (m, n), a read-only copy."""
    @property
    def counts(self) -> _F64:
        """Counters n_j (m,), a read-only copy."""
    @property
    def temperature(self) -> float:
        """The temperature of the next training step; the recall temperature."""
    @property
    def steps_trained(self) -> int:
        """Training steps taken so far (every pair of every epoch, and partial_fit steps)."""
    @property
    def fitted(self) -> bool:
        """Whether `fit` has run."""
    @property
    def locations(self) -> int:
        """m, the number of locations."""
    @property
    def input_dim(self) -> int:
        """n, the length of an address."""
    @property
    def output_dim(self) -> int:
        """k, the length of a motor command."""
    @property
    def metadata(self) -> Any:
        """Free-form JSON metadata saved with the model (None if there is none)."""
    def get_params(self) -> dict[str, Any]:
        """Every constructor parameter, as a dict."""
    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Writes the model to one safetensors file, atomically; `metadata` is any
        JSON-serialisable object stored in the header.
        """

@final
class SelfOrganizingSDM(_Memory):
    """Self-organizing SDM (seed section 3): soft competitive learning, output eq. 5."""
    def __new__(
        cls,
        locations: int | None = None,
        input_dim: int | None = None,
        output_dim: int | None = None,
        *,
        seed: int | None = None,
        temperature_start: float | None = None,
        temperature_end: float | None = None,
        schedule: Literal["geometric", "linear"] | None = None,
        beta: float | None = None,
        initial_count: float | None = None,
        init: Literal["random", "samples", "samples-current"] | None = None,
    ) -> SelfOrganizingSDM: ...
    def fit(
        self,
        data: _Demos,
        motors: _Floats | None = None,
        *,
        epochs: int = 1,
        warm_start: bool = False,
    ) -> SelfOrganizingSDM:
        """Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
        re-initialising from the data first unless `warm_start`. Returns self.
        """
    def initialize(self, data: _Demos, motors: _Floats | None = None) -> SelfOrganizingSDM:
        """Draws the initial state from the data (what `fit` does first). Returns self."""
    def partial_fit(self, p: _Floats, m: _Floats) -> SelfOrganizingSDM:
        """Online training on one step (p (n,), m (k,)) or consecutive steps
        (P (T, n), M (T, k)) at the current temperature. Returns self.
        """
    @property
    def motors(self) -> _F64:
        """Motor prototypes m_j (m, k), a read-only copy."""

@final
class PredictiveSDM(_Memory):
    """Predictive SDM (seed section 4): motor banks per time offset, fused by gamma (eq. 6)."""
    def __new__(
        cls,
        locations: int | None = None,
        input_dim: int | None = None,
        output_dim: int | None = None,
        history: int | None = None,
        *,
        seed: int | None = None,
        temperature_start: float | None = None,
        temperature_end: float | None = None,
        schedule: Literal["geometric", "linear"] | None = None,
        beta: float | None = None,
        initial_count: float | None = None,
        init: Literal["random", "samples", "samples-current"] | None = None,
        gamma: Literal["uniform", "learned"] | Sequence[float] | _Floats | None = None,
    ) -> PredictiveSDM: ...
    def fit(
        self,
        data: _Demos,
        motors: _Floats | None = None,
        *,
        epochs: int = 1,
        warm_start: bool = False,
    ) -> PredictiveSDM:
        """Trains on one demonstration `fit(P, M)` or several `fit([(P1, M1), ...])`,
        re-initialising from the data first unless `warm_start`. Returns self.
        """
    def initialize(self, data: _Demos, motors: _Floats | None = None) -> PredictiveSDM:
        """Draws the initial state from the data (what `fit` does first). Returns self."""
    def partial_fit(self, p: _Floats, m: _Floats) -> PredictiveSDM:
        """Online training on one step (p (n,), m (k,)) or consecutive steps
        (P (T, n), M (T, k)) at the current temperature. Returns self.
        """
    def bank_estimates(self, p: _Floats, *, temperature: float | None = None) -> _F64:
        """Each bank's estimate (H, k) for perception p, without touching the history."""
    @property
    def history(self) -> int:
        """How many past perceptions (offsets 1..history) predict the current action;
        the memory has history + 1 motor banks.
        """
    @property
    def banks(self) -> _F64:
        """Motor banks (H, m, k), H = history + 1, a read-only copy."""
    @property
    def gamma(self) -> _F64:
        """Fusion weights gamma (H,), a read-only copy."""
    @property
    def gamma_mode(self) -> Literal["uniform", "given", "learned"]:
        """ "uniform", "given" or "learned"."""

@final
class NearestNeighbour:
    """Stores every training pair; answers with the motor of the closest stored perception."""
    def __new__(cls, input_dim: int = 16, output_dim: int = 2) -> NearestNeighbour: ...
    def fit(self, data: _Demos, motors: _Floats | None = None) -> NearestNeighbour:
        """Stores the pairs of one demonstration `fit(P, M)` or several. Returns self."""
    def act(self, p: _Floats) -> _F64:
        """The motor (k,) of the stored perception nearest to p."""
    def predict(self, perceptions: _Floats) -> _F64:
        """The motors (T, k) for perceptions (T, n)."""
    def reset(self) -> None:
        """Nothing to clear: the table keeps no history."""
    @property
    def input_dim(self) -> int:
        """n, the length of a perception."""
    @property
    def output_dim(self) -> int:
        """k, the length of a motor command."""
    def __len__(self) -> int:
        """Return len(self)."""
    @property
    def keys(self) -> _F64:
        """Stored perceptions (N, n), a read-only copy."""
    @property
    def values(self) -> _F64:
        """Stored motors (N, k), a read-only copy."""
    @property
    def metadata(self) -> Any:
        """Free-form JSON metadata saved with the model (None if there is none)."""
    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Writes the table to one safetensors file, atomically."""

_AnyModel: TypeAlias = KanervaSDM | SelfOrganizingSDM | PredictiveSDM | NearestNeighbour

def load(path: _Path) -> _AnyModel:
    """Loads a model file written by `save`: a KanervaSDM, SelfOrganizingSDM, PredictiveSDM
    or NearestNeighbour.
    """

_Pose: TypeAlias = npt.ArrayLike
_U8: TypeAlias = npt.NDArray[np.uint8]
_GoalArg: TypeAlias = str | tuple[float, float, float] | Sequence[float]

@final
class Readings:
    """The readings of one pose: bump (5,), photo (6,), tilted (6,), ir (4,), ranges
    (beams,), contact, and the perception in the body's layout.
    """
    @property
    def bump(self) -> npt.NDArray[np.bool_]:
        """The five bump switches (5,), closed = True."""
    @property
    def photo(self) -> _F64:
        """Light intensity at the six horizontal photoreceptors (6,), m^-2."""
    @property
    def tilted(self) -> _F64:
        """Grey level seen by the six tilted receptors (6,), or the obstacle value."""
    @property
    def ir(self) -> _F64:
        """Summed beacon intensity at the four infrared receivers (4,), m^-2."""
    @property
    def ranges(self) -> _F64:
        """The range finder's beams (beams,), m; empty without one."""
    @property
    def contact(self) -> float | None:
        """For a body without bump switches: the direction (rad from the heading) where
        the body touches a wall or an obstacle, or None.
        """
    @property
    def perception(self) -> _F64:
        """The values the memory sees, in the body's layout (the seed's 16:
        log-compressed photo and IR, tilted greys).
        """

@final
class Demonstration:
    """A demonstration (teleoperation log): time (T,), pose (T, 3), perception (T, n)
    in its layout, motor (T, 2) as its drive says: (speed m/s, steering rad) or
    (v m/s, omega rad/s).
    """
    def __new__(
        cls,
        perception: _Floats,
        motor: _Floats,
        *,
        pose: _Floats | None = None,
        time: _Floats | None = None,
        route: str | None = None,
        layout: _Layout | None = None,
        drive: Literal["ackermann", "differential"] = "ackermann",
        scans: _Floats | None = None,
    ) -> Demonstration: ...
    @staticmethod
    def from_csv(text: str, origin: str = "<string>") -> Demonstration:
        """Parses a CSV log; `origin` (a path) names it in errors."""
    def to_csv(self) -> str:
        """The CSV text of the log (columns in docs/simulator.md; floats round-trip exactly)."""
    @staticmethod
    def csv_columns(
        layout: _Layout | None = None, drive: Literal["ackermann", "differential"] = "ackermann"
    ) -> list[str]:
        """The CSV column names of a body (default: the seed's car)."""
    @property
    def layout(self) -> _Layout:
        """The perception's layout: (name, start, stop, unit) per group."""
    @property
    def drive(self) -> Literal["ackermann", "differential"]:
        """ "ackermann" (speed, steering) or "differential" (v, omega)."""
    @property
    def time(self) -> _F64:
        """Seconds since the start (T,)."""
    @property
    def pose(self) -> _F64:
        """Poses (T, 3): x, y (m) and heading (rad) of the rear axle."""
    @property
    def perception(self) -> _F64:
        """Perceptions (T, n), as the memory sees them."""
    @property
    def motor(self) -> _F64:
        """Motor commands (T, 2): speed (m/s) and steering (rad), or v (m/s) and omega (rad/s)."""
    @property
    def scans(self) -> _F64 | None:
        """A range finder's raw beams (T, beams), m, where known (a recording's or a
        bag's; a log keeps only the perception's bins); None otherwise.
        """
    @property
    def route(self) -> str | None:
        """The route the teacher drove, if recorded in an arena."""
    @property
    def reached_goal(self) -> bool | None:
        """Whether the teacher reached the goal (recorded logs only)."""
    @property
    def collisions(self) -> int | None:
        """Steps at which the teacher's motion was blocked (recorded logs only)."""
    def __len__(self) -> int:
        """Return len(self)."""

@final
class Arena:
    """An arena (docs/arena-format.md): walls, floor, light, beacons, obstacles, routes, home."""
    @staticmethod
    def load(path: _Path) -> Arena:
        """Reads and validates an arena TOML file."""
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Arena:
        """Parses an arena from TOML text; `origin` names it in errors."""
    @property
    def name(self) -> str:
        """The arena's name from its file."""
    @property
    def size(self) -> tuple[float, float]:
        """(width, height) in metres."""
    @property
    def floor_grey(self) -> float:
        """The floor's base grey level (patches may differ)."""
    @property
    def patches(self) -> list[tuple[tuple[float, float, float, float], float]]:
        """Floor patches as ((x_min, y_min, x_max, y_max), grey)."""
    @property
    def light(self) -> tuple[float, float, float] | None:
        """(x, y, intensity) of the light; None in an arena without one."""
    @property
    def beacons(self) -> list[tuple[float, float, float]]:
        """(x, y, intensity) of each beacon."""
    @property
    def obstacles(self) -> list[_F64]:
        """Each obstacle as a (V, 2) array of its vertices."""
    @property
    def route_names(self) -> list[str]:
        """Route names, in file order."""
    def rival_goals(self, goal: str | None = None) -> list[str]:
        """The goals that end a trial toward `goal` (default "home") as a wrong goal:
        every other route's when `goal` is a route, none toward home.
        """
    def waypoints(self, route: str) -> _F64:
        """The waypoints (W, 2) of a route."""
    def goal(self, route: str) -> tuple[float, float, float]:
        """(x, y, radius) of a route's goal region."""
    def goal_region(self, name: str) -> tuple[float, float, float]:
        """(x, y, radius) of a goal by name: "home" or a route's name."""
    def start_pose(self, route: str) -> tuple[float, float, float]:
        """The teacher's start pose (x, y, heading) of a route."""
    @property
    def home(self) -> tuple[float, float, float] | None:
        """(x, y, radius) of the home, or None."""
    @property
    def perception_layout(self) -> _Layout:
        """The robot's perception layout: (name, start, stop, unit) per group, in order."""
    @property
    def perception_dim(self) -> int:
        """The values of the robot's perception."""
    @property
    def drive(self) -> Literal["ackermann", "differential"]:
        """The robot's drive: "ackermann" (speed m/s, steering rad) or
        "differential" (v m/s, omega rad/s).
        """
    @property
    def motor_limits(self) -> tuple[float, float]:
        """The motor commands' limits: (max |speed| m/s, max |steering| rad or |omega| rad/s)."""
    @property
    def scan_angles(self) -> _F64 | None:
        """The range finder's beam angles (rad from the heading), or None."""
    @property
    def scan_bin_angles(self) -> _F64 | None:
        """The angle at the middle of each of the range finder's bins (rad from the
        heading), in perception order, or None.
        """
    @property
    def config(self) -> dict[str, dict[str, Any]]:
        """The [robot], [sensors], [behaviours] and [trial] parameters in force, as dicts."""
    def floor_at(self, x: float, y: float) -> float:
        """The floor's grey level at a point."""
    def collides(self, pose: _Pose) -> bool:
        """Whether the robot's body at `pose` overlaps a wall or an obstacle."""
    def in_obstacle(self, x: float, y: float) -> bool:
        """Whether a point lies inside an obstacle."""
    def perceive_scans(self, scans: _Floats) -> _F64:
        """The perception of raw scans (T, beams) as this robot's range finder makes
        it (T, bins): +inf (no return) reads max_range_m, -inf min_range_m, then
        clamped, rounded to float32 as a LaserScan carries it, and binned to the
        least range; a NaN range or a scan of another beam count is an error.
        """
    def sense(self, pose: _Pose, *, noise: bool = False, seed: int = 0) -> Readings:
        """The raw readings of one pose; with `noise`, the configured noise drawn from `seed`."""
    def record(
        self,
        route: str,
        *,
        start: _Pose | None = None,
        noise: bool = False,
        seed: int = 0,
        max_steps: int | None = None,
    ) -> Demonstration:
        """The teacher drives `route` (from `start`, default the route's start pose):
        the teleoperation log (a Demonstration).
        """

@final
class Teacher:
    """The teacher (pure pursuit along a route) as a trial controller."""
    def __new__(cls, arena: Arena, route: str) -> Teacher: ...

@final
class Navigator:
    """A memory behind its perception and motor scalers: the robot's navigation controller."""
    def __new__(
        cls,
        memory: SelfOrganizingSDM | PredictiveSDM | NearestNeighbour,
        *,
        perception_center: _Floats | None = None,
        perception_scale: _Floats | None = None,
        motor_center: _Floats | None = None,
        motor_scale: _Floats | None = None,
        context_lag: int = 0,
        layout: _Layout | None = None,
    ) -> Navigator: ...
    @staticmethod
    def fit(
        memory: SelfOrganizingSDM | PredictiveSDM | NearestNeighbour,
        demonstrations: _Demos,
        *,
        epochs: int = 1,
        context_lag: int = 0,
        destination: str | None = None,
        destination_radius_m: float | None = None,
        layout: _Layout | None = None,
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
        by vote, then held as if told). Destinations
        are the groups of demonstrations that end within `destination_radius_m` of
        each other, so each demonstration needs `.pose`; the fitted memory then has
        one more input dimension per destination. docs/memories.md has the equations.

        `layout`: what the perception's values are, (name, start, stop, unit) per
        group as `Arena.perception_layout` gives it; default: the demonstrations'
        own (Demonstration objects), else the seed's for a memory of 16 (32 with a
        context) inputs, else one group. The model file records it.
        """
    @property
    def layout(self) -> _Layout:
        """What the perception's values are: (name, start, stop, unit) per group."""
    @property
    def context_lag(self) -> int:
        """Steps back of the perception that joins the current one in the memory's
        address (0: the perception alone).
        """
    @property
    def destination(self) -> Literal["belief", "goal", "graph", "recognise"] | None:
        """None, "belief", "goal", "graph" or "recognise": where the destination code in the address comes from."""
    @property
    def destinations(self) -> list[tuple[str, tuple[float, float]]]:
        """The destinations, as (name, (x, y)): the route names of the demonstrations
        that end there and their mean final position. Empty without destinations.
        """
    @property
    def noise_floor(self) -> float | None:
        """The route belief's noise floor tau (scaled perception units); None without destinations."""
    @property
    def belief(self) -> _F64 | None:
        """The belief over destinations after the last step (None without destinations)."""
    def set_goal(self, goal: _Floats) -> None:
        """Tells the navigator the goal (x, y, radius); only a navigator fitted with
        destination="goal" uses it, the others ignore it.
        """
    def act(self, perception: _Floats) -> _F64:
        """The motor command (speed, steering) for a raw perception (n,); extends the history."""
    def predict(self, perceptions: _Floats, *, goal: _Floats | None = None) -> _F64:
        """The commands (T, 2) for a sequence of raw perceptions (T, n), from an empty
        history (and, with `goal`, told that goal); the navigator's own state is left
        untouched.
        """
    def recall(self, perceptions: _Floats, *, goal: _Floats | None = None, k: int = 5) -> dict[str, npt.NDArray[Any]]:
        """What the navigator recalls along a sequence of raw perceptions (T, n), from an
        empty history (told `goal` if given), as `predict` runs it: a dict of "top"
        (T, k) location indices (-1: fewer than k with saliency > 0), "saliency" (T, k),
        "where" (T, k, 2) where each was learned (NaN if not known), "weights" (T, H)
        and "estimates" (T, H, 2) the terms equation 6 fused, newest first (NaN
        while the history fills; one term for a plain memory), and "commands" (T, 2).
        """
    @property
    def location_xy(self) -> _F64 | None:
        """Where on the training routes each location was learned (m, 2): the position of
        the training step whose address is nearest the location's; None if the
        demonstrations had no poses.
        """
    @property
    def graph_nodes(self) -> _F64 | None:
        """The graph navigator's route graph: its nodes' (x, y, heading), (K, 3); None
        for the other navigators.
        """
    @property
    def landmarks(self) -> dict[str, Any] | None:
        """The graph navigator's landmarks, fitted on the demonstrations: {"light": (x,
        y, intensity), "beacons": [(x, y, intensity), ...]}; None for the others
        and for a perception without the seed's photoreceptors and IR receivers.
        """
    def predict_many(self, sequences: Sequence[_Floats], *, goals: Sequence[_Floats] | None = None) -> list[_F64]:
        """`predict` for a list of sequences (each (T_i, n)), in parallel; `goals`: one
        (x, y, radius) per sequence for a navigator told the goal.
        """
    def reset(self) -> None:
        """Clears the perception history and the belief (a told goal stays)."""
    @property
    def perception_center(self) -> _F64:
        """The perception scaler's centre (n,): the memory sees (p - center) / scale."""
    @property
    def perception_scale(self) -> _F64:
        """The perception scaler's scale (n,)."""
    @property
    def motor_center(self) -> _F64:
        """The motor scaler's centre (2,): the command is o * scale + center."""
    @property
    def motor_scale(self) -> _F64:
        """The motor scaler's scale (2,)."""
    @property
    def memory(self) -> SelfOrganizingSDM | PredictiveSDM | NearestNeighbour:
        """A copy of the memory: a SelfOrganizingSDM, PredictiveSDM or NearestNeighbour."""
    def save(self, path: _Path, *, metadata: Any = None) -> None:
        """Saves the memory and the navigator's header in one model file (under the
        header's user metadata "navigator"; `metadata` is stored beside it).
        """
    @staticmethod
    def load(path: _Path) -> Navigator:
        """Loads a navigator saved by `save` (or by `psdm train`)."""
    @staticmethod
    def load_metadata(path: _Path) -> Any:
        """The metadata stored beside the navigator's header by `save(metadata=...)`."""

@final
class Episode:
    """A trial driven one step at a time: `sense()` reads the sensors at the current
    pose (drawing their noise), `act((speed, steering), reflexes=True)` takes a step.
    Driven by a controller's commands it is the trial `run_trial` runs with the same
    seed, step for step. The arguments are `run_trial`'s.
    """
    def __new__(
        cls,
        arena: Arena,
        start: _Pose,
        *,
        goal: _GoalArg | None = None,
        other_goals: Iterable[_GoalArg] | None = None,
        seed: int | None = None,
        max_steps: int | None = None,
    ) -> Episode: ...
    def sense(self) -> Readings:
        """Reads the sensors at the current pose; the readings the next `act` decides on."""
    def act(
        self, action: Sequence[float] | _Floats, *, reflexes: bool = True
    ) -> tuple[Literal["navigation", "avoidance", "recovery"], tuple[float, float], bool]:
        """One step with the navigation command (speed m/s, steering rad), clamped to the
        robot's limits; with `reflexes` the collision recovery and obstacle avoidance
        layers may inhibit it. Returns (behaviour, executed command, collision began).
        """
    @property
    def pose(self) -> tuple[float, float, float]:
        """The pose now (x, y, heading)."""
    @property
    def steps(self) -> int:
        """Steps taken."""
    @property
    def done(self) -> bool:
        """Whether the trial has ended (an outcome, or max_steps taken)."""
    @property
    def outcome(self) -> Literal["success", "wrong_goal", "collisions", "stuck"] | None:
        """ "success", "wrong_goal", "collisions" or "stuck" once the trial ended so, else None
        (also at max_steps: that ends a trial as a timeout only in `result()`).
        """
    @property
    def reached(self) -> str | None:
        """The goal the robot is in, once it reached one: the trial's goal or another's name."""
    def result(self) -> TrialResult:
        """The trial so far as a TrialResult (a timeout if it has not ended otherwise)."""

@final
class TrialResult:
    """The record of one trial."""
    @property
    def outcome(self) -> Literal["success", "wrong_goal", "timeout", "collisions", "stuck"]:
        """ "success", "wrong_goal", "timeout", "collisions" or "stuck"."""
    @property
    def reached(self) -> str | None:
        """The other goal reached first, for a wrong goal."""
    @property
    def goal(self) -> str:
        """The goal the trial sought: "home", a route name or "(x, y)"."""
    @property
    def seed(self) -> int | None:
        """The noise seed of the trial (None: noise-free)."""
    @property
    def success(self) -> bool:
        """Whether the trial ended in its goal."""
    @property
    def poses(self) -> _F64:
        """Poses (steps + 1, 3): before every step, and the last."""
    @property
    def perceptions(self) -> _F64:
        """Perceptions (T, n) along the trial in the body's layout, as the memory saw them."""
    @property
    def motors(self) -> _F64:
        """Executed commands (steps, 2)."""
    @property
    def beliefs(self) -> _F64 | None:
        """The navigator's belief over its destinations after each step (steps, G);
        None for controllers without one (docs/memories.md).
        """
    @property
    def estimates(self) -> _F64 | None:
        """Where the graph navigator believed it was at each step, (steps, 3) (x, y,
        heading; NaN where it was not confident); None for the other controllers.
        """
    @property
    def plans(self) -> list[_F64] | None:
        """The graph navigator's plan at each step: one (K, 2) array of the points it
        aims along (K = 0: lost); None for the other controllers.
        """
    @property
    def behaviours(self) -> _U8:
        """The behaviour in control per step: 0 navigation, 1 avoidance, 2 recovery."""
    @property
    def steps(self) -> int:
        """Steps taken."""
    @property
    def time_secs(self) -> float:
        """Simulated seconds taken."""
    @property
    def path_length_m(self) -> float:
        """Length of the path driven, m."""
    @property
    def collisions(self) -> int:
        """Steps that ended blocked by a wall or an obstacle."""
    @property
    def avoidance_steps(self) -> int:
        """Steps in which the obstacle-avoidance layer was in charge."""
    @property
    def recovery_steps(self) -> int:
        """Steps in which the collision-recovery layer was in charge."""
    @property
    def final_distance_m(self) -> float:
        """Distance from the final pose to the goal's centre."""
    def metrics(self) -> dict[str, Any]:
        """The metrics as a dict (no arrays)."""

_Controller: TypeAlias = (
    Teacher | Navigator | SelfOrganizingSDM | PredictiveSDM | NearestNeighbour | Callable[[_F64, _F64], Any]
)

def run_trial(
    arena: Arena,
    controller: _Controller,
    start: _Pose,
    *,
    goal: _GoalArg | None = None,
    other_goals: Iterable[_GoalArg] | None = None,
    seed: int | None = None,
    max_steps: int | None = None,
) -> TrialResult:
    """Runs one trial from `start` (x, y, heading). `goal`: "home" (default), a route name,
    or (x, y, radius); `other_goals`: regions that end the trial as a wrong goal when
    the robot comes into one; `seed`: sensor and actuator noise (None: noise-free).
    """

def address_dim(context_lag: int, perception_dim: int = 16) -> int:
    """The input_dim of the memory a navigator with this `context_lag` drives, for
    perceptions of `perception_dim` values (the seed's 16): n for the perception
    alone (0), 2 n for the perception and the one `context_lag` back. A navigator
    with destinations adds one dimension per destination when it fits.
    """

def simd_level() -> Literal["avx512", "avx2", "portable"]:
    """Which compiled variant ("avx512", "avx2" or "portable") the self-organizing and
    predictive memories' serial loops use on this CPU (`PSDM_SIMD` forces one).
    """

def set_threads(n: int | None) -> int | None:
    """Sets the pool of the calling Python thread to `n` threads (None: rayon's global
    pool); returns the previous setting. `psdm.threads` wraps it.
    """

def get_threads() -> int | None:
    """The calling Python thread's setting (None: rayon's global pool)."""

def max_threads() -> int:
    """The most threads a pool may have: four per core (more only thrash; 10,000
    froze a 2-core machine).
    """

def threads_in_use() -> int:
    """How many threads a call from here runs on: the pool's size if one is set, else
    the global pool's.
    """

def request_stop() -> None:
    """Asks every running psdm call, on every thread, to stop at its next step (it
    then raises KeyboardInterrupt); `clear_stop` ends the request once they have.
    For a Python thread that waits on others when Ctrl-C reaches it.
    """

def clear_stop() -> None:
    """Ends a request made by `request_stop`."""

def run_trials(
    arena: Arena,
    controller: _Controller,
    starts: _Floats,
    *,
    goal: _GoalArg | None = None,
    other_goals: Iterable[_GoalArg] | None = None,
    seeds: int | Sequence[int] | None = None,
    max_steps: int | None = None,
    kidnaps: _Floats | None = None,
) -> list[TrialResult]:
    """Runs a batch of trials from `starts` (N, 3): natively and in parallel for a Teacher,
    a Navigator or a memory; one by one for a Python callable. `seeds`: None
    (noise-free), an int s (trial i gets s + i) or N ints. `kidnaps` (N, 4): trial
    i is carried to (x, y, heading) = row[1..4] before step row[0] (a step < 1: never).
    """
