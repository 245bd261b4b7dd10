"""Pre-play (the paper's "demonstration based pre-play") as a TorchRL transform.

At every reset, each world of the batch starts a pre-play episode with
probability ``share``: it draws ``n ~ U{min_steps, ..., max_steps}`` (0 and T-1,
the paper's, unless a ``ReverseCurriculum`` moves them) and, for its first
``n`` steps, the env executes the action of a demonstration-like trajectory
generated for THIS episode's own block starts and goals (rescaled demo + OU
noise + P tracking); then the policy acts. The executed action replaces the
policy's in the collected data, and ``("next", "preplay")`` marks the steps
that were driven by the demonstration.

Starts and goals are read from the reset tensordict (``achieved_goal`` is
where the blocks are, ``desired_goal`` where they must go), so the same
transform works on the simulated and on the hardware env.
"""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.data import Categorical, Composite
from torchrl.envs import EnvBase, Transform, TransformedEnv

from torchrl_demoaug.demos.augment import DemoFollower
from torchrl_demoaug.demos.format import Demonstration
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.tracking import PAPER_TRACKING, Tracking
from torchrl_demoaug.learner.evaluation import evaluate

PREPLAY_STREAM = 0x9E37  # spawn key that sets pre-play's stream apart from the worlds'


class PrePlay(Transform):
    def __init__(
        self,
        demo: Demonstration,
        num_worlds: int,
        episode_steps: int,
        share: float = 0.5,
        noise: NoiseRanges | None = None,
        seed: int | None = None,
        tracking: Tracking = PAPER_TRACKING,
    ):
        super().__init__(in_keys=[], out_keys=["preplay"])
        if not 0.0 <= share <= 1.0:
            raise ValueError(f"pre-play share must be in [0, 1], got {share}")
        self.share = share
        self.episode_steps = episode_steps
        self.rng = self._stream(seed)
        self.follower = DemoFollower(demo, num_worlds, episode_steps, noise or NoiseRanges(), self.rng, tracking)
        self.n_objects = demo.object_starts.shape[0]
        self.min_steps = 0  # the shortest pre-play drawn (a ReverseCurriculum's floor) ...
        self.max_steps = episode_steps - 1  # ... and the longest (its judge's band)
        self.preplay_steps = np.zeros(num_worlds, dtype=np.int64)  # n of each world's episode (0: none)
        self.elapsed = np.zeros(num_worlds, dtype=np.int64)
        self._driven = np.zeros(num_worlds, dtype=bool)

    @staticmethod
    def _stream(seed: int | None) -> np.random.Generator:
        # Apart from the env's own streams, which are spawned from the same seed.
        return np.random.default_rng(None if seed is None else np.random.SeedSequence([seed, PREPLAY_STREAM]))

    def seed(self, seed: int | None) -> None:
        """Draw from a new stream (which episodes are pre-played, for how long, their noise)."""
        self.rng = self._stream(seed)
        self.follower.noise.reset(rng=self.rng)

    def random_state(self) -> dict:
        return self.rng.bit_generator.state

    def load_random_state(self, state: dict) -> None:
        self.rng.bit_generator.state = state  # in place: the follower's noise draws from this Generator too

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        n = len(self.elapsed)
        mask = None
        if tensordict is not None and "_reset" in tensordict:
            mask = tensordict.get("_reset").reshape(-1).cpu().numpy()
        worlds = np.arange(n) if mask is None else np.flatnonzero(mask)
        starts = tensordict_reset.get("achieved_goal").cpu().numpy().reshape(n, self.n_objects, 3)
        goals = tensordict_reset.get("desired_goal").cpu().numpy().reshape(n, self.n_objects, 3)
        self.follower.reset(mask, starts.astype(np.float64), goals.astype(np.float64))
        active = self.rng.random(len(worlds)) < self.share
        drawn = self.rng.integers(self.min_steps, self.max_steps + 1, len(worlds))
        self.preplay_steps[worlds] = np.where(active, drawn, 0)
        self.elapsed[worlds] = 0
        tensordict_reset.set("preplay", torch.zeros(n, 1, dtype=torch.bool, device=tensordict_reset.device))
        return tensordict_reset

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._driven = self.elapsed < self.preplay_steps
        if self._driven.any():
            observation = tensordict.get("observation").cpu().numpy().astype(np.float64)
            scripted = self.follower.act(observation, self.elapsed)
            action = tensordict.get("action")
            driven = torch.as_tensor(self._driven, device=action.device)
            # In place: the env works on a shallow copy of the collector's tensordict,
            # so writing into the action tensor itself is what stores the executed action.
            action[driven] = torch.as_tensor(scripted, dtype=action.dtype, device=action.device)[driven]
        self.elapsed += 1
        return tensordict

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        driven = torch.as_tensor(self._driven, device=next_tensordict.device).reshape(-1, 1)
        next_tensordict.set("preplay", driven)
        return next_tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        observation_spec["preplay"] = Categorical(
            2, shape=(*observation_spec.shape, 1), dtype=torch.bool, device=observation_spec.device
        )
        return observation_spec


class ReverseCurriculum:
    """Pre-play as a reverse curriculum (Salimans and Chen 2018, learning from a single
    demonstration; not the paper's method): pre-played episodes first hand over late, near
    the generated trajectory's end, so the agent first learns to finish the task; the
    hand-over moves back as it succeeds from there, until ``n ~ U{0, ..., T-1}`` again.

    ``start``: the first floor of ``n``, as a share of the episode. After each epoch the
    deterministic policy is evaluated in ``judge`` (an env whose every episode is pre-played
    from ``n ~ U{floor, ..., T-1}``, or with ``band`` from the band just above the floor,
    ``n ~ U{floor, ..., floor + band - 1}``); while it succeeds in ``success`` of them, the
    floor moves back by ``step`` (a share of the episode) and it is evaluated again. Judged on
    evaluation, not on the training episodes: their exploration (30% random actions) keeps
    their success at a fraction of the policy's (stack: 0.15-0.24 in training, where the
    deterministic policy finished about half of the episodes handed over at step 60 or later;
    docs/RESULTS.md). Judged on all of ``floor..T-1``, the late hand-overs, which the policy
    finishes most often, carry the floor back before the early ones are learned (stack: at
    the floor of 0, success 0.09-0.29 for hand-overs before step 30, 0.54-0.65 after 60);
    ``band`` (Salimans and Chen's window of starts) asks for the hardest ones only.
    """

    def __init__(self, preplay: PrePlay, judge: TransformedEnv, start: float, step: float, success: float,
                 band: float | None = None):
        if not (0.0 <= start < 1.0 and 0.0 < step <= 1.0 and 0.0 <= success <= 1.0
                and (band is None or 0.0 < band <= 1.0)):
            raise ValueError(
                f"pre-play curriculum start={start}, step={step}, success={success}, band={band}: "
                "need 0 <= start < 1, 0 < step <= 1, 0 <= success <= 1 and band null or in (0, 1]"
            )
        self.preplay, self.judge = preplay, judge
        self.judge.transform.share = 1.0
        self.step = max(1, round(step * preplay.episode_steps))
        self.success = success
        self.band = None if band is None else max(1, round(band * preplay.episode_steps))
        self.preplay.min_steps = min(round(start * preplay.episode_steps), preplay.episode_steps - 1)

    @property
    def floor(self) -> int:
        return self.preplay.min_steps

    def advance(self, policy) -> float:
        """Move the floor back as far as ``policy`` passes; the success of the last evaluation."""
        success = float("nan")
        while self.floor > 0:
            self.judge.transform.min_steps = self.floor
            if self.band is not None:
                self.judge.transform.max_steps = min(self.floor + self.band, self.preplay.episode_steps) - 1
            success = evaluate(self.judge, policy)
            if success < self.success:
                break
            self.preplay.min_steps = max(0, self.floor - self.step)
        return success

    def state_dict(self) -> dict:
        # The judge's streams run on from epoch to epoch: a resume continues them.
        return {"floor": self.floor, "judge_streams": self.judge.random_state()}

    def load_state_dict(self, state: dict) -> None:
        self.preplay.min_steps = state["floor"]
        if "judge_streams" in state:  # absent from checkpoints written before they were kept
            self.judge.load_random_state(state["judge_streams"])

    def close(self) -> None:
        self.judge.close()


class PrePlayEnv(TransformedEnv):
    """An env with pre-play whose ``set_seed`` re-seeds pre-play's draws too (a TransformedEnv
    seeds only its base env), so every collection worker, and every epoch, has its own."""

    def __init__(self, env: EnvBase, preplay: PrePlay):
        super().__init__(env, preplay)

    @property
    def task(self):
        return self.base_env.task

    def set_seed(self, seed: int | None = None, static_seed: bool = False) -> int | None:
        self.transform.seed(seed)
        return super().set_seed(seed, static_seed=static_seed)

    def random_state(self) -> dict:
        """The base env's streams and pre-play's (``load_random_state`` continues them): for a checkpoint."""
        return {"env": self.base_env.random_state(), "preplay": self.transform.random_state()}

    def load_random_state(self, state: dict) -> None:
        self.base_env.load_random_state(state["env"])
        self.transform.load_random_state(state["preplay"])
