"""Cross-validate psdm's self-organizing memory against scikit-learn's
k-nearest-neighbour regressor on the robot's own demonstrations (perception ->
motor command), one fold per group of demonstrations so that no fold tests on a
drive it trained on. Needs `pip install predictive-sdm[sklearn]`.

    .venv/bin/python examples/sklearn_cross_validation.py
"""

from __future__ import annotations

import numpy as np
from sklearn.model_selection import GroupKFold, cross_val_score
from sklearn.neighbors import KNeighborsRegressor
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import StandardScaler

import psdm
from psdm.experiments import PROTOCOL
from psdm.experiments.suites import builtin_arena
from psdm.experiments.training import record_demos
from psdm.sklearn import SelfOrganizingRegressor

arena = psdm.Arena.load(builtin_arena("aliasing"))
demos, _ = record_demos(arena, 0, PROTOCOL)
X = np.concatenate([d.perception for d in demos])
y = np.concatenate([d.motor for d in demos])
groups = np.concatenate([np.full(len(d.perception), i) for i, d in enumerate(demos)])
print(f"{len(demos)} demonstrations, {len(X):,} steps; 4 folds by demonstration; R^2 of (speed, steering)")

models = {
    "psdm SelfOrganizingRegressor": SelfOrganizingRegressor(random_state=0),
    "psdm SelfOrganizingRegressor, 512 locations": SelfOrganizingRegressor(locations=512, random_state=0),
    "sklearn KNeighborsRegressor(5), standardised": make_pipeline(StandardScaler(), KNeighborsRegressor(5)),
    "sklearn KNeighborsRegressor(1), standardised": make_pipeline(StandardScaler(), KNeighborsRegressor(1)),
}
for name, model in models.items():
    scores = cross_val_score(model, X, y, groups=groups, cv=GroupKFold(n_splits=4))
    print(f"{name:48s} R^2 {scores.mean():.3f} (folds {', '.join(f'{s:.3f}' for s in scores)})")
