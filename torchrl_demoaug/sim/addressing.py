"""Addresses into MuJoCo's state arrays as the cheapest index numpy takes.

The hot path reads a few fields of ``qpos`` / ``qvel`` every control step. A
run of consecutive addresses taken as a slice is a view, several times cheaper
than a fancy-index gather on the few-row batches of a single world.
"""

from __future__ import annotations

import numpy as np


def as_index(addresses) -> slice | np.ndarray:
    """``slice(a, b)`` where ``addresses`` are ``a, a + 1, ..., b - 1``; the array itself otherwise."""
    addresses = np.asarray(addresses, dtype=int).reshape(-1)
    if len(addresses) and np.array_equal(addresses, np.arange(addresses[0], addresses[0] + len(addresses))):
        return slice(int(addresses[0]), int(addresses[0]) + len(addresses))
    return addresses
