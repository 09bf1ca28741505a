"""Spaces: gymnasium.spaces.Box when gymnasium is installed, else a stand-in with the same
shape, low, high, dtype, sample() and contains(), so that gridrl never requires gymnasium."""

import numpy as np

try:  # pragma: no cover - depends on the machine
    from gymnasium.spaces import Box as _GymBox
except ImportError:  # pragma: no cover
    _GymBox = None


class _Box:
    """A box in R^shape: the subset of gymnasium.spaces.Box that RL code reads."""

    def __init__(self, low, high, shape, dtype=np.float64, seed=None):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        """Uniform where bounded, standard normal where unbounded (as gymnasium does)."""
        finite = np.isfinite(self.low) & np.isfinite(self.high)
        out = self._rng.standard_normal(self.shape)
        out[finite] = self._rng.uniform(self.low[finite], self.high[finite])
        return out.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return (x.shape == self.shape and np.can_cast(x.dtype, self.dtype)
                and bool(np.all(x >= self.low)) and bool(np.all(x <= self.high)))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


def Box(low, high, shape, dtype=np.float64):
    """gymnasium.spaces.Box(low, high, shape, dtype) if available, else the stand-in."""
    if _GymBox is not None:  # pragma: no cover
        return _GymBox(low=low, high=high, shape=tuple(shape), dtype=dtype)
    return _Box(low, high, shape, dtype)
