# panda-gym PandaPush (fingers free, as the paper); 50 steps per episode
task: push
