"""MuJoCo Warp against C MuJoCo on the same MJCF, starts and actions (docs/ENVIRONMENTS.md, "Physics backends").

Per task, over ``--worlds`` worlds from seed ``--seed``'s starts:
- the scripted oracle's success at the end of an episode, closed loop on each backend;
- each world's largest qpos deviation over 50 control steps (m and rad) when Warp replays the C
  oracle's actions, and under uniform random actions: median, 90th percentile and largest world;
for pick_and_place the steps a grasp holds through 100 steps of random shaking of the closed
hand (amplitudes 0.5 and 1), after the oracle picked the block up; and for push the height of the
block, placed touching the table, over its first control steps of zero action (world 0).

    python benchmarks/compare_backends.py
"""

from __future__ import annotations

import argparse

import numpy as np

from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.oracles import LOST_GRASP_DISTANCE, ScriptedPolicy
from torchrl_demoaug.tasks import make_task

STEPS = 50
BACKENDS = ("mujoco", "warp")


def play(sim: TaskSimulation, seed: int, steps: int, actions=None):
    """One episode from the seed's starts under the oracle (``actions`` None) or ``actions``:
    qpos ``[steps, N, nq]``, the actions taken, the final success ``[N]``."""
    sim.seed(seed)
    obs = sim.reset()
    policy = ScriptedPolicy(sim)
    policy.reset()
    qpos, taken = [], []
    for k in range(steps):
        action = policy.act(obs) if actions is None else actions[k]
        obs = sim.step(action).obs
        qpos.append(sim.worlds.qpos.copy())
        taken.append(action)
    return np.array(qpos), taken, obs.is_success


def spread(worst: np.ndarray) -> str:
    return f"{np.median(worst):.1e} / {np.quantile(worst, 0.9):.1e} / {worst.max():.1e}"


def hold_steps(sim: TaskSimulation, seed: int, shaking: list[np.ndarray]) -> np.ndarray:
    play(sim, seed, sim.task.max_episode_steps)
    held = np.full(sim.num_worlds, len(shaking))
    for k, action in enumerate(shaking):
        sim.step(action)
        lost = np.linalg.norm(sim.object_positions()[:, 0] - sim.worlds.site_pos, axis=1) > LOST_GRASP_DISTANCE
        held[lost & (held == len(shaking))] = k
    return held


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--tasks", nargs="+", default=["reach", "push", "pick_and_place", "stack"])
    parser.add_argument("--worlds", type=int, default=64)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    n = args.worlds
    print(f"{n} worlds, seed {args.seed}; qpos deviation: median / 90% / largest world, over {STEPS} steps\n")
    print("| task | oracle success C | oracle success Warp | oracle actions: qpos deviation | random actions: qpos deviation |")
    print("|---|---|---|---|---|")
    for task in args.tasks:
        sims = {b: TaskSimulation(make_task(task), num_worlds=n, seed=args.seed, backend=b) for b in BACKENDS}
        episode = sims["mujoco"].task.max_episode_steps
        success = {b: play(sim, args.seed, episode)[2].mean() for b, sim in sims.items()}
        c_qpos, oracle_actions, _ = play(sims["mujoco"], args.seed, STEPS)
        w_qpos = play(sims["warp"], args.seed, STEPS, oracle_actions)[0]
        oracle = np.abs(c_qpos - w_qpos).max(axis=2).max(axis=0)
        rng = np.random.default_rng(1)
        random_actions = [rng.uniform(-1, 1, (n, 4)) for _ in range(STEPS)]
        c_qpos, w_qpos = (play(sims[b], args.seed, STEPS, random_actions)[0] for b in BACKENDS)
        random = np.abs(c_qpos - w_qpos).max(axis=2).max(axis=0)
        print(f"| {task} | {success['mujoco']:.3f} | {success['warp']:.3f} | {spread(oracle)} | {spread(random)} |",
              flush=True)
        if task == "pick_and_place":
            grasp_rows = []
            for amplitude in (0.5, 1.0):
                rng = np.random.default_rng(2)
                shaking = [np.concatenate([amplitude * rng.uniform(-1, 1, (n, 3)), -np.ones((n, 1))], axis=1)
                           for _ in range(100)]
                held = {b: hold_steps(sim, args.seed, shaking) for b, sim in sims.items()}
                grasp_rows.append((amplitude, held))
        if task == "push":
            settling = {b: [] for b in BACKENDS}
            for backend, sim in sims.items():
                sim.seed(args.seed)
                sim.reset()
                for _ in range(8):
                    sim.step(np.zeros((n, 4)))
                    settling[backend].append(sim.object_positions()[0, 0, 2])
        for sim in sims.values():
            sim.close()
    if "push" in args.tasks:
        print("\n| push, block height (m) after control step | " + " | ".join(str(k + 1) for k in range(8)) + " |")
        print("|---|" + "---|" * 8)
        for backend, heights in settling.items():
            print(f"| {backend} | " + " | ".join(f"{z:.7f}" for z in heights) + " |")
    if "pick_and_place" in args.tasks:
        print("\n| shaking amplitude | steps held, mean: C | Warp | held all 100 steps: C | Warp |")
        print("|---|---|---|---|---|")
        for amplitude, held in grasp_rows:
            c, w = held["mujoco"], held["warp"]
            print(f"| {amplitude} | {c.mean():.1f} | {w.mean():.1f} | {(c == 100).mean():.3f} | {(w == 100).mean():.3f} |")


if __name__ == "__main__":
    main()
