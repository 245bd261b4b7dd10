# python scripts/record_demo.py task=pick_and_place device=webxr|spacemouse|keyboard
# Records one demonstration by teleoperation, saves it in the demo format
# (docs/DEMOS.md) and tells what share of augmented episodes it makes succeed.
# replay=<log>: rebuild the recording from a teleop log instead (no device).

task: pick_and_place        # push | pick_and_place | stack
device: keyboard            # webxr | spacemouse | keyboard
seed: 0                     # the scene: block starts and goal
out: demos/recorded/${task}.jsonl   # the demonstration
overwrite: false            # an existing demonstration (or its log) at out is kept unless this is true
log: null                   # the raw message log (null: beside out, as <out>.teleop.jsonl)
replay: null                # a teleop log to replay instead of recording
viewer: auto                # auto (MuJoCo viewer with a display, else the web page) | mujoco | web | none
max_seconds: 600            # the recording ends after this long
host: 127.0.0.1             # the web page's server; any other address is served over HTTPS only
port: 8765                  # 0: any free port
mapping:
  scale: 1.0                # robot metres per metre of controller motion
  workspace:                # the target is clipped to this box (sim frame, metres)
    low: [-0.3, -0.3, 0.0]
    high: [0.3, 0.3, 0.4]
keyboard:
  step: 0.01                # metres per key press
spacemouse:
  speed: 0.25               # m/s at full deflection
check:
  episodes: 64              # generated episodes of the success check (0: no check)
  num_worlds: 32

hydra:
  run:
    dir: outputs/hydra/record_demo/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
