"""Small batched rotation helpers (quaternions are MuJoCo's w, x, y, z).

Written out by component into preallocated arrays: for the few-row batches of a
control step this is several times faster than ``np.moveaxis`` or ``np.stack``.
"""

from __future__ import annotations

import numpy as np


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (extrinsic x-y-z, as PyBullet reports them) of quaternions ``[..., 4]``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3), dtype=np.result_type(q.dtype, np.float32))
    out[..., 0] = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    # Clipped by hand: np.clip's dispatch costs more than the two ufuncs on a few rows.
    out[..., 1] = np.arcsin(np.minimum(np.maximum(2 * (w * y - z * x), -1.0), 1.0))
    out[..., 2] = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return out


def mat_to_euler(r: np.ndarray) -> np.ndarray:
    """``quat_to_euler`` of rotation matrices ``[..., 3, 3]`` (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    out = np.empty((*r.shape[:-2], 3), dtype=np.result_type(r.dtype, np.float32))
    out[..., 0] = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    # Clipped by hand: np.clip's dispatch costs more than the two ufuncs on a few rows.
    out[..., 1] = np.arcsin(np.minimum(np.maximum(-r[..., 2, 0], -1.0), 1.0))
    out[..., 2] = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return out
