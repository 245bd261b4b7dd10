# The Franka and the wrist RealSense. Calibrate first (mode=calibrate), then point
# calibration_file at the file it wrote.
kind: real
robot_ip: 172.16.0.2
realtime: true                  # the FCI wants a PREEMPT_RT kernel; false runs without one (not recommended)
relative_dynamics_factor: 0.1   # franky's velocity/acceleration/jerk scaling, (0, 1]
grasp_force: 20.0               # N
camera:
  width: 640
  height: 480
  fps: 30
  serial: null
calibration_file: null
