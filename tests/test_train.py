"""The training script as a user runs it: learning, resuming, refusing bad configs."""

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]


def train(tmp_path: Path, *overrides: str, check: bool = True) -> subprocess.CompletedProcess:
    env = {**os.environ, "WANDB_MODE": "offline", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    cmd = [sys.executable, str(ROOT / "scripts" / "train.py"), "logger.wandb=false", "video_every=0", *overrides]
    result = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900, check=False)
    if check and result.returncode != 0:
        raise AssertionError(f"train.py failed:\n{result.stderr[-4000:]}")
    return result


def metrics(run_dir: Path) -> list[dict]:
    with (run_dir / "metrics.csv").open() as f:
        return list(csv.DictReader(f))


def test_ddpg_her_learns_reach(tmp_path):
    run = tmp_path / "reach"
    train(tmp_path, "env=reach", "scale=ci", "epochs=3", f"hydra.run.dir={run}")
    rows = metrics(run)
    assert [r["epoch"] for r in rows] == ["0", "1", "2"]
    first_train_success = float(rows[0]["train_success"])  # mostly the untrained, exploring policy
    assert float(rows[-1]["eval_success"]) >= 0.9
    assert first_train_success < 0.5
    # The checkpoint's policy, loaded as the evaluation and hardware scripts load it, still succeeds.
    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.hardware import load_policy
    from torchrl_demoaug.learner.evaluation import evaluate

    assert evaluate(PandaEnv("reach", num_worlds=20, seed=5), load_policy(run)) >= 0.9


@pytest.mark.parametrize("backend", ["process", pytest.param("ray", marks=pytest.mark.slow)])  # ray: 40 s to start
def test_multi_worker_collection_backends(tmp_path, backend):
    if backend == "ray":
        pytest.importorskip("ray")
    run = tmp_path / backend
    train(tmp_path, "env=push", f"collector={backend}", "scale=tiny", "epochs=1", f"hydra.run.dir={run}")
    rows = metrics(run)
    assert int(rows[0]["agent_episodes"]) == 2 * 4  # 2 cycles x 4 worlds, split over 2 workers


def test_resume_continues_without_lost_or_duplicated_epochs(tmp_path):
    run = tmp_path / "pnp"
    common = ["scale=tiny", "demo.n_episodes=4", "demo.num_worlds=8"]
    uninterrupted = tmp_path / "pnp_uninterrupted"
    train(tmp_path, "+exp=pick_and_place_human", *common, "epochs=2", f"hydra.run.dir={uninterrupted}")
    train(tmp_path, "+exp=pick_and_place_human", *common, "epochs=1", f"hydra.run.dir={run}")
    state = torch.load(run / "checkpoint" / "state.pt", weights_only=False)
    assert state["epoch"] == 0
    # Starting a new run in the same directory would erase this one's record: refused, with the way to resume.
    again = train(tmp_path, "+exp=pick_and_place_human", *common, "epochs=1", f"hydra.run.dir={run}", check=False)
    assert again.returncode != 0 and f"already holds a run (metrics.csv, checkpoint); continue it with resume={run}" in again.stderr
    # A crash after logging epoch 1 but before its checkpoint: the row must not survive the resume.
    with (run / "metrics.csv").open("a") as f:
        f.write("1,0.777,,,,,,,,,,,\n")
    # stop.success was saved as null: overriding it on resume is allowed (it is a known key).
    train(tmp_path, f"resume={run}", "epochs=2", "stop.success=0.99")
    rows = metrics(run)
    assert [r["epoch"] for r in rows] == ["0", "1"]
    assert rows[1]["eval_success"] != "0.777"
    state = torch.load(run / "checkpoint" / "state.pt", weights_only=False)
    assert state["epoch"] == 1
    assert int(rows[1]["agent_episodes"]) == 2 * 2 * 4  # two epochs of 2 cycles x 4 worlds
    assert int(rows[1]["demo_episodes"]) == 4  # the demo storage came back from the checkpoint
    # ... and the resumed run is the run it would have been: same episodes, noise, updates.
    timings = {"wall_clock_s", "env_steps_per_s", "updates_per_s"}
    assert [{k: v for k, v in r.items() if k not in timings} for r in rows] == [
        {k: v for k, v in r.items() if k not in timings} for r in metrics(uninterrupted)
    ]
    expected = torch.load(uninterrupted / "checkpoint" / "state.pt", weights_only=False)["actor"]
    assert all(torch.equal(value, state["actor"][name]) for name, value in expected.items())


@pytest.mark.parametrize("randomization", ["none", "light"])
def test_a_checkpoint_continues_the_evaluation_envs_draws(randomization):
    from torchrl_demoaug.envs import PandaEnv
    from torchrl_demoaug.learner.checkpoint import TrainingState

    def training_state(env):
        return TrainingState({}, actor=torch.nn.Linear(1, 1), dims={}, config={}, random_envs={"eval": env})

    def make_env():
        return PandaEnv("push", num_worlds=2, seed=3, randomization=randomization)

    def first_step(env):  # the episode's goals, and its sensed (under "light": noisy) observation
        td = env.reset()
        return torch.cat([td["desired_goal"], td["observation"]], -1)

    running = make_env()
    for _ in range(2):  # epochs of evaluation: its streams have moved on from the seed's
        running.reset()
    state = training_state(running).capture(epoch=1)
    expected = first_step(running)
    assert not torch.equal(first_step(make_env()), expected)
    resumed = make_env()
    training_state(resumed).restore_random_streams(state)
    assert torch.equal(first_step(resumed), expected)
    with pytest.raises(ValueError, match="this simulation has 3 worlds"):
        PandaEnv("push", num_worlds=3, seed=3, randomization=randomization).load_random_state(state["env_streams"]["eval"])


@pytest.mark.parametrize(
    "overrides,message",
    [
        (["+exp=push_baseline", "demo.share=1.5"], "must be in [0, 1]"),
        (["env=push", "demo=human", "demo.name=stack"], "is a 'stack' demonstration but the task is 'push'"),
        (["+exp=no_such_experiment"], "Could not find 'exp/no_such_experiment'"),
        (["+exp=push_drag", "preplay=demo"], "demo 'push' is neither a shipped recording (push_pickup, push_drag"),
        (["env=push", "algo=td3", "algo.policy_delay=0"], "algo.policy_delay=0 must be an integer >= 1"),
        (["env=push", "algo=sac", "algo.action_l2=0.5"], "Could not override 'algo.action_l2'"),
        (["env=push", "algo=sac", "+algo.noise_sigma=0.1"], "algo=sac does not use algo.noise_sigma"),
        (["env=push", "device=banana"], "device='banana' is not a torch device"),
        (["env=push", "algo.target_update_every=0"], "algo.target_update_every=0 must be null"),
        (["+exp=push_quick", "algo.bc_half_life_env_steps=-5"], "bc_half_life_env_steps must be > 0 or null, got -5"),
        (["env=push", "buffer.normalizer_goals=raw"], "use relabelled or collected"),
        (["+exp=stack_curriculum", "preplay=none"], "preplay.curriculum is set but pre-play is off"),
        (["+exp=stack_curriculum", "collector=process"], "preplay.curriculum needs collector=direct"),
        (["+exp=stack_curriculum", "~preplay.curriculum.step"], "preplay.curriculum lacks step"),
        (["env=push", "algo.bc_pretrain_updates=5"], "clones the demo buffer, but demo.source=none has none"),
        (["+exp=push_quick_retry_2k", "algo.bc_pretrain_updates=100"], "both size the cloning: set one of them"),
        (["+exp=push_quick_retry_2k", "algo.bc_pretrain_passes=0"], "algo.bc_pretrain_passes=0 must be a number > 0"),
        (["+exp=push_quick_retry_2k", "algo.bc_pretrain_passes=null"], "stop.count_cloned=true counts the cloned actor's"),
        (["+exp=push_quick_retry_2k", "stop.consecutive=1"], "stop.count_cloned=true needs stop.consecutive >= 2"),
        (["env=push", "seed=-1"], "seed=-1 must be an integer >= 0"),
        (["env=push", "seed=abc"], "seed='abc' must be an integer >= 0"),
        (["env=push", "env.clock=1"], "env.clock=1 must be true or false"),
        (["+exp=push_drag", "demo.name=psuh_drag"], "demo 'psuh_drag' is neither a shipped recording (push_pickup, push_drag"),
        (["+exp=stack_fast", "demo.tracking.position_gain=0"], "demo.tracking.position_gain must be > 0, got 0.0"),
        (["env=push", "env.randomization=heavy"], "known presets: none, light, paper_hardware"),
        (["env=push", "env.randomization={obs_dropout: [0.2, 0.1]}"], "Randomization.obs_dropout=(0.2, 0.1): min 0.2 > max 0.1"),
        pytest.param(["env=push", "device=cuda"], "torch sees no CUDA GPU", id="cuda-without-gpu",
                     marks=pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU")),
    ],
)
def test_bad_configs_are_refused_with_the_fix(overrides, message):
    # Composed in-process as train.py composes them (a process per case took 12 s each).
    from hydra import compose, initialize_config_dir

    from torchrl_demoaug.learner.factories import validate

    with pytest.raises(Exception) as refused, initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        validate(compose("train", overrides=overrides))
    assert message in str(refused.value)


@pytest.mark.parametrize("preset", sorted(path.stem for path in (ROOT / "conf" / "exp").glob("*.yaml")))
def test_every_preset_composes_and_passes_validation(preset):
    from hydra import compose, initialize_config_dir

    from torchrl_demoaug.learner.factories import validate

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        cfg = compose("train", overrides=[f"+exp={preset}"])
    validate(cfg)
    assert cfg.name == preset  # plots and records are labelled by it


# Where each path option acts (docs/DEMOS.md, "Path options"): elsewhere a record's value cannot
# have changed its buffer, and records made before an option existed do not list it.
OPTION_TASKS = {"clearance": {"stack"}, "retarget": {"stack"}, "steer_push": {"push"}, "steer_drag": {"push"},
                "drag_height": {"push"}}
# ... and the recordings (demos/drag.py: a drag's fingers never open; the pick-up's do).
OPTION_DEMOS = {"steer_drag": {"push_drag"}, "drag_height": {"push_drag"}}


def _train_overrides(command: str) -> list[str]:
    """A record's train.py overrides, from its provenance's space-joined command (a dict value's
    spaces rejoined), without where it ran."""
    import shlex

    joined: list[str] = []
    for arg in shlex.split(command)[2:]:
        if joined and joined[-1].count("{") > joined[-1].count("}"):
            joined[-1] += " " + arg
        else:
            joined.append(arg)
    return [arg for arg in joined if not arg.startswith(("hydra.", "resume="))]


def _record_overrides(command: str, name: str) -> list[str]:
    """What rebuilds a record: its command's overrides, on the preset named after it where one was
    written for it later (its command then named the preset it was run from, and the overrides)."""
    overrides = _train_overrides(command)
    if not (ROOT / "conf" / "exp" / f"{name}.yaml").is_file():
        return overrides
    return [f"+exp={name}", *(arg for arg in overrides if not arg.startswith(("+exp=", "name=")))]


def test_every_record_is_rebuilt_by_its_command_on_the_same_path():
    """The default follower is every path option; the paper presets pin the paper's path, so the
    command of every record under results/ still composes to the follower its buffer was made with."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    paper = OmegaConf.to_container(OmegaConf.load(ROOT / "conf" / "tracking" / "paper.yaml"))
    compared, differs = 0, []
    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        for provenance in sorted((ROOT / "results").glob("**/provenance.json")):
            command = json.loads(provenance.read_text())["segments"][0]["command"]
            if not command.split()[1].endswith("scripts/train.py"):
                continue  # a baseline of another library (bench_sb3.py)
            saved = OmegaConf.load(provenance.parent / "train_config.yaml")
            cfg = compose("train", overrides=_record_overrides(command, saved.name))
            for node in ("demo", "preplay"):
                if "tracking" not in cfg[node] or node not in saved:
                    continue
                ran = {**paper, **OmegaConf.to_container(saved[node].get("tracking") or OmegaConf.create({}))}
                now = OmegaConf.to_container(cfg[node].tracking)
                compared += 1
                differs += [(provenance.parent.relative_to(ROOT), node, key, ran[key], now[key]) for key in paper
                            if now[key] != ran[key] and saved.env.task in OPTION_TASKS.get(key, {saved.env.task})
                            and saved.demo.get("name") in OPTION_DEMOS.get(key, {saved.demo.get("name")})]
    assert compared > 100 and differs == []


def test_the_default_follower_is_every_path_option_and_the_paper_presets_keep_the_papers():
    from hydra import compose, initialize_config_dir

    from torchrl_demoaug.demos.tracking import PAPER_TRACKING, Tracking
    from torchrl_demoaug.learner.factories import validate

    with initialize_config_dir(config_dir=str(ROOT / "conf"), version_base="1.3"):
        default = compose("train", overrides=["demo=human", "preplay=demo"])
        papers = {preset: compose("train", overrides=[f"+exp={preset}"])
                  for preset in ("push_pickup", "push_drag", "pick_and_place_human", "stack_human", "stack_human_preplay")}
        chosen = compose("train", overrides=["demo=human", "tracking@demo.tracking=paper"])
        unpinned = compose("train", overrides=["+exp=push_drag", "tracking@demo.tracking=every_option"])
        # A preset's pinned follower still composes with its demo or pre-play turned off.
        validate(compose("train", overrides=["+exp=stack_human_preplay", "demo=none", "preplay=none"]))
    every = Tracking(position_gain=20.0, clearance=0.07, retarget=True, contact_radius=0.03, arrive_tolerance=0.005,
                     steer_push=True, steer_drag=True)
    assert Tracking.from_config(default.demo.tracking) == every == Tracking.from_config(default.preplay.tracking)
    for cfg in papers.values():
        assert Tracking.from_config(cfg.demo.tracking) == PAPER_TRACKING
    assert Tracking.from_config(papers["stack_human_preplay"].preplay.tracking) == PAPER_TRACKING
    assert Tracking.from_config(chosen.demo.tracking) == PAPER_TRACKING
    assert Tracking.from_config(unpinned.demo.tracking) == every  # the command line wins over a preset's pin


def test_a_bad_config_fails_the_script_before_training(tmp_path):
    result = train(tmp_path, "resume=/nonexistent/run", f"hydra.run.dir={tmp_path / 'run'}", check=False)
    assert result.returncode != 0
    assert "no train_config.yaml there" in result.stderr
    assert not (tmp_path / "run" / "metrics.csv").exists()


# TD3 moves its actor every second update, so it takes one epoch more (measured: 0.0, 0.0, 0.5, 1.0).
# Epochs with a margin: over seeds 0 and 1, TD3 (its actor updates every second step) first
# reached 1.0 after 4 or 5 epochs, SAC 0.90-0.95 after 3 and 1.0 after 4. In the slow tier (3.5 min
# together): the default one keeps DDPG's learning check, and the other algorithms' updates are
# unit-tested in test_loss.py.
@pytest.mark.slow
@pytest.mark.parametrize("algo,epochs", [("td3", 6), ("sac", 4)])
def test_alternative_algorithms_learn_reach_like_ddpg(tmp_path, algo, epochs):
    from torchrl_demoaug.learner.checkpoint import load_run_policy

    run = tmp_path / algo
    train(tmp_path, "env=reach", f"algo={algo}", "scale=ci", f"epochs={epochs}", f"hydra.run.dir={run}")
    assert float(metrics(run)[-1]["eval_success"]) >= 0.9
    _, cfg, _ = load_run_policy(run)
    assert cfg["algo"]["name"] == algo


def test_the_same_seed_gives_the_same_run(tmp_path):
    common = ["+exp=pick_and_place_human", "scale=tiny", "epochs=2", "demo.n_episodes=4", "demo.num_worlds=8"]
    for name in ("a", "b"):
        train(tmp_path, *common, f"hydra.run.dir={tmp_path / name}")
    timing = {"wall_clock_s", "env_steps_per_s", "updates_per_s"}
    a, b = ([{k: v for k, v in row.items() if k not in timing} for row in metrics(tmp_path / n)] for n in "ab")
    assert a == b and float(a[-1]["loss_critic"]) > 0


def test_resume_fills_keys_added_to_conf_since_the_run_was_saved(tmp_path):
    from omegaconf import OmegaConf

    run = tmp_path / "reach"
    train(tmp_path, "env=reach", "scale=tiny", "epochs=1", f"hydra.run.dir={run}")
    # A run saved before `collector`, `stop` and `buffer.normalizer_goals` existed.
    saved = OmegaConf.load(run / "train_config.yaml")
    del saved["collector"]
    del saved["stop"]
    del saved.buffer["normalizer_goals"]
    OmegaConf.save(saved, run / "train_config.yaml")
    train(tmp_path, f"resume={run}", "epochs=2")
    assert [r["epoch"] for r in metrics(run)] == ["0", "1"]


@pytest.mark.skipif(not torch.cuda.is_available(), reason="needs a CUDA GPU")
def test_networks_and_updates_run_on_a_gpu(tmp_path):
    run = tmp_path / "cuda"
    train(tmp_path, "+exp=push_drag", "device=cuda", "scale=tiny", "epochs=1", "demo.n_episodes=4",
          "demo.num_worlds=8", "video_every=1", f"hydra.run.dir={run}")
    assert float(metrics(run)[0]["loss_critic"]) > 0
    assert (run / "videos" / "epoch_0000.mp4").is_file()


def test_the_stop_rule_waits_for_consecutive_evaluations_or_the_budget():
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.metrics import stop_rule_met

    stop = OmegaConf.create({"success": 0.8, "consecutive": 3, "max_env_steps": 1000})
    rows = [{"eval_success": s, "env_steps": 100 * (k + 1)} for k, s in enumerate([0.9, 0.7, 0.8, 0.85])]
    assert stop_rule_met(stop, rows) is None  # 0.7 breaks the run of three
    rows.append({"eval_success": "0.95", "env_steps": "500"})  # as read back from the CSV on resume
    assert "3 evaluations in a row" in stop_rule_met(stop, rows)
    stop.success = None
    assert stop_rule_met(stop, rows) is None
    rows.append({"eval_success": 0.0, "env_steps": 1000})
    assert "budget 1000" in stop_rule_met(stop, rows)
    # 36 of 40 as a float32 mean (how runs logged it before evaluation counted) meets a 0.9 bar.
    stop = OmegaConf.create({"success": 0.9, "consecutive": 2, "max_env_steps": None})
    float32_share = "0.8999999761581421"
    assert "2 evaluations in a row" in stop_rule_met(stop, [{"eval_success": float32_share, "env_steps": 1}] * 2)
    assert stop_rule_met(stop, [{"eval_success": 0.875, "env_steps": 1}] * 2) is None


def test_the_cloned_actors_evaluation_counts_first_only_when_asked():
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.metrics import run_summary, stop_rule_met

    stop = OmegaConf.create({"success": 0.92, "consecutive": 2, "max_env_steps": None, "count_cloned": True})
    first = [{"eval_success": 0.95, "env_steps": 8000, "wall_clock_s": 20.0}]
    assert stop_rule_met(stop, [], cloned_success=1.0) is None  # never before an epoch: the record needs one
    assert "(the first of them the cloned actor's" in stop_rule_met(stop, first, cloned_success=0.93)
    assert run_summary("push", stop, first, 60, cloned_success=0.93) == (
        "push SOLVED: evaluation success 0.93, 0.95 in the last evaluations (bar 0.92), after 8,000 env steps "
        "and 0.3 min of training (+1.0 min making the demo buffer)")
    assert stop_rule_met(stop, first, cloned_success=0.91) is None  # below the bar: the next epoch decides
    assert stop_rule_met(stop, first, cloned_success=None) is None  # a run that cloned nothing
    second = [*first, {"eval_success": 0.97, "env_steps": 16000}]
    assert stop_rule_met(stop, second, cloned_success=0.0).endswith("2 evaluations in a row")  # the epochs' own two
    stop.count_cloned = False
    assert stop_rule_met(stop, first, cloned_success=1.0) is None


def test_the_cloning_weight_decays_with_the_runs_env_steps(tmp_path):
    run = tmp_path / "decay"
    # scale=tiny: 2 cycles of 4 episodes of 50 steps, 400 env steps an epoch; the weight halves every 100.
    result = train(tmp_path, "+exp=push_quick", "scale=tiny", "demo.n_episodes=4", "demo.num_worlds=8", "epochs=2",
                   "algo.bc_half_life_env_steps=100", f"hydra.run.dir={run}")
    assert [float(r["bc_weight"]) for r in metrics(run)] == [100 * 0.5**4, 100 * 0.5**8]
    assert "push not solved: final evaluation success" in result.stdout.splitlines()[-1]  # the log's last line


def test_a_run_ends_with_one_line_saying_whether_it_solved_the_task():
    from omegaconf import OmegaConf

    from torchrl_demoaug.learner.metrics import run_summary

    stop = OmegaConf.create({"success": 0.9, "consecutive": 2, "max_env_steps": None})
    rows = [{"eval_success": s, "env_steps": 8000 * (k + 1), "wall_clock_s": 15.0 * (k + 1)}
            for k, s in enumerate([0.5, 0.95, 0.9])]
    assert run_summary("push", stop, rows, setup_s=30) == (
        "push SOLVED: evaluation success 0.95, 0.90 in the last 2 epochs (bar 0.9), after 24,000 env steps "
        "and 0.8 min of training (+0.5 min making the demo buffer)")
    rows.append({"eval_success": "0.85", "env_steps": "32000", "wall_clock_s": "60.0"})  # as read back on resume
    assert run_summary("push", stop, rows) == (
        "push not solved: final evaluation success 0.85 (best 0.95), after 32,000 env steps and 1.0 min of training")
    stop.success = None  # no bar: never called solved
    assert run_summary("push", stop, rows[:3]).startswith("push not solved: final evaluation success 0.90")


def test_a_run_directory_is_trained_into_by_one_process_at_a_time(tmp_path):
    from torchrl_demoaug.learner.checkpoint import claim_run_directory

    held = claim_run_directory(tmp_path / "run", new_run=True)
    with pytest.raises(RuntimeError, match=rf"{tmp_path / 'run'} is being trained by another process \(pid {os.getpid()}\)"):
        claim_run_directory(tmp_path / "run", new_run=False)
    held.close()  # the run ended: its directory can be resumed
    claim_run_directory(tmp_path / "run", new_run=False).close()


def test_the_pre_play_curriculum_is_logged_and_resumed(tmp_path):
    run = tmp_path / "stack"
    # A bar of 0: the policy passes at every floor, which moves back to 0 after the first epoch.
    common = ["+exp=stack_curriculum", "scale=tiny", "demo.n_episodes=4", "demo.num_worlds=8",
              "preplay.curriculum.success=0"]
    train(tmp_path, *common, "epochs=1", f"hydra.run.dir={run}")
    state = torch.load(run / "checkpoint" / "state.pt", weights_only=False)
    assert state["preplay_curriculum"]["floor"] == 0
    train(tmp_path, f"resume={run}", "epochs=2")
    rows = metrics(run)
    assert [int(r["preplay_floor"]) for r in rows] == [0, 0]
    assert 0.0 <= float(rows[0]["preplay_floor_success"]) <= 1.0  # judged at 10, the last floor above 0
    assert rows[1]["preplay_floor_success"] == "nan"  # nothing left to judge
    assert all(0.0 <= float(r["preplay_success"]) <= 1.0 for r in rows)


def test_a_run_stops_at_its_budget_and_resuming_it_trains_nothing(tmp_path):
    run = tmp_path / "budget"
    # scale=tiny: 2 cycles x 4 worlds x 50 steps = 400 env steps per epoch; the budget ends epoch 1.
    common = ["+exp=pick_and_place_human", "scale=tiny", "demo.n_episodes=4", "demo.num_worlds=8"]
    result = train(tmp_path, *common, "epochs=5", "stop.max_env_steps=800", f"hydra.run.dir={run}")
    assert [r["epoch"] for r in metrics(run)] == ["0", "1"]
    assert "pick_and_place not solved: final evaluation success" in result.stdout + result.stderr
    provenance = (run / "provenance.json").read_text()
    assert '"stop_reason": "env-step budget 800 reached"' in provenance
    checkpoint = (run / "checkpoint" / "state.pt").read_bytes()
    train(tmp_path, f"resume={run}", "epochs=6")
    assert [r["epoch"] for r in metrics(run)] == ["0", "1"]  # nothing trained: the budget is spent
    assert (run / "checkpoint" / "state.pt").read_bytes() == checkpoint
    after = json.loads((run / "provenance.json").read_text())
    assert after["status"] == "complete" and len(after["segments"]) == 1
