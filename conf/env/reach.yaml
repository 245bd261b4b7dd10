# panda-gym PandaReach (fingers free): the quickest check that learning works
task: reach
