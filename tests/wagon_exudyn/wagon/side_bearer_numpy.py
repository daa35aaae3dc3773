"""Numpy twin of :func:`wagon_exudyn.wagon.side_bearer.side_bearer_force`, the tests' oracle."""
import numpy as np


def side_bearer_force_numpy(d, k, preload, travel, k_stop):
    """Vectorised twin of :func:`side_bearer_force`, for tests."""
    d = np.asarray(d, float)
    d0 = preload / k
    linear = k * (np.minimum(d, travel) + d0)
    return np.where(d < -d0, 0.0, linear + k_stop * np.maximum(d - travel, 0.0))
