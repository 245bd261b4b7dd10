"""Contact physics against panda-gym's PyBullet: friction per contact pair, and what each setting does to the augmentation.

    python benchmarks/bench_contact.py --friction                       # the per-pair friction table (+ PyBullet's if installed)
    python benchmarks/bench_contact.py --attempts 128                   # shares per candidate, training settings
    python benchmarks/bench_contact.py --attempts 128 --variants before after --demos push_pickup push_drag pick_and_place stack
    python benchmarks/bench_contact.py --oracle 200 --variants before after   # scripted-oracle success per variant
    python benchmarks/bench_contact.py --variants before after --pybullet panda-gym "panda-gym, MuJoCo before"
    python benchmarks/bench_contact.py --variants after --substeps 20 16 12 10 8 --attempts 512 --oracle 200 \
        --demos push_drag push_pickup pick_and_place stack   # the timestep table

--pybullet runs the same follower in panda-gym's own PyBullet tasks (pip install -e .[bench]),
fingers free as in the paper; "panda-gym, MuJoCo before" sets PyBullet's table and finger
frictions so that its products are what MuJoCo used before the change.

Each variant sets every contact parameter it names explicitly on top of the
MJCF in mjcf/ (so the table means the same whatever the checked-out MJCF
says): the sliding / torsional friction of the table, the cubes and the
finger pads, the pads' contact stiffness (solref), the cubes' condim, the
friction cone and impratio. MuJoCo
combines two geoms' frictions by taking the larger (equal priorities);
PyBullet multiplies the two bodies' lateral frictions (btManifoldResult's
combined friction), which the --friction table measures on both engines:
the force at which a horizontal push (at the cube's centre) starts sliding
a 1 kg cube on the table.

--substeps crosses every variant with physics timesteps: the 40 ms control
step in that many substeps (the MJCF's 2 ms: 20), so a coarser timestep is
cheaper per env step. The oracle table then also gives the oracle rollouts'
env steps/s on one thread, the median of --repeats interleaved rollouts, and
its ratio to the first row.

Shares: the augmentation (the shipped recordings, P-controller + noise) as
benchmarks/parity_checks.py measures it, at the training settings by default
(gripper action scale 0.3, the authors' noise process; conf/augment_demo.yaml),
64 worlds, seed 0, one physics thread. +- is the binomial standard error
sqrt(p (1 - p) / n); "tipped": the share of attempts in which the first
block tilted more than 20 degrees from flat at some step.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import statistics
import time
from collections.abc import Iterator

import mujoco
import numpy as np

from torchrl_demoaug.demos.augment import augmenter_for
from torchrl_demoaug.demos.noise import NoiseRanges
from torchrl_demoaug.demos.oculus import load_shipped
from torchrl_demoaug.envs.core import CONTROL_PERIOD, TaskSimulation
from torchrl_demoaug.envs.layout import ROBOT_OBS_DIM
from torchrl_demoaug.oracles import ScriptedPolicy
from torchrl_demoaug.sim import mjcf
from torchrl_demoaug.tasks import make_task

# The MJCF before the contact change (commit 7dc5021): MuJoCo's max rule on panda-gym's per-body values.
BEFORE = {
    "table_friction": (0.5, 0.005, 0.0001),
    "cube_friction": (0.5, 0.005, 0.0001),
    "pad_friction": (1.0, 0.01, 0.0001),
    "pad_solref": (0.01, 1.0),
    "cube_condim": 4,
    "cone": "elliptic",
    "impratio": 10.0,
}
# PyBullet's combined values for panda-gym 3.0.7 (lateral: product of the two bodies' frictions;
# spinning: spin_a * lateral_b + spin_b * lateral_a): cube-table 0.5 x 0.5, finger-cube 1.0 x 0.5,
# finger spinning 0.001 x 0.5; the table's and the cubes' spinning friction is PyBullet's default 0.
PYBULLET_PAIRS = {"cube-table": (0.25, 0.0), "finger-cube": (0.5, 0.0005), "cube-cube": (0.25, 0.0)}


def _variant(**changes) -> dict:
    return {**BEFORE, **changes}


VARIANTS = {
    "before": BEFORE,
    "table+cube 0.25": _variant(table_friction=(0.25, 0.005, 0.0001), cube_friction=(0.25, 0.005, 0.0001)),
    "table+cube 0.35": _variant(table_friction=(0.35, 0.005, 0.0001), cube_friction=(0.35, 0.005, 0.0001)),
    "pads 0.5": _variant(pad_friction=(0.5, 0.01, 0.0001)),
    "table+cube 0.25, pads 0.75": _variant(
        table_friction=(0.25, 0.005, 0.0001), cube_friction=(0.25, 0.005, 0.0001), pad_friction=(0.75, 0.01, 0.0001)
    ),
    "pybullet sliding (0.25/0.25/0.5)": _variant(
        table_friction=(0.25, 0.005, 0.0001), cube_friction=(0.25, 0.005, 0.0001), pad_friction=(0.5, 0.01, 0.0001)
    ),
    "torsional as pybullet": _variant(
        table_friction=(0.5, 0.0, 0.0), cube_friction=(0.5, 0.0, 0.0), pad_friction=(1.0, 0.0005, 0.0)
    ),
    "cube condim 3": _variant(cube_condim=3),
    "pyramidal cone": _variant(cone="pyramidal", impratio=1.0),
    "elliptic, impratio 1": _variant(impratio=1.0),
    "pad solref 0.004": _variant(pad_solref=(0.004, 1.0)),
    "table+cube 0.25, pad solref 0.004": _variant(
        table_friction=(0.25, 0.005, 0.0001), cube_friction=(0.25, 0.005, 0.0001), pad_solref=(0.004, 1.0)
    ),
    "pybullet sliding, pad solref 0.004": _variant(
        table_friction=(0.25, 0.005, 0.0001),
        cube_friction=(0.25, 0.005, 0.0001),
        pad_friction=(0.5, 0.01, 0.0001),
        pad_solref=(0.004, 1.0),
    ),
    "after": None,  # the MJCF as checked out (filled in below)
}


def _set(spec: mujoco.MjSpec, file_name: str, v: dict) -> None:
    if file_name == "scene.xml":
        spec.geom("table").friction = v["table_friction"]
        spec.option.cone = getattr(mujoco.mjtCone, f"mjCONE_{v['cone'].upper()}")
        spec.option.impratio = v["impratio"]
    elif file_name == "panda.xml":
        for pad in ("left_pad", "right_pad"):
            spec.geom(pad).friction = v["pad_friction"]
            spec.geom(pad).solref = v["pad_solref"]
    elif file_name == "cube.xml":
        spec.geom("geom").friction = v["cube_friction"]
        spec.geom("geom").condim = v["cube_condim"]


@contextlib.contextmanager
def contact_variant(v: dict | None, substeps: int | None = None) -> Iterator[None]:
    """Models built inside compose their MJCF files with the variant's contact parameters (None: as is),
    and with the timestep that makes ``substeps`` physics steps per control step (None: the MJCF's)."""
    original = mjcf._load

    def load(file_name: str) -> mujoco.MjSpec:
        spec = original(file_name)
        if v is not None:
            _set(spec, file_name, v)
        if substeps is not None and file_name == "scene.xml":
            spec.option.timestep = CONTROL_PERIOD / substeps
        return spec

    mjcf._load = load
    try:
        yield
    finally:
        mjcf._load = original


def describe_model(model: mujoco.MjModel) -> dict:
    g = lambda name: model.geom(name)
    cone = "elliptic" if model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC else "pyramidal"
    return {
        "table_friction": tuple(g("table").friction),
        "cube_friction": tuple(g("object0/geom").friction),
        "pad_friction": tuple(g("panda/left_pad").friction),
        "cube_condim": int(g("object0/geom").condim[0]),
        "cone": cone,
        "impratio": float(model.opt.impratio),
    }


def _stderr(p: float, n: int) -> float:
    return math.sqrt(max(p * (1 - p), 0.0) / n)


TIPPED_DEGREES = 20.0  # a cube tilted this far from flat at any step has tipped (a flat cube's tilt is 0)


def share(demo_name: str, attempts: int, scale: float, process: str, seed: int) -> tuple[float, float]:
    """(success share, share of attempts in which the first block tipped past TIPPED_DEGREES)."""
    demo = load_shipped(demo_name)
    tipped = []

    def tilts(episodes, _success) -> None:
        euler = episodes["observation"][..., ROBOT_OBS_DIM + 3 : ROBOT_OBS_DIM + 5].double().numpy()
        tilt = np.degrees(np.arccos(np.clip(np.cos(euler[..., 0]) * np.cos(euler[..., 1]), -1, 1)))
        tipped.append(tilt.max(axis=1) > TIPPED_DEGREES)

    with augmenter_for(demo, num_worlds=64, seed=seed, gripper_action_scale=scale,
                       noise=NoiseRanges(process=process), num_threads=1) as augmenter:
        success_share = augmenter.attempt(attempts, tilts)
    return success_share, float(np.concatenate(tipped).mean())


def oracle(task: str, episodes: int, seed: int) -> tuple[float, float]:
    """(success rate, env steps/s of the rollout on one thread, policy included)."""
    sim = TaskSimulation(make_task(task), num_worlds=episodes, seed=seed, num_threads=1)
    policy = ScriptedPolicy(sim)
    obs = sim.reset()
    policy.reset()
    start = time.perf_counter()
    for _ in range(sim.task.max_episode_steps):
        obs = sim.step(policy.act(obs)).obs
    steps_per_s = episodes * sim.task.max_episode_steps / (time.perf_counter() - start)
    sim.close()
    return float(np.mean(obs.is_success)), steps_per_s


# -- the per-pair friction, measured ------------------------------------------------------
def mujoco_sliding_force(v: dict | None, mass: float = 1.0) -> float:
    """Smallest horizontal force (0.05 N grid) at the centre of a resting cube that slides it on the table."""
    with contact_variant(v):
        model = mjcf.build_model((mjcf.ObjectSpec("object0", mass, (1, 0, 0, 1)),), ())
    data = mujoco.MjData(model)
    body, adr = model.body("object0/cube").id, model.joint("object0/joint").qposadr[0]
    for force in np.arange(0.5, 8.0, 0.05):
        mujoco.mj_resetData(model, data)
        data.qpos[adr : adr + 3] = (0.0, 0.0, 0.02)
        mujoco.mj_step(model, data, 100)
        x0 = data.qpos[adr]
        data.xfrc_applied[body, 0] = force
        mujoco.mj_step(model, data, 250)
        if data.qpos[adr] - x0 > 1e-3:
            return float(force)
    return float("nan")


@contextlib.contextmanager
def panda_gym_push() -> Iterator:
    """panda-gym's push env, reset with seed 0 (None without the ``bench`` extra); closed afterwards."""
    try:
        import gymnasium as gym
        import panda_gym  # noqa: F401
    except ImportError:
        yield None
        return
    env = gym.make("PandaPush-v3")
    env.reset(seed=0)
    try:
        yield env
    finally:
        env.close()


def pybullet_sliding_force() -> float | None:
    with panda_gym_push() as env:
        if env is None:
            return None
        import pybullet

        sim = env.unwrapped.sim
        client, body = sim.physics_client, sim._bodies_idx["object"]
        for force in np.arange(0.5, 8.0, 0.05):
            client.resetBasePositionAndOrientation(body, [0, 0, 0.02], [0, 0, 0, 1])
            client.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
            for _ in range(100):
                client.stepSimulation()
            x0 = client.getBasePositionAndOrientation(body)[0][0]
            for _ in range(250):
                client.applyExternalForce(body, -1, [force, 0, 0], [0, 0, 0.02], pybullet.WORLD_FRAME)
                client.stepSimulation()
            if client.getBasePositionAndOrientation(body)[0][0] - x0 > 1e-3:
                return float(force)
    return float("nan")


def pybullet_values() -> dict | None:
    with panda_gym_push() as env:
        if env is None:
            return None
        sim = env.unwrapped.sim
        client = sim.physics_client
        info = lambda body, link: client.getDynamicsInfo(sim._bodies_idx[body], link)
        finger = env.unwrapped.robot.fingers_indices[0]
        values = {
            "table": info("table", -1),
            "cube": info("object", -1),
            "finger": info("panda", int(finger)),
        }
    # getDynamicsInfo: mass, lateral friction, inertia, ..., restitution, rolling, spinning, contact damping, stiffness
    return {
        k: {"mass": d[0], "lateral": d[1], "rolling": d[6], "spinning": d[7], "damping": d[8], "stiffness": d[9]}
        for k, d in values.items()
    }


def friction_table(variants: list[str]) -> None:
    g = 9.81
    pb = pybullet_values()
    if pb is not None:
        print("PyBullet (panda-gym 3.0.7) per-body values, getDynamicsInfo:")
        for k, d in pb.items():
            print(f"- {k}: " + ", ".join(f"{n} {x}" for n, x in d.items()))
        print()
    print(
        "| engine / variant | cube-table sliding (measured: F / m g) | finger-cube sliding | cube-table torsional | finger-cube torsional |"
    )
    print("|---|---|---|---|---|")
    force = pybullet_sliding_force()
    if force is not None:
        ft, fc = PYBULLET_PAIRS["cube-table"], PYBULLET_PAIRS["finger-cube"]
        print(f"| PyBullet (product rule) | {force / g:.3f} | {fc[0]} | {ft[1]} | {fc[1]} |")
    for name in variants:
        v = VARIANTS[name]
        with contact_variant(v):
            model = mjcf.build_model((mjcf.ObjectSpec("object0", 1.0, (1, 0, 0, 1)),), ())
        d = describe_model(model)
        force = mujoco_sliding_force(v)
        ft = (max(d["table_friction"][0], d["cube_friction"][0]), max(d["table_friction"][1], d["cube_friction"][1]))
        fc = (max(d["pad_friction"][0], d["cube_friction"][0]), max(d["pad_friction"][1], d["cube_friction"][1]))
        print(f"| MuJoCo, {name} | {force / g:.3f} | {fc[0]:g} | {ft[1]:g} | {fc[1]:g} |")
    print()


# -- the same follower in panda-gym (PyBullet) ------------------------------------------------
# panda-gym body names of each task's blocks and goal markers, in the project's object order.
PANDA_GYM_BODIES = {
    "push": (("object",), ("target",)),
    "pick_and_place": (("object",), ("target",)),
    "stack": (("object1", "object2"), ("target1", "target2")),
}
# PyBullet variants: lateral frictions set on panda-gym's bodies (None: panda-gym's own). "MuJoCo before"
# makes PyBullet's products what MuJoCo's max rule gave before the change: table 1.0 x cube 0.5 = 0.5,
# fingers 2.0 x cube 0.5 = 1.0.
PYBULLET_VARIANTS = {
    "panda-gym": None,
    "panda-gym, MuJoCo before": {"table": 1.0, "fingers": 2.0},
}


def make_panda_gym(task: str):
    from panda_gym.envs.core import RobotTaskEnv
    from panda_gym.envs.robots.panda import Panda
    from panda_gym.envs.tasks.pick_and_place import PickAndPlace
    from panda_gym.envs.tasks.push import Push
    from panda_gym.envs.tasks.stack import Stack
    from panda_gym.pybullet import PyBullet

    sim = PyBullet(render_mode="rgb_array")
    # The paper unblocks push's fingers; panda-gym's PandaPush blocks them.
    robot = Panda(sim, block_gripper=False, base_position=np.array([-0.6, 0.0, 0.0]), control_type="ee")
    task_cls = {"push": Push, "pick_and_place": PickAndPlace, "stack": Stack}[task]
    return RobotTaskEnv(robot, task_cls(sim, reward_type="sparse"))


def pybullet_share(demo_name: str, attempts: int, scale: float, process: str, seed: int, frictions: dict | None):
    """The augmentation's follower (same gains, delay, noise) driving panda-gym's own env, one episode at a
    time; starts and goals drawn by the project's task and written into panda-gym's scene; fixed-length
    episodes; success by the project's rule on the last step. Returns (share, tipped share)."""
    from torchrl_demoaug.demos.augment import DemoFollower

    demo = load_shipped(demo_name)
    spec = make_task(demo.task)
    env = make_panda_gym(demo.task)
    env.reset(seed=seed)
    sim, robot = env.sim, env.robot
    if frictions is not None:
        sim.set_lateral_friction("table", -1, frictions["table"])
        for finger in robot.fingers_indices:
            sim.set_lateral_friction("panda", int(finger), frictions["fingers"])
    blocks, markers = PANDA_GYM_BODIES[demo.task]
    rng = np.random.default_rng(seed)
    follower = DemoFollower(demo, 1, spec.max_episode_steps, NoiseRanges(process=process), np.random.default_rng(seed))
    identity = np.array([0.0, 0.0, 0.0, 1.0])
    wins, tipped = [], []
    for _ in range(attempts):
        env.reset()
        starts, goals = spec.draw_episode(rng)
        for body, start in zip(blocks, starts):
            sim.set_base_pose(body, start, identity)
        for body, goal in zip(markers, goals):
            sim.set_base_pose(body, goal, identity)
        env.task.goal = goals.reshape(-1).copy()
        obs = env._get_obs()
        follower.reset(None, starts[None], goals[None])
        max_tilt = 0.0
        for t in range(spec.max_episode_steps):
            action = follower.act(obs["observation"][None].astype(np.float64), np.array([t]))[0]
            obs, *_ = env.step(action * np.array([1.0, 1.0, 1.0, scale]))
            roll, pitch = obs["observation"][ROBOT_OBS_DIM + 3 : ROBOT_OBS_DIM + 5].astype(np.float64)
            max_tilt = max(max_tilt, float(np.degrees(np.arccos(np.clip(np.cos(roll) * np.cos(pitch), -1, 1)))))
        wins.append(bool(spec.is_success(obs["achieved_goal"].astype(np.float64), goals.reshape(-1))))
        tipped.append(max_tilt > TIPPED_DEGREES)
    env.close()
    return float(np.mean(wins)), float(np.mean(tipped))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--demos", nargs="+", default=["push_drag"])
    parser.add_argument("--attempts", type=int, default=128)
    parser.add_argument("--scale", type=float, default=0.3, help="gripper action scale (training: 0.3)")
    parser.add_argument("--process", default="authors", help="noise process (training: authors)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--friction", action="store_true", help="only the per-pair friction table")
    parser.add_argument(
        "--pybullet",
        nargs="*",
        default=[],
        choices=list(PYBULLET_VARIANTS),
        help="also run the follower in panda-gym (the bench extra) in these variants",
    )
    parser.add_argument(
        "--oracle", type=int, default=0, help="also the scripted oracle's success over this many episodes (seed 11)"
    )
    parser.add_argument(
        "--substeps",
        type=int,
        nargs="+",
        default=None,
        help="physics substeps per 40 ms control step to cross the variants with (the MJCF's 2 ms: 20)",
    )
    parser.add_argument("--repeats", type=int, default=3, help="interleaved oracle rollouts per row (for steps/s)")
    args = parser.parse_args()

    if args.friction:
        friction_table(args.variants)
        return
    rows = [(name, n) for name in args.variants for n in (args.substeps or [None])]

    def label(name: str, substeps: int | None) -> str:
        return name if substeps is None else f"{name}, {1000 * CONTROL_PERIOD / substeps:.3g} ms x {substeps}"

    if args.attempts > 0:
        print(
            f"augmentation success share, {args.attempts} attempts per cell, gripper scale {args.scale}, "
            f"noise {args.process}, seed {args.seed} (+- standard error)\n"
        )
        print("| variant | " + " | ".join(args.demos) + " |")
        print("|---|" + "---|" * len(args.demos))
        for name, substeps in rows:
            cells = []
            for demo in args.demos:
                with contact_variant(VARIANTS[name], substeps):
                    p, tipped = share(demo, args.attempts, args.scale, args.process, args.seed)
                cells.append(f"{p:.3f} +- {_stderr(p, args.attempts):.3f} (tipped {tipped:.2f})")
            print(f"| {label(name, substeps)} | " + " | ".join(cells) + " |", flush=True)
        for name in args.pybullet:
            frictions, cells = PYBULLET_VARIANTS[name], []
            for demo in args.demos:
                p, tipped = pybullet_share(demo, args.attempts, args.scale, args.process, args.seed, frictions)
                cells.append(f"{p:.3f} +- {_stderr(p, args.attempts):.3f} (tipped {tipped:.2f})")
            print(f"| {name} | " + " | ".join(cells) + " |", flush=True)
        print()
    if args.oracle:
        tasks = ("push", "pick_and_place", "stack")
        # Repeats go round every row before the next, so a change in the machine's load hits all rows alike.
        rates, speeds = {}, {row: {t: [] for t in tasks} for row in rows}
        for _ in range(args.repeats):
            for name, substeps in rows:
                with contact_variant(VARIANTS[name], substeps):
                    results = {t: oracle(t, args.oracle, 11) for t in tasks}
                rates[name, substeps] = [results[t][0] for t in tasks]  # the same every repeat: seeded
                for t in tasks:
                    speeds[name, substeps][t].append(results[t][1])
        print(
            f"scripted oracle success, {args.oracle} episodes, seed 11; env steps/s on one thread "
            f"(median of {args.repeats} interleaved rollouts) and its ratio to the first row\n"
        )
        print("| variant | " + " | ".join(tasks) + " |")
        print("|---|" + "---|" * len(tasks))
        first = {t: statistics.median(speeds[rows[0]][t]) for t in tasks}
        for row in rows:
            cells = []
            for t, r in zip(tasks, rates[row], strict=True):
                speed = statistics.median(speeds[row][t])
                cells.append(f"{r:.3f} ({speed:,.0f} steps/s, {speed / first[t]:.2f}x)")
            print(f"| {label(*row)} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
