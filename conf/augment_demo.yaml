# python scripts/augment_demo.py task=pick_and_place n_episodes=5000
# Generates successful demo-like episodes from one demonstration (docs/DEMOS.md)
# and writes them as a memory-mapped demo buffer plus a preview. The follower: every path
# option (conf/tracking/every_option.yaml); tracking=paper follows the paper's path.
defaults:
  - tracking: every_option
  - _self_

task: pick_and_place
# The training env's options (conf/env): a buffer is only valid for runs with the same gripper scale.
gripper_action_scale: 0.3
redraw_solved_starts: true
clock: false                # true for a run with env.clock=true: its observations end with the episode clock
demo:
  # A shipped recording (push_pickup, push_drag, pick_and_place, stack), a path to
  # a demonstration file (.jsonl, docs/DEMOS.md), or a path to a VR recording
  # (.txt, imported with the automatic cut: scripts/import_recording.py shows it).
  # null: the task's default recording. (Override as demo.name=...: "demo" alone
  # is train.yaml's config group.)
  name: null
  style: null               # VR recordings of push: pickup or drag
  # A training run: its trained agent's episode in the recording scene is the
  # demonstration instead (the paper's non-human buffer); overrides name.
  policy_run: null
n_episodes: 5000            # successful episodes to keep (the paper code's buffer: 5,000)
retries: 0                  # a failed draw of starts and goals is tried again (new noise) this many times
max_attempts: null          # give up after this many attempts (null: never)
num_worlds: 64              # episodes run in lockstep
num_threads: null           # physics threads (null: one per core)
seed: 0
noise:                      # OU noise, drawn per episode (the authors' ranges)
  sigma: [0.0, 0.3]
  theta: [0.1, 0.5]
  process: authors          # authors: the paper code's discrete process; euler: dt-stepped OU (torchrl_demoaug/demos/noise.py)
  dt: 0.01                  # euler only
tracking:                   # eq. 4: action = gain * (target - [ee, width]) + noise (docs/DEMOS.md)
  gripper_gain: 10.0        # the authors' 0.7 gives no grip in our gripper
  gripper_delay: 2          # steps the width target lags the position target
out_dir: outputs/demo_buffers/${task}   # the buffer goes here; the preview beside it
preview:
  paths: 20                 # generated paths drawn next to the recorded one (0: no plot)
  video_episodes: 3         # generated episodes replayed into the video (0: no video)
  camera: front
  width: 480
  height: 360
  fps: 25

hydra:
  run:
    dir: outputs/hydra/augment_demo/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
