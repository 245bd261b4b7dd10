"""One replay buffer over two episode storages: the agent's and the demonstrations'.

``make_replay_buffer`` returns a plain ``TensorDictReplayBuffer`` whose
storage holds whole episodes (rows of ``T`` transitions) from two sources
and whose sampler draws an exact share of every batch from the demo
storage. Agent rows are relabelled with hindsight goals ("future"
strategy, goals achieved after steps t+1..T); demo rows never are.

- ``AgentAndDemoStorage`` writes collected episodes to the agent storage
  and gathers sampled ``(source, episode, step, goal_step)`` indices from both.
- ``DemoShareSampler`` draws those indices.
- ``HindsightRelabel`` (a buffer transform) swaps in the hindsight goal and
  recomputes the reward with the task's own reward function.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.data.replay_buffers.samplers import Sampler
from torchrl.data.replay_buffers.storages import Storage
from torchrl.envs import Transform

from torchrl_demoaug.demos.buffer import TRANSITION_KEYS

AGENT, DEMO = 0, 1


def whole_episodes(batch: TensorDictBase) -> TensorDictBase:
    """The rows of a collected ``[n_episodes, T]`` batch that hold one whole episode each.

    Rows in which a world went unstable (its physics was reset mid-way) are
    dropped. Every other row must run from a reset to its truncation at the
    last step and end nowhere else: the collector resets every world at the
    start of each batch, so a row that does not is a bug upstream, and it
    raises here rather than reach the buffer (hindsight goals would cross
    episodes).
    """
    if ("next", "unstable") in batch.keys(True):
        stable = ~batch["next", "unstable"].reshape(batch.shape[0], -1).any(-1)
        batch = batch[stable]
    done = batch["next", "done"].reshape(batch.shape)
    whole = torch.zeros_like(done)
    whole[:, -1] = True
    misaligned = (done != whole).any(-1)
    if misaligned.any():
        row = int(misaligned.nonzero()[0, 0])
        raise RuntimeError(
            f"{int(misaligned.sum())} collected row(s) are not one whole episode (row {row} ends at steps "
            f"{done[row].nonzero().flatten().tolist()}, not only at {done.shape[-1] - 1}): "
            "each batch must start from a reset of every world"
        )
    return batch


class AgentAndDemoStorage(Storage):
    """Episode rows from two sources. Writes go to the agent storage only;
    ``add_demos`` fills the demo storage (at start, or with generated successes)."""

    def __init__(self, max_agent_episodes: int, max_demo_episodes: int, device: str = "cpu"):
        super().__init__(max_size=max_agent_episodes)
        self.agent = LazyTensorStorage(max_agent_episodes, device=device)
        self.demo = LazyTensorStorage(max_demo_episodes, device=device)
        self._demo_cursor = 0
        self.horizon: int | None = None  # steps per episode, fixed by the first episodes written

    def _check_horizon(self, episodes: TensorDictBase, source: str) -> None:
        steps = episodes.shape[-1]
        if self.horizon is None:
            self.horizon = steps
        elif steps != self.horizon:
            raise ValueError(
                f"{source} episodes have {steps} steps but stored episodes have {self.horizon}: "
                "was the demo buffer generated for another task?"
            )

    # -- writing -------------------------------------------------------------------
    def set(self, cursor, data, *, set_cursor: bool = True):
        self._check_horizon(data, "agent")
        return self.agent.set(cursor, data.select(*TRANSITION_KEYS), set_cursor=set_cursor)

    def add_demos(self, episodes: TensorDictBase) -> None:
        """Append demo episodes ``[E, T]`` (round-robin once the demo storage is full)."""
        episodes = episodes.select(*TRANSITION_KEYS)
        self._check_horizon(episodes, "demo")
        index = (torch.arange(episodes.shape[0]) + self._demo_cursor) % self.demo.max_size
        self.demo.set(index, episodes)
        self._demo_cursor = int(index[-1] + 1) % self.demo.max_size

    # -- reading -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.agent)

    def num_demo_episodes(self) -> int:
        return len(self.demo)

    def get(self, index):
        source, episode, step, goal_step = index
        parts = []
        for src, storage in ((AGENT, self.agent), (DEMO, self.demo)):
            rows = source == src
            if not rows.any():
                continue
            ep, t, g = episode[rows], step[rows], goal_step[rows]
            picked = storage.get((ep, t)).select(*TRANSITION_KEYS)
            relabel = g >= 0
            # One leaf gathered for the hindsight goals, not every key of the rows: LazyTensorStorage
            # has no per-key get, so its TensorDict (``_storage``) is read directly.
            achieved = storage._storage.get(("next", "achieved_goal"))
            picked.set("hindsight_goal", achieved[ep, g.clamp(min=0)])
            picked.set("relabel", relabel)
            picked.set("from_demo", torch.full_like(relabel, src == DEMO))
            parts.append(picked)
        return torch.cat(parts) if len(parts) > 1 else parts[0]

    # -- state ---------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "agent": self.agent.state_dict(),
            "demo": self.demo.state_dict(),
            "demo_cursor": self._demo_cursor,
            "horizon": self.horizon,
        }

    def load_state_dict(self, state_dict: dict) -> None:
        self.agent.load_state_dict(state_dict["agent"])
        self.demo.load_state_dict(state_dict["demo"])
        self._demo_cursor = state_dict["demo_cursor"]
        self.horizon = state_dict["horizon"]

    def dumps(self, path) -> None:
        """Write the filled episode rows only: a storage allocates its full capacity at the
        first write, and dumping all of it would cost a paper-sized buffer (1 M transitions)
        on disk for every checkpoint of an 8,000-step run."""
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        for name, storage in (("agent", self.agent), ("demo", self.demo)):
            if len(storage):
                storage._storage[: len(storage)].memmap(path / name, copy_existing=True)
        (path / "cursor.json").write_text(json.dumps({"demo_cursor": self._demo_cursor, "horizon": self.horizon}))

    def loads(self, path) -> None:
        path = Path(path)
        if not (path / "cursor.json").is_file():
            raise FileNotFoundError(
                f"{path} holds no cursor.json: not a buffer saved by this version of torchrl-demoaug's AgentAndDemoStorage"
            )
        for name, storage in (("agent", self.agent), ("demo", self.demo)):
            if not (path / name).exists():
                continue
            if (path / name / "storage_metadata.json").is_file():  # written before only the filled rows were: torchrl's own layout
                storage.loads(path / name)
                continue
            rows = TensorDict.load_memmap(path / name)
            if rows.shape[0] > storage.max_size:
                raise ValueError(
                    f"{path / name} holds {rows.shape[0]} {name} episodes but this buffer keeps at most "
                    f"{storage.max_size} (buffer.max_{name}_episodes): load it with a buffer at least that large"
                )
            if not storage.initialized:
                storage._init(rows[0])
            storage._storage[: rows.shape[0]].copy_(rows)
            storage._len = rows.shape[0]
        meta = json.loads((path / "cursor.json").read_text())
        self._demo_cursor, self.horizon = meta["demo_cursor"], meta["horizon"]

    def _empty(self) -> None:
        self.agent._empty()

    def contains(self, item):
        return self.agent.contains(item)


class DemoShareSampler(Sampler):
    """Exactly ``round(demo_share * batch_size)`` rows from the demo storage, the rest
    from the agent's; each agent row gets a hindsight goal with probability
    ``her_ratio`` (1 - 1/(1+k) for the "future" strategy with k relabelled goals)."""

    def __init__(self, demo_share: float = 0.25, her_ratio: float = 0.8, seed: int | None = None):
        super().__init__()
        if not 0.0 <= demo_share <= 1.0:
            raise ValueError(f"demo_share must be in [0, 1], got {demo_share}")
        if not 0.0 <= her_ratio <= 1.0:
            raise ValueError(f"her_ratio must be in [0, 1], got {her_ratio}")
        self.demo_share = demo_share
        self.her_ratio = her_ratio
        self.generator = torch.Generator()
        self.generator.manual_seed(seed if seed is not None else torch.seed())

    def sample(self, storage: AgentAndDemoStorage, batch_size: int):
        n_agent_eps, n_demo_eps = len(storage.agent), len(storage.demo)
        n_demo = round(self.demo_share * batch_size) if n_demo_eps else 0
        n_agent = batch_size - n_demo
        if n_agent and not n_agent_eps:
            raise RuntimeError("the agent storage is empty: collect episodes before sampling")
        g = self.generator
        horizon = storage.horizon

        agent_ep = torch.randint(n_agent_eps or 1, (n_agent,), generator=g)
        agent_t = torch.randint(horizon, (n_agent,), generator=g)
        agent_goal_step = self._goal_steps(agent_t, horizon)

        demo_ep = torch.randint(n_demo_eps or 1, (n_demo,), generator=g)
        demo_t = torch.randint(horizon, (n_demo,), generator=g)
        source = torch.cat([torch.full((n_agent,), AGENT), torch.full((n_demo,), DEMO)])
        index = (
            source,
            torch.cat([agent_ep, demo_ep]),
            torch.cat([agent_t, demo_t]),
            torch.cat([agent_goal_step, torch.full((n_demo,), -1)]),
        )
        return index, {}

    def _goal_steps(self, step: torch.Tensor, horizon: int) -> torch.Tensor:
        """Per row, the step whose ("next", "achieved_goal") becomes its goal, or -1 to keep its own.

        "future": with probability ``her_ratio`` a step drawn uniformly from
        [t, T-1], i.e. the goal achieved at one of the states t+1..T.
        """
        g = self.generator
        relabel = torch.rand(step.shape, generator=g) < self.her_ratio
        future = step + (torch.rand(step.shape, generator=g) * (horizon - step)).long()
        return torch.where(relabel, future, torch.full_like(future, -1))

    def goals_as_sampled(self, episodes: TensorDictBase) -> torch.Tensor:
        """The desired goals of every transition of ``episodes [E, T]`` after hindsight relabelling
        as ``sample`` relabels agent rows: the goals the learner trains on, for the normaliser's
        statistics (the HER reference implementation updates them from such relabelled samples)."""
        n_episodes, horizon = episodes.shape
        step = torch.arange(horizon).expand(n_episodes, horizon)
        goal_step = self._goal_steps(step, horizon)
        achieved = episodes.get(("next", "achieved_goal"))
        hindsight = torch.gather(achieved, 1, goal_step.clamp(min=0).unsqueeze(-1).expand_as(achieved))
        return torch.where((goal_step >= 0).unsqueeze(-1), hindsight, episodes.get("desired_goal"))

    def state_dict(self) -> dict:
        return {"demo_share": self.demo_share, "her_ratio": self.her_ratio, "rng": self.generator.get_state()}

    def load_state_dict(self, state_dict: dict) -> None:
        self.demo_share = state_dict["demo_share"]
        self.her_ratio = state_dict["her_ratio"]
        self.generator.set_state(state_dict["rng"])

    def _empty(self) -> None:
        pass

    def dumps(self, path) -> None:
        path = Path(path)
        path.mkdir(parents=True, exist_ok=True)
        torch.save(self.state_dict(), path / "sampler_state.pt")

    def loads(self, path) -> None:
        self.load_state_dict(torch.load(Path(path) / "sampler_state.pt", weights_only=True))  # floats and a generator state


class HindsightRelabel(Transform):
    """Replace the goal of rows marked ``relabel`` by their hindsight goal and
    recompute their reward with ``reward_fn(achieved_goal, desired_goal)``."""

    def __init__(self, reward_fn: Callable[[torch.Tensor, torch.Tensor], torch.Tensor]):
        super().__init__()
        self.reward_fn = reward_fn

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        relabel = tensordict.get("relabel").unsqueeze(-1)
        goal = torch.where(relabel, tensordict.get("hindsight_goal"), tensordict.get("desired_goal"))
        tensordict.set("desired_goal", goal)
        tensordict.set(("next", "desired_goal"), goal)
        reward = self.reward_fn(tensordict.get(("next", "achieved_goal")), goal).unsqueeze(-1)
        tensordict.set(("next", "reward"), torch.where(relabel, reward, tensordict.get(("next", "reward"))))
        return tensordict


def make_replay_buffer(
    reward_fn,
    *,
    max_agent_episodes: int,
    max_demo_episodes: int,
    batch_size: int,
    demo_share: float,
    her: bool = True,
    her_k: int = 4,
    seed: int | None = None,
) -> TensorDictReplayBuffer:
    her_ratio = 1.0 - 1.0 / (1.0 + her_k) if her else 0.0
    return TensorDictReplayBuffer(
        storage=AgentAndDemoStorage(max_agent_episodes, max_demo_episodes),
        sampler=DemoShareSampler(demo_share, her_ratio, seed),
        transform=HindsightRelabel(reward_fn),
        batch_size=batch_size,
        collate_fn=_already_batched,
    )


def _already_batched(data: TensorDictBase) -> TensorDictBase:
    return data  # the storage gathers a batch TensorDict itself
