defaults:
  # Unused while off; there so that a preset's pinned follower still composes with preplay=none, and
  # the paper's, so that a run saved before a tracking key existed resumes with it off.
  - /tracking@tracking: paper
  - _self_
enabled: false
