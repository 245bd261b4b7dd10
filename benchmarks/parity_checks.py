"""Cheap checks of what could make this project learn slower than the paper's code (no training).

    python benchmarks/parity_checks.py --episodes 256

1. The scripted oracle under the agent's exploration noise (Gaussian 0.2 on
   the action, 30% of actions uniformly random), at panda-gym's gripper
   scale (1: 0.2 m of width target per unit action) and the paper code's
   (0.3: 0.06 m): how often exploration still lands a grasp.
2. The demonstration augmentation at both noise processes and both gripper
   scales: success share, and the spread of the noise that reaches the actions.
3. How far the end effector moves in one step at full action (panda-gym's
   target is 5 cm away), also with the arm's torque limits or servo
   stiffness scaled up (which of the two bounds a step).
4. How many drawn starts are already solved (the paper code redraws them).
"""

from __future__ import annotations

import argparse

import numpy as np

from torchrl_demoaug.demos.augment import augmenter_for
from torchrl_demoaug.demos.noise import NoiseRanges, OUNoise
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs.core import TaskSimulation
from torchrl_demoaug.oracles import ScriptedPolicy
from torchrl_demoaug.tasks import make_task


def oracle_under_exploration(task: str, scale: float, episodes: int, seed: int, sigma=0.2, random_share=0.3) -> float:
    sim = TaskSimulation(make_task(task), num_worlds=episodes, seed=seed, gripper_action_scale=scale)
    rng = np.random.default_rng(seed)
    policy = ScriptedPolicy(sim)
    obs = sim.reset()
    policy.reset()
    for _ in range(sim.task.max_episode_steps):
        action = np.clip(policy.act(obs) + sigma * rng.standard_normal((episodes, 4)), -1, 1)
        random = rng.uniform(-1, 1, (episodes, 4))
        action = np.where(rng.random((episodes, 1)) < random_share, random, action)
        obs = sim.step(action).obs
    sim.close()
    return float(obs.is_success.mean())


def augmentation(demo_name: str, scale: float, process: str, episodes: int, seed: int) -> tuple[float, float]:
    demo = load_shipped(demo_name)
    with augmenter_for(demo, num_worlds=64, seed=seed, gripper_action_scale=scale,
                       noise=NoiseRanges(process=process)) as augmenter:
        share = augmenter.attempt(episodes)
    noise = OUNoise(4096, 4, NoiseRanges(process=process), np.random.default_rng(seed))
    spread = np.std([noise.sample() for _ in range(50)], axis=(0, 2)).mean()
    return share, float(spread)


def ee_step_at_full_action(steps: int = 5, torque_scale: float = 1.0, gain_scale: float = 1.0) -> dict[str, list[float]]:
    """Per direction, how far the end effector moves in each of ``steps`` steps at full action from the
    start pose; with the arm servos' torque limits and stiffness scaled, to see which one bounds a step."""
    moved = {}
    for axis, name in enumerate("xyz"):
        for sign in (1.0, -1.0):
            sim = TaskSimulation(make_task("pick_and_place"), num_worlds=1, seed=0)
            arm, model = sim.robot.arm_actuators, sim.model  # every world steps this one model
            model.actuator_forcerange[arm] *= torque_scale
            model.actuator_gainprm[arm, 0] *= gain_scale
            model.actuator_biasprm[arm, 1] *= gain_scale
            sim.reset()
            action = np.zeros((1, 4))
            action[0, axis] = sign
            distances = []
            for _ in range(steps):
                before = sim.worlds.site_pos[0].copy()
                sim.step(action)
                distances.append(float(np.linalg.norm(sim.worlds.site_pos[0] - before)))
            sim.close()
            moved[f"{'+' if sign > 0 else '-'}{name}"] = distances
    return moved


def solved_start_share(task: str, draws: int, seed: int) -> float:
    spec, rng = make_task(task), np.random.default_rng(seed)
    solved = [spec.is_success(*(x.reshape(-1) for x in spec.sample(rng))) for _ in range(draws)]
    return float(np.mean(solved))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--episodes", type=int, default=256)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    print("1. oracle success under exploration noise (0.2 Gaussian + 30% random actions)")
    for task in ("pick_and_place", "push", "stack"):
        for scale in (1.0, 0.3):
            rate = oracle_under_exploration(task, scale, args.episodes, args.seed)
            print(f"   {task:15s} gripper scale {scale}: {rate:.3f}")
    print("2. augmentation success share | mean per-step noise std")
    for demo in ("pick_and_place", "push_drag", "stack"):
        for scale in (1.0, 0.3):
            for process in ("euler", "authors"):
                share, spread = augmentation(demo, scale, process, args.episodes, args.seed)
                print(f"   {demo:15s} gripper scale {scale} noise {process:7s}: share {share:.3f} | noise std {spread:.3f}")
    print("3. end effector moved per step at full action along each axis (panda-gym's target: 5 cm), cm")
    for torque_scale, gain_scale in ((1, 1), (2, 1), (3, 1), (100, 1), (1, 2)):
        print(f"   arm torque limits x{torque_scale}, servo stiffness x{gain_scale}:")
        for direction, moved in ee_step_at_full_action(torque_scale=torque_scale, gain_scale=gain_scale).items():
            print(f"     {direction}: {', '.join(f'{m * 100:.1f}' for m in moved)}")
    print("4. share of drawn starts already solved")
    for task in ("push", "pick_and_place", "stack"):
        print(f"   {task:15s} {solved_start_share(task, 20_000, args.seed):.3f}")


if __name__ == "__main__":
    main()
