# panda-gym PandaPickAndPlace; 50 steps per episode
task: pick_and_place
