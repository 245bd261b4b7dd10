# python scripts/import_recording.py my_recording.txt task=pick_and_place [style=drag] [attempts=128]
# Imports a VR recording with the automatic cut (docs/DEMOS.md, "The automatic cut"),
# prints the cut and why, writes a figure of it, and runs a short augmentation (kept and
# failed attempts drawn apart in a second figure). The follower: every path option
# (conf/tracking/every_option.yaml); tracking=paper follows the paper's path.
defaults:
  - tracking: every_option
  - _self_

task: pick_and_place
style: null                 # push only: pickup, drag or behind (null: found from the recording)
cut: auto                   # auto, or authors (the cut of the shipped recording of this task and style)
# Explicit values of the cut (file frame numbers; null: the chosen cut's). trim_end is the last frame used.
trim_start: null
trim_end: null
z_offset: null
segment_frames: null        # e.g. {z_start: 260} or {switch: 340}
attempts: 128               # augmentation attempts for the success share (0: skip it)
retries: 0                  # a failed draw of starts and goals is tried again (new noise) this many times
# The training env's settings (conf/env): gripper scale 0.3 and the authors' noise process.
gripper_action_scale: 0.3
redraw_solved_starts: true
noise_process: authors
seed: 0
out_dir: outputs/import_recording   # <out_dir>/<file stem>_cut.png and <file stem>.jsonl go here
