# scripts/collect_hardware.py: run a policy on the Franka (or on a digital twin of it),
# record a teleoperated demonstration, or calibrate the wrist camera. See docs/HARDWARE.md.
defaults:
  - hardware: franky_sim        # real | franky_sim | mujoco
  - _self_

task: push                      # push | pick_and_place | stack
mode: evaluate                  # evaluate | teleop | calibrate
episodes: 3
max_episode_steps: null         # null: the task's (50 push / pick_and_place, 100 stack)
output_dir: ${hydra:runtime.output_dir}

policy:
  path: null                    # TorchScript or torch.save'd module (torchrl_demoaug/hardware/policy_loading.py)
  factory: null                 # or a Hydra node with a _target_ that returns a policy
  in_keys: [observation, desired_goal]

goal:
  fixed: null                   # [[x, y, z], ...] world frame, one per block; wins over the goal tag
  tag_id: 24                    # else: a tag lying on the table marks the goal's x, y ...
  tag_size: 0.032
  lift: 0.0                     # ... with the goal this far above the table (pick_and_place in the air)

tags:
  tag_size: 0.032               # black square of the tags on the 4 cm blocks; ids: block k has 6k..6k+5

env:
  control_period: 0.04
  gripper_action_scale: null        # what a unit gripper action does, x 0.2 m; null: the trained run's
  clock: null                       # the observation ends with the episode clock (env.clock); null: the trained run's
                                    # (policy.path a run directory), else 1 (panda-gym)
  base_in_world: [-0.6, 0.0, 0.0]   # robot base origin in the sim world frame (table top z = 0)
  start_ee_position: null           # world frame; null: the sim's start pose
  survey_lift: 0.2                  # look at the table from this far above the start pose; null: don't
  reset_attempts: 3
  pose_smoothing: 1.0
  velocity_smoothing: 0.5
  hidden_block_follow_radius: 0.05  # m: a block hidden this close to the hand (under or between the
                                    # fingers) moves with it; 0: it keeps its last seen pose
  capped_steps: stretched           # a step the speed cap holds back: stretched (the periods the cap needs:
                                    # moves as in training, slower) or shortened (one period, moves less)

safety:
  workspace_min: [-0.25, -0.3, 0.01]
  workspace_max: [0.25, 0.3, 0.5]
  max_ee_speed: 0.25            # m/s of target motion per control step
  max_frames_unseen: 10         # a block unseen longer ends the episode

recording:
  image_every: 10               # keep every n-th camera frame

teleop:
  demo_file: demonstration.jsonl    # in output_dir
  speed: 0.5
  max_steps: 1500

calibration:
  tag_id: 30
  tag_size: 0.032
  tag_on_table: {x: 0.05, y: 0.0, yaw: 0.0}   # where the calibration tag lies (world frame, m, rad)
  file: camera_calibration.json               # in output_dir
