"""scikit-learn estimators over psdm's memories (`pip install predictive-sdm[sklearn]`).

`SelfOrganizingRegressor` is the self-organizing SDM (seed section 3) as a
regressor: `fit(X, y)` trains it on the rows of X in order, `predict(X)` recalls
each row on its own (equation 5). `PredictiveRegressor` is the predictive SDM
(section 4): the rows are time steps, the prediction for a row fuses what the
rows before it recall (equation 6), so the order of the rows matters; `lengths`
splits X into consecutive sequences (demonstrations), as hmmlearn's estimators
do, and a history never runs from one sequence into the next.

Both standardise X with the training data's mean and standard deviation (a
feature with no spread is only centred), since the temperatures are in units of
squared distance. They take the memories' own defaults (temperature 4 annealed
to 0.05, one location per training row, addresses drawn from the rows) and
pass every scikit-learn estimator check that applies (tests/test_sklearn.py
lists the ones that do not, and why). docs/ecosystem.md has the details.
"""

from __future__ import annotations

from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_is_fitted, validate_data

import psdm

_Memory = psdm.SelfOrganizingSDM | psdm.PredictiveSDM
R = TypeVar("R", bound="_MemoryRegressor")


class _MemoryRegressor(RegressorMixin, BaseEstimator):  # type: ignore[misc]
    """What both regressors share: parameters, standardisation, online training.
    A fitted regressor pickles (joblib, cross-validation in processes): its memory
    pickles through psdm's model file (its `__reduce__`, psdm.memories)."""

    locations: int | None
    temperature_start: float
    temperature_end: float
    temperature: float | None
    schedule: Literal["geometric", "linear"]
    beta: float | None
    epochs: int
    standardize: bool
    random_state: Any
    memory_: _Memory

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = True
        return tags

    def _new_memory(self, locations: int, n: int, k: int, start: float) -> _Memory:
        raise NotImplementedError

    def _seed(self) -> int:
        return int(check_random_state(self.random_state).randint(0, 2**31 - 1))

    def _memory(self, rows: int, n: int, k: int, *, online: bool) -> _Memory:
        if self.epochs < 1:
            raise ValueError(f"epochs: expected an integer >= 1, got {self.epochs}")
        locations = self.locations if self.locations is not None else rows
        # Online learning has no anneal: partial_fit learns at temperature_end throughout.
        start = self.temperature_end if online else self.temperature_start
        return self._new_memory(locations, n, k, start)

    def _fit_scaler(self, X: npt.NDArray[np.float64]) -> None:
        self.mean_ = X.mean(axis=0) if self.standardize else np.zeros(X.shape[1])
        scale = X.std(axis=0) if self.standardize else np.ones(X.shape[1])
        self.scale_ = np.where(scale > 0, scale, 1.0)

    def _scaled(self, X: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return np.ascontiguousarray((X - self.mean_) / self.scale_)

    def _targets(self, y: npt.ArrayLike, first: bool) -> npt.NDArray[np.float64]:
        Y = np.asarray(y, dtype=np.float64)
        if first:
            self._y_1d = Y.ndim == 1
        return np.ascontiguousarray(Y.reshape(len(Y), -1))

    def _out(self, Y: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return Y[:, 0].copy() if self._y_1d else Y

    def _validate_xy(self, X: Any, y: Any, *, reset: bool) -> Any:
        return validate_data(self, X, y, reset=reset, dtype=np.float64, multi_output=True, y_numeric=True)

    def _validate_x(self, X: Any) -> Any:
        return validate_data(self, X, reset=False, dtype=np.float64)

    def partial_fit(self: R, X: Any, y: Any) -> R:
        """Online training on the rows of X at `temperature_end` (a PredictiveRegressor
        continues the sequence of the previous calls; `reset()` starts a new one). The
        first call draws the memory and the standardisation from its rows."""
        first = not hasattr(self, "memory_")
        X, y = self._validate_xy(X, y, reset=first)
        Y = self._targets(y, first=first)
        if first:
            self._fit_scaler(X)
            self.memory_ = self._memory(len(X), X.shape[1], Y.shape[1], online=True)
            self.memory_.initialize(self._scaled(X), Y)
        elif Y.shape[1] != self.memory_.output_dim:
            raise ValueError(f"y: expected {self.memory_.output_dim} targets per row, got {Y.shape[1]}")
        self.memory_.partial_fit(self._scaled(X), Y)
        return self


class SelfOrganizingRegressor(_MemoryRegressor):
    """The self-organizing SDM (seed section 3) as a scikit-learn regressor.

    Parameters: `locations` (default: one per training row), the anneal
    `temperature_start` -> `temperature_end` over `epochs` passes with `schedule`,
    the motor gain `beta` (None: psdm's default), the recall `temperature` (None:
    where the anneal ended), `standardize` X, and `random_state`.
    """

    def __init__(
        self,
        locations: int | None = None,
        *,
        temperature_start: float = 4.0,
        temperature_end: float = 0.05,
        temperature: float | None = None,
        schedule: Literal["geometric", "linear"] = "geometric",
        beta: float | None = None,
        epochs: int = 1,
        standardize: bool = True,
        random_state: Any = None,
    ) -> None:
        self.locations = locations
        self.temperature_start = temperature_start
        self.temperature_end = temperature_end
        self.temperature = temperature
        self.schedule = schedule
        self.beta = beta
        self.epochs = epochs
        self.standardize = standardize
        self.random_state = random_state

    def _new_memory(self, locations: int, n: int, k: int, start: float) -> _Memory:
        return psdm.SelfOrganizingSDM(
            locations=locations,
            input_dim=n,
            output_dim=k,
            seed=self._seed(),
            temperature_start=start,
            temperature_end=self.temperature_end,
            schedule=self.schedule,
            beta=self.beta,
            init="samples",
        )

    def fit(self, X: Any, y: Any) -> SelfOrganizingRegressor:
        """Trains a fresh memory on the rows of X (in order) and their targets y."""
        X, y = self._validate_xy(X, y, reset=True)
        Y = self._targets(y, first=True)
        self._fit_scaler(X)
        self.memory_ = self._memory(len(X), X.shape[1], Y.shape[1], online=False)
        self.memory_.fit(self._scaled(X), Y, epochs=self.epochs)
        return self

    def predict(self, X: Any) -> npt.NDArray[np.float64]:
        """Equation 5 for each row of X on its own."""
        check_is_fitted(self, "memory_")
        X = self._validate_x(X)
        return self._out(self.memory_.predict(self._scaled(X), temperature=self.temperature))


class PredictiveRegressor(_MemoryRegressor):
    """The predictive SDM (seed section 4) as a scikit-learn regressor over
    sequences: row t's prediction fuses the bank estimates of rows t, t-1, ...,
    t-`history` of its sequence (equation 6) with `gamma` ("uniform", "learned"
    by least squares after training, or H = history + 1 weights).

    `fit(X, y, lengths=None)` and `predict(X, lengths=None)`: `lengths` gives the
    consecutive sequences X holds (default: one). Other parameters as
    `SelfOrganizingRegressor`.
    """

    def __init__(
        self,
        locations: int | None = None,
        *,
        history: int = 8,
        gamma: Any = "uniform",
        temperature_start: float = 4.0,
        temperature_end: float = 0.05,
        temperature: float | None = None,
        schedule: Literal["geometric", "linear"] = "geometric",
        beta: float | None = None,
        epochs: int = 1,
        standardize: bool = True,
        random_state: Any = None,
    ) -> None:
        self.locations = locations
        self.history = history
        self.gamma = gamma
        self.temperature_start = temperature_start
        self.temperature_end = temperature_end
        self.temperature = temperature
        self.schedule = schedule
        self.beta = beta
        self.epochs = epochs
        self.standardize = standardize
        self.random_state = random_state

    def __sklearn_tags__(self) -> Any:
        tags = super().__sklearn_tags__()
        tags.non_deterministic = False
        return tags

    def _new_memory(self, locations: int, n: int, k: int, start: float) -> _Memory:
        return psdm.PredictiveSDM(
            locations=locations,
            input_dim=n,
            output_dim=k,
            history=self.history,
            seed=self._seed(),
            temperature_start=start,
            temperature_end=self.temperature_end,
            schedule=self.schedule,
            beta=self.beta,
            init="samples",
            gamma=self.gamma,
        )

    @staticmethod
    def _split(n_rows: int, lengths: Any) -> list[slice]:
        if lengths is None:
            return [slice(0, n_rows)]
        sizes = np.asarray(lengths)
        if sizes.ndim != 1 or len(sizes) == 0 or not np.issubdtype(sizes.dtype, np.integer) or (sizes < 1).any():
            raise ValueError(f"lengths: expected positive integers, got {lengths!r}")
        if int(sizes.sum()) != n_rows:
            raise ValueError(f"lengths: they add up to {int(sizes.sum())}, but X has {n_rows} rows")
        ends = np.cumsum(sizes)
        return [slice(int(e - s), int(e)) for s, e in zip(sizes, ends, strict=True)]

    def fit(self, X: Any, y: Any, lengths: Any = None) -> PredictiveRegressor:
        """Trains a fresh memory on the sequences of X (one, or as `lengths` says)."""
        X, y = self._validate_xy(X, y, reset=True)
        Y = self._targets(y, first=True)
        self._fit_scaler(X)
        Xs = self._scaled(X)
        demos = [(Xs[s], Y[s]) for s in self._split(len(X), lengths)]
        self.memory_ = self._memory(len(X), X.shape[1], Y.shape[1], online=False)
        self.memory_.fit(demos, epochs=self.epochs)
        return self

    def reset(self) -> PredictiveRegressor:
        """Starts a new sequence for the next `partial_fit`."""
        check_is_fitted(self, "memory_")
        self.memory_.reset()
        return self

    def predict(self, X: Any, lengths: Any = None) -> npt.NDArray[np.float64]:
        """Equation 6 along each sequence of X, each from an empty history."""
        check_is_fitted(self, "memory_")
        X = self._validate_x(X)
        Xs = self._scaled(X)
        parts = [self.memory_.predict(Xs[s], temperature=self.temperature) for s in self._split(len(X), lengths)]
        return self._out(np.concatenate(parts))
