# @package _global_
# Stack on a 2-core budget, second candidate: stack_fast plus pre-play as a reverse curriculum
# (Salimans and Chen 2018) and stiffer demo tracking. Not the paper's method; each part is an
# ablation row in docs/RESULTS.md (stack).
defaults:
  - stack_fast
  - _self_
demo:
  tracking:
    position_gain: 20.0  # the demo buffer keeps 0.62-0.66 of the attempts instead of 0.50
preplay:
  tracking:
    position_gain: 20.0  # the pre-played steps follow as the buffer's episodes do
  curriculum:
    # Handed over at step 80 of 100 the top block is carried or being set down; at 100 the
    # follower alone has placed both blocks in about 0.6-0.7 of the episodes (gain 20,
    # benchmarks/bench_augment.py --handover, docs/BENCHMARKS.md).
    start: 0.8
    step: 0.1        # at most 8 moves to the paper's n ~ U{0..T-1}
    success: 0.5     # of the deterministic policy from the floor: most of what the follower reaches
name: stack_curriculum
