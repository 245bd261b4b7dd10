# panda-gym PandaStack with the paper's success rule; 100 steps per episode
task: stack
