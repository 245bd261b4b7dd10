"""DDPG + HER with a demonstration buffer and pre-play, as TorchRL parts."""
