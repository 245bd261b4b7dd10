"""Env stepping speed, side by side in one run (results: docs/BENCHMARKS.md).

Per task, over one full episode with random actions:
- the Gymnasium env's steps/s (one world, as ``gym.make`` wraps it);
- the TorchRL env's steps/s at N=1 (one thread) and at N=64 worlds (one thread per core);
- the floor: the same trajectories replayed as bare ``mj_step`` x 20 substeps
  with the controls the env produced (physics alone: no controller, no
  observations, no tensordicts), on the same threads;
- panda-gym's PyBullet env (one core) where the optional ``bench`` extra is installed.
With ``--backends mujoco warp --worlds 64 256 ...``, instead the TorchRL env and its bare physics
per physics backend (C MuJoCo, MuJoCo Warp; the ``warp`` extra) side by side at each N: env steps/s
and physics steps/s (substeps x worlds per second). Warp's bare physics is ``WarpWorlds.step`` with
the recorded controls (its captured graph and the read-out of the state). ``--device cuda`` puts
Warp's worlds on the GPU (C MuJoCo stays on the CPU).
With ``--gym-only``, only the first of these; with ``--fastest-steps``, instead the
env costs from each step's fastest repeat (``fastest_step_cost``), which a shared
machine's load hardly moves.
Every measurement is repeated and interleaved; medians are reported.

    python benchmarks/bench_env.py --repeats 5
"""

from __future__ import annotations

import argparse
import itertools
import os
import statistics
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import gymnasium as gym
import mujoco
import numpy as np
import torch

from torchrl_demoaug.envs import PandaEnv
from torchrl_demoaug.envs.gym_env import GYM_IDS
from torchrl_demoaug.envs.panda_gym_transfer import PANDA_GYM_IDS


class EpisodeBench:
    """One env, one fixed episode of random actions, timed as the env and as bare physics."""

    def __init__(self, task: str, num_worlds: int, threads: int, backend: str = "mujoco", device: str = "cpu"):
        self.env = PandaEnv(task, num_worlds=num_worlds, seed=0, num_threads=threads, backend=backend,
                            physics_device=device)
        self.sim = self.env.sim
        self.backend = backend
        self.steps = self.env.task.max_episode_steps
        generator = torch.Generator().manual_seed(0)
        self.actions = [torch.rand(self.env.action_spec.shape, generator=generator) * 2 - 1 for _ in range(self.steps)]
        self.pool = ThreadPoolExecutor(threads) if threads > 1 else None
        bounds = np.linspace(0, num_worlds, threads + 1).astype(int)
        self.chunks = [range(a, b) for a, b in itertools.pairwise(bounds)]
        self.controls = self._play(record=True)

    def _play(self, record: bool = False, times: np.ndarray | None = None) -> list[np.ndarray]:
        """One episode through the env from its seed-0 start; the controls it sent, if ``record``;
        each step's seconds into ``times``, if given."""
        self.env.set_seed(0)
        td = self.env.reset()
        datas, controls = self.sim.worlds.datas, []
        for k, action in enumerate(self.actions):
            td["action"] = action
            start = time.perf_counter()
            td = self.env.step(td)["next"]
            if times is not None:
                times[k] = time.perf_counter() - start
            if record:
                # Warp's worlds keep what they were last sent; C MuJoCo's live in its MjData.
                ctrl = self.sim.worlds.ctrl.copy() if self.backend == "warp" else np.stack([d.ctrl.copy() for d in datas])
                controls.append(ctrl)
        return controls

    def env_rate(self) -> float:
        start = time.perf_counter()
        self._play()
        return self.steps * self.sim.num_worlds / (time.perf_counter() - start)

    def _restart(self) -> None:
        self.env.set_seed(0)
        self.env.reset()

    def physics_rate(self) -> float:
        start = time.perf_counter()
        self._replay()
        return self.steps * self.sim.num_worlds / (time.perf_counter() - start)

    def _replay(self, times: np.ndarray | None = None) -> None:
        """The recorded controls as bare physics from the same start; each step's seconds into ``times``."""
        self._restart()
        if self.backend == "warp":
            for k, ctrl in enumerate(self.controls):
                start = time.perf_counter()
                self.sim.worlds.step(ctrl)
                if times is not None:
                    times[k] = time.perf_counter() - start
            return
        model, datas, substeps = self.sim.model, self.sim.worlds.datas, self.sim.worlds.n_substeps

        def replay(chunk, ctrl):
            for i in chunk:
                datas[i].ctrl[:] = ctrl[i]
                mujoco.mj_step(model, datas[i], substeps)

        for k, ctrl in enumerate(self.controls):
            start = time.perf_counter()
            if self.pool is None:
                replay(self.chunks[0], ctrl)
            else:
                for f in [self.pool.submit(replay, c, ctrl) for c in self.chunks]:
                    f.result()
            if times is not None:
                times[k] = time.perf_counter() - start

    def close(self) -> None:
        self.env.close()
        if self.pool is not None:
            self.pool.shutdown()


class GymEpisodeBench(EpisodeBench):
    """The same, through the Gymnasium env as ``gym.make`` gives it (one world, wrappers included)."""

    def __init__(self, task: str):
        self.env = gym.make(GYM_IDS[task])
        self.sim = self.env.unwrapped.sim
        self.steps = self.sim.task.max_episode_steps
        rng = np.random.default_rng(0)
        self.actions = [rng.uniform(-1, 1, 4).astype(np.float32) for _ in range(self.steps)]
        self.pool, self.chunks = None, [range(1)]
        self.controls = self._play(record=True)

    def _restart(self) -> None:
        self.env.reset(seed=0)

    def _play(self, record: bool = False, times: np.ndarray | None = None) -> list[np.ndarray]:
        self._restart()
        data, controls = self.sim.worlds.datas[0], []
        for k, action in enumerate(self.actions):
            start = time.perf_counter()
            self.env.step(action)
            if times is not None:
                times[k] = time.perf_counter() - start
            if record:
                controls.append(data.ctrl.copy()[None])
        return controls


def panda_gym_rate(task: str, steps: int) -> float | None:
    try:
        import gymnasium as gym
        import panda_gym  # noqa: F401
    except ImportError:
        return None
    env = gym.make(PANDA_GYM_IDS[task])
    env.reset(seed=0)
    start = time.perf_counter()
    for _ in range(steps):
        *_, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    rate = steps / (time.perf_counter() - start)
    env.close()
    return rate


def fastest_step_cost(bench: EpisodeBench, repeats: int) -> tuple[float, float]:
    """(env, physics) microseconds per step and world of the episode, each step timed alone and its
    fastest of ``repeats`` kept: on a machine shared with other processes a whole episode is nearly
    always cut by their time slices, a single step of a few hundred microseconds mostly is not."""
    env_best, physics_best, times = np.full(bench.steps, np.inf), np.full(bench.steps, np.inf), np.empty(bench.steps)
    for _ in range(repeats):
        bench._play(times=times)
        np.minimum(env_best, times, out=env_best)
        bench._replay(times)
        np.minimum(physics_best, times, out=physics_best)
    per_world = 1e6 / bench.sim.num_worlds
    return env_best.mean() * per_world, physics_best.mean() * per_world


def gym_only(tasks: list[str], repeats: int) -> None:
    import torchrl_demoaug

    print(f"library: {Path(torchrl_demoaug.__file__).parents[1]}; medians of {repeats} interleaved repeats\n")
    print("| task | Gymnasium N=1 | physics | Gymnasium/physics cost |\n|---|---|---|---|")
    for task in tasks:
        bench, rates, physics = GymEpisodeBench(task), [], []
        for _ in range(repeats):
            rates.append(bench.env_rate())
            physics.append(bench.physics_rate())
        cost = statistics.median(p / e for p, e in zip(physics, rates))
        print(f"| {task} | {statistics.median(rates):,.0f} | {statistics.median(physics):,.0f} | {cost:.2f} |")
        bench.close()


def fastest_costs(tasks: list[str], repeats: int, batch: int) -> None:
    """The Gymnasium env (N=1) and the TorchRL env at N=``batch`` on one thread, by fastest steps."""
    import torchrl_demoaug

    print(f"library: {Path(torchrl_demoaug.__file__).parents[1]}; each step's fastest of {repeats} repeats\n")
    print(
        f"| task | Gymnasium N=1: env us | physics us | cost | N={batch}, one thread: env us per world "
        "| physics us | cost |\n|---|---|---|---|---|---|---|"
    )
    for task in tasks:
        single, batched = GymEpisodeBench(task), EpisodeBench(task, batch, 1)
        (e1, p1), (en, pn) = fastest_step_cost(single, repeats), fastest_step_cost(batched, repeats)
        print(f"| {task} | {e1:.0f} | {p1:.0f} | {e1 / p1:.2f} | {en:.0f} | {pn:.0f} | {en / pn:.2f} |")
        single.close()
        batched.close()


def backends_table(tasks: list[str], worlds: list[int], backends: list[str], repeats: int, device: str) -> None:
    """Env and bare-physics rates per backend at each N, the backends interleaved in every repeat."""
    cores = os.cpu_count() or 1
    print(f"machine: {cores} cores; warp device: {device}; medians of {repeats} interleaved repeats\n")
    print("| task | N | backend | env steps/s | physics steps/s (substeps x worlds) | env/physics cost |")
    print("|---|---|---|---|---|---|")
    for task in tasks:
        for n in worlds:
            benches = {b: EpisodeBench(task, n, cores, b, device if b == "warp" else "cpu") for b in backends}
            runs = {b: ([], []) for b in backends}
            for _ in range(repeats):
                for backend, bench in benches.items():
                    runs[backend][0].append(bench.env_rate())
                    runs[backend][1].append(bench.physics_rate())
            for backend, (env, physics) in runs.items():
                substeps = benches[backend].sim.worlds.n_substeps
                cost = statistics.median(p / e for p, e in zip(physics, env))
                print(f"| {task} | {n:,} | {backend} | {statistics.median(env):,.0f} "
                      f"| {statistics.median(physics) * substeps:,.0f} | {cost:.2f} |", flush=True)
            for bench in benches.values():
                bench.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=["push", "pick_and_place", "stack"])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument(
        "--gym-only",
        action="store_true",
        help="only the Gymnasium env against its physics (e.g. to compare two checkouts: PYTHONPATH=<checkout>)",
    )
    parser.add_argument(
        "--fastest-steps",
        action="store_true",
        help="only the env costs from each step's fastest repeat, at N=1 (Gymnasium) and N=--batch on one thread; "
        "steady on a shared machine (e.g. to compare two checkouts: PYTHONPATH=<checkout>)",
    )
    parser.add_argument("--backends", nargs="+", choices=["mujoco", "warp"],
                        help="compare physics backends (env and physics steps/s at each --worlds)")
    parser.add_argument("--worlds", nargs="+", type=int, default=[64, 256, 1024],
                        help="with --backends: the numbers of worlds")
    parser.add_argument("--device", default="cpu", help="with --backends: the Warp device (cpu, cuda)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    if args.backends:
        backends_table(args.tasks, args.worlds, args.backends, args.repeats, args.device)
        return
    cores = os.cpu_count() or 1
    if args.gym_only:
        gym_only(args.tasks, args.repeats)
        return
    if args.fastest_steps:
        fastest_costs(args.tasks, args.repeats, args.batch)
        return

    print(f"machine: {cores} cores; medians of {args.repeats} interleaved repeats\n")
    print(
        f"| task | Gymnasium N=1 | physics | Gymnasium/physics cost | env N=1 | physics N=1 | env/physics cost N=1 "
        f"| env N={args.batch} ({cores} threads) "
        f"| physics N={args.batch} | env/physics cost N={args.batch} | panda-gym | N=1 vs panda-gym "
        f"| N={args.batch} vs panda-gym |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for task in args.tasks:
        gym_single, single = GymEpisodeBench(task), EpisodeBench(task, 1, 1)
        batched = EpisodeBench(task, args.batch, cores)
        runs: dict[str, list[float]] = {k: [] for k in ("gym1", "gphys1", "env1", "phys1", "envN", "physN", "pg")}
        for _ in range(args.repeats):
            runs["gym1"].append(gym_single.env_rate())
            runs["gphys1"].append(gym_single.physics_rate())
            runs["env1"].append(single.env_rate())
            runs["phys1"].append(single.physics_rate())
            runs["envN"].append(batched.env_rate())
            runs["physN"].append(batched.physics_rate())
            rate = panda_gym_rate(task, 2 * single.steps)
            if rate is not None:
                runs["pg"].append(rate)
        med = {k: statistics.median(v) if v else None for k, v in runs.items()}
        cost_gym = statistics.median(p / e for p, e in zip(runs["gphys1"], runs["gym1"]))
        cost1 = statistics.median(p / e for p, e in zip(runs["phys1"], runs["env1"]))
        costN = statistics.median(p / e for p, e in zip(runs["physN"], runs["envN"]))
        pg = med["pg"]
        pg_cols = f"{pg:,.0f} | {med['env1'] / pg:.1f}x | {med['envN'] / pg:.1f}x" if pg else "not installed | - | -"
        print(
            f"| {task} | {med['gym1']:,.0f} | {med['gphys1']:,.0f} | {cost_gym:.2f} "
            f"| {med['env1']:,.0f} | {med['phys1']:,.0f} | {cost1:.2f} | {med['envN']:,.0f} "
            f"| {med['physN']:,.0f} | {costN:.2f} | {pg_cols} |"
        )
        for bench in (gym_single, single, batched):
            bench.close()
    print("\nsteps/s throughout; 'cost' = env time per step / bare physics time per step on the same trajectory.")


if __name__ == "__main__":
    main()
