# Step the batched env in the training process (fastest on one machine).
backend: direct
workers: 1
