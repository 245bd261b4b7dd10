"""Ornstein-Uhlenbeck action noise for N worlds, with per-episode parameters.

Each world's noise follows the Euler step of the OU process

    x <- x + theta * (mu - x) * dt + sigma * sqrt(dt) * eps,   eps ~ N(0, I),

starting from ``x = mu`` at every reset, where a new ``sigma`` and ``theta``
are drawn for that world's episode from uniform ranges (the paper's
augmentation: sigma ~ U(0, 0.3), theta ~ U(0.1, 0.5)). The process is
mean-reverting: E[x_{t+1} | x_t] = mu + (1 - theta * dt) (x_t - mu).
Why ``dt`` defaults to 0.01 is in docs/DEMOS.md ("Noise").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Rngs = np.random.Generator | Sequence[np.random.Generator]

# The time step of the classic DDPG OU action noise (OpenAI baselines'
# OrnsteinUhlenbeckActionNoise); see docs/DEMOS.md for the measured effect of
# other readings of the authors' "OU-like" process.
DEFAULT_OU_DT = 0.01


@dataclass(frozen=True)
class NoiseRanges:
    """Where each episode's OU parameters are drawn from (uniform, inclusive bounds) and the time step."""

    sigma: tuple[float, float] = (0.0, 0.3)
    theta: tuple[float, float] = (0.1, 0.5)
    dt: float = DEFAULT_OU_DT

    def __post_init__(self):
        for name in ("sigma", "theta"):
            low, high = getattr(self, name)
            if not 0.0 <= low <= high:
                raise ValueError(f"{name} range must satisfy 0 <= low <= high, got ({low}, {high})")
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt}")
        if self.theta[1] * self.dt > 1.0:
            raise ValueError(f"theta * dt must be <= 1 for a stable Euler step, got {self.theta[1]} * {self.dt}")

    def as_dict(self) -> dict:
        return {"sigma": list(self.sigma), "theta": list(self.theta), "dt": self.dt}


AUTHORS_NOISE = NoiseRanges()  # sigma ~ U(0, 0.3), theta ~ U(0.1, 0.5), dt DEFAULT_OU_DT


class OUNoise:
    """OU noise ``[num_worlds, dim]``; each world keeps its own sigma and theta for a whole episode.

    ``rng`` is one Generator shared by all worlds, or one Generator per world
    (then a world's noise does not depend on how many worlds run beside it).
    """

    def __init__(self, num_worlds: int, dim: int, ranges: NoiseRanges, rng: Rngs, mu: float = 0.0):
        self.num_worlds = num_worlds
        self.dim = dim
        self.ranges = ranges
        self.mu = mu
        self.rng = self._check_rngs(rng)
        self.sigma = np.zeros(num_worlds)
        self.theta = np.zeros(num_worlds)
        self.state = np.full((num_worlds, dim), mu)
        self.reset()

    def _check_rngs(self, rng: Rngs) -> Rngs:
        if not isinstance(rng, np.random.Generator):
            rng = list(rng)
            if len(rng) != self.num_worlds:
                raise ValueError(f"expected one Generator per world ({self.num_worlds}), got {len(rng)}")
        return rng

    def reset(self, mask: np.ndarray | None = None, rng: Rngs | None = None) -> None:
        """Start new episodes in the worlds of ``mask [N]`` (all if None): new sigma and theta, state back to mu.

        ``rng`` replaces the stored generator(s) from now on.
        """
        if rng is not None:
            self.rng = self._check_rngs(rng)
        worlds = np.arange(self.num_worlds) if mask is None else np.flatnonzero(mask)
        (s_low, s_high), (t_low, t_high) = self.ranges.sigma, self.ranges.theta
        if isinstance(self.rng, np.random.Generator):
            self.sigma[worlds] = self.rng.uniform(s_low, s_high, size=len(worlds))
            self.theta[worlds] = self.rng.uniform(t_low, t_high, size=len(worlds))
        else:
            for i in worlds:
                self.sigma[i] = self.rng[i].uniform(s_low, s_high)
                self.theta[i] = self.rng[i].uniform(t_low, t_high)
        self.state[worlds] = self.mu

    def sample(self) -> np.ndarray:
        """Advance every world one step and return the new noise ``[N, dim]`` (a copy)."""
        if isinstance(self.rng, np.random.Generator):
            eps = self.rng.standard_normal((self.num_worlds, self.dim))
        else:
            eps = np.stack([r.standard_normal(self.dim) for r in self.rng])
        dt = self.ranges.dt
        self.state += self.theta[:, None] * (self.mu - self.state) * dt + self.sigma[:, None] * np.sqrt(dt) * eps
        return self.state.copy()
