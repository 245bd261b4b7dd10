# @package _global_
# Stack on a 2-core budget, third candidate: stack_curriculum with
# - its floor judged on the hand-overs just above it (band), not on all later ones: judged on
#   all of them, stack_curriculum's floor reached 0 by epoch 20, where its policy still finished
#   only 0.09-0.29 of the episodes handed over before step 30 (evaluate.py --handover 10);
# - twice the updates per env step, with LayerNorm in the critic, which is what lets the extra
#   updates pay instead of overfitting the critic to a young buffer (Ball et al. 2023); the
#   critic loss of stack_curriculum grew from 0.03 to 1.7 over its first 20 epochs.
# Not the paper's method. Each part is an override away (preplay.curriculum.band=null,
# algo.critic_layer_norm=false, scale.updates_per_cycle=40): the ablation rows of docs/RESULTS.md.
defaults:
  - stack_curriculum
  - _self_
preplay:
  curriculum:
    band: 0.1  # hand-overs at floor..floor+9 of 100 steps: the step the floor moves by
algo:
  critic_layer_norm: true
scale:
  updates_per_cycle: 80  # the paper and small scales' 40, doubled
name: stack_band_utd
