# @package _global_
# Stack on a 2-core budget, second candidate: stack_fast plus pre-play as a reverse curriculum
# (Salimans and Chen 2018) and stiffer demo tracking. Not the paper's method; each part is an
# ablation row in docs/RESULTS.md (stack).
defaults:
  - stack_fast
  - _self_
demo:
  tracking:
    position_gain: 20.0  # the demo buffer keeps 0.66 of the attempts instead of 0.50
preplay:
  tracking:
    position_gain: 20.0  # the pre-played steps follow as the buffer's episodes do
  curriculum:
    # Handing over at step 80 of 100, the top block is carried or being set down: holding
    # still from there ends in success 0.09 (step 80) to 0.44 (step 90), default gain.
    start: 0.8
    step: 0.1        # 8 moves to the paper's n ~ U{0..T-1}
    success: 0.3     # about half of what the follower alone reaches (0.66 at gain 20)
    window: 256      # pre-played episodes per decision: 8 cycles of 64 worlds at share 0.5
name: stack_curriculum
