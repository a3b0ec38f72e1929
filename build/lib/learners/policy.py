"""What every fitted policy offers: ``predict`` from ``predict_proba``."""

from __future__ import annotations

import numpy as np


class PolicyMixin:
    """``predict(states)``: the most likely action, ties broken toward the lowest index."""

    def predict_proba(self, states: np.ndarray) -> np.ndarray:  # pragma: no cover - interface
        raise NotImplementedError

    def predict(self, states: np.ndarray) -> np.ndarray:
        return np.argmax(self.predict_proba(states), axis=1)  # argmax returns the first maximum
