"""Ornstein-Uhlenbeck action noise for N worlds, with per-episode parameters.

At every reset a new ``sigma`` and ``theta`` are drawn for that world's
episode from uniform ranges (the paper's augmentation: sigma ~ U(0, 0.3),
theta ~ U(0.1, 0.5)); then each step advances one of two processes:

- ``"euler"``: the Euler step of the OU process, started at ``x = mu``,
  ``x <- x + theta * (mu - x) * dt + sigma * sqrt(dt) * eps``, ``eps ~ N(0, I)``;
  mean-reverting with E[x_{t+1} | x_t] = mu + (1 - theta * dt) (x_t - mu).
  Why ``dt`` defaults to 0.01 is in docs/DEMOS.md ("Noise").
- ``"authors"``: the discrete "OU-like" process of the paper's code,
  ``x <- mu + (1 - theta) * (x - mu + u)``, ``u ~ U(-sigma, sigma)``, run for
  ``AUTHORS_WARMUP_STEPS`` steps at reset so that it is at its stationary
  spread from the first step (std sigma (1 - theta) / sqrt(3 (1 - (1 - theta)^2)):
  0.06 to 0.36 at sigma 0.3). ``dt`` plays no part.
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
PROCESSES = ("euler", "authors")
AUTHORS_WARMUP_STEPS = 50


@dataclass(frozen=True)
class NoiseRanges:
    """Where each episode's OU parameters are drawn from (uniform, inclusive bounds) and the time step."""

    sigma: tuple[float, float] = (0.0, 0.3)
    theta: tuple[float, float] = (0.1, 0.5)
    dt: float = DEFAULT_OU_DT
    process: str = "euler"

    def __post_init__(self):
        if self.process not in PROCESSES:
            raise ValueError(f"noise process must be one of {', '.join(PROCESSES)}, got {self.process!r}")
        if self.process == "authors" and self.theta[1] > 1.0:
            raise ValueError(f"the authors' process needs theta <= 1, got the range {self.theta}")
        for name in ("sigma", "theta"):
            low, high = getattr(self, name)
            if not 0.0 <= low <= high:
                raise ValueError(f"{name} range must satisfy 0 <= low <= high, got ({low}, {high})")
        if not self.dt > 0:
            raise ValueError(f"dt must be positive, got {self.dt}")
        if self.theta[1] * self.dt > 1.0:
            raise ValueError(f"theta * dt must be <= 1 for a stable Euler step, got {self.theta[1]} * {self.dt}")

    def as_dict(self) -> dict:
        return {"sigma": list(self.sigma), "theta": list(self.theta), "dt": self.dt, "process": self.process}

    @classmethod
    def from_config(cls, cfg) -> NoiseRanges:
        """From a config node with ``sigma``, ``theta`` and, optionally, ``dt`` and ``process``."""
        return cls(
            tuple(cfg["sigma"]), tuple(cfg["theta"]), cfg.get("dt", DEFAULT_OU_DT), cfg.get("process", "euler")
        )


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
        if self.ranges.process == "authors":
            for _ in range(AUTHORS_WARMUP_STEPS):
                self._advance(worlds)

    def sample(self) -> np.ndarray:
        """Advance every world one step and return the new noise ``[N, dim]`` (a copy)."""
        self._advance(np.arange(self.num_worlds))
        return self.state.copy()

    def _advance(self, worlds: np.ndarray) -> None:
        sigma, theta, x = self.sigma[worlds, None], self.theta[worlds, None], self.state[worlds]
        if self.ranges.process == "authors":
            u = self._draw(worlds, lambda r, size: r.uniform(-1.0, 1.0, size))
            self.state[worlds] = self.mu + (1.0 - theta) * (x - self.mu + sigma * u)
        else:
            eps = self._draw(worlds, lambda r, size: r.standard_normal(size))
            dt = self.ranges.dt
            self.state[worlds] = x + theta * (self.mu - x) * dt + sigma * np.sqrt(dt) * eps

    def _draw(self, worlds: np.ndarray, draw) -> np.ndarray:
        """``[len(worlds), dim]`` draws, from the shared generator or from each world's own."""
        if isinstance(self.rng, np.random.Generator):
            return draw(self.rng, (len(worlds), self.dim))
        return np.stack([draw(self.rng[i], self.dim) for i in worlds]).reshape(len(worlds), self.dim)
