"""How far does the arm move for the same action here and in panda-gym? Step by step, side by side.

    python benchmarks/compare_arm_response.py            # needs the transfer extra (panda-gym, pybullet)

Both arms start in their neutral pose (the same end-effector position) and take the same action
sequence: three steps at full speed along x, two down, one zero action, three up, then the
gripper opened and closed. Prints one markdown row per step: the end-effector displacement
(cm) in this project's MuJoCo task and in panda-gym's, and the fingers' width (cm) in each.
The numbers behind the ranges of the ``transfer`` randomisation (sim/randomization.py).
"""

from __future__ import annotations

import argparse

import numpy as np

SEQUENCE = (
    [("+x", [1, 0, 0, 0])] * 3
    + [("-z", [0, 0, -1, 0])] * 2
    + [("zero", [0, 0, 0, 0])]
    + [("+z", [0, 0, 1, 0])] * 3
    + [("open", [0, 0, 0, 1]), ("close", [0, 0, 0, -1])]
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--task", default="pick_and_place", choices=["pick_and_place", "stack"])
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    from torchrl_demoaug.envs.core import TaskSimulation
    from torchrl_demoaug.envs.panda_gym_transfer import make_panda_gym_env
    from torchrl_demoaug.tasks import make_task

    task = make_task(args.task)
    # gripper_action_scale 1: panda-gym's own semantics on both sides.
    ours = TaskSimulation(task, num_worlds=1, seed=args.seed, num_threads=1, gripper_action_scale=1.0)
    theirs = make_panda_gym_env(task)
    mine = ours.observe().observation[0]
    other = theirs.reset(seed=args.seed)[0]["observation"]
    print(f"start: end effector {np.round(mine[:3], 3)} here, {np.round(other[:3], 3)} in panda-gym; "
          f"fingers {mine[6] * 100:.1f} cm here, {other[6] * 100:.1f} cm in panda-gym")
    print("| step | action | displacement here (cm, x y z) | in panda-gym | fingers here (cm) | in panda-gym |")
    print("|---|---|---|---|---|---|")
    for k, (name, action) in enumerate(SEQUENCE, start=1):
        action = np.asarray(action, dtype=np.float64)
        after = ours.step(action[None]).obs.observation[0]
        other_after = theirs.step(action.astype(np.float32))[0]["observation"]
        here, there = (after[:3] - mine[:3]) * 100, (other_after[:3] - other[:3]) * 100
        print(f"| {k} | {name} | {' '.join(f'{v:+.1f}' for v in here)} | {' '.join(f'{v:+.1f}' for v in there)} "
              f"| {after[6] * 100:.1f} | {other_after[6] * 100:.1f} |")
        mine, other = after, other_after
    theirs.close()
    ours.close()


if __name__ == "__main__":
    main()
