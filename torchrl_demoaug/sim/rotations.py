"""Small batched rotation helpers (quaternions are MuJoCo's w, x, y, z).

Written out by component into preallocated arrays: for the few-row batches of a
control step this is several times faster than ``np.cross``, ``np.moveaxis``
or ``np.stack``.
"""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis, with broadcasting."""
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), dtype=np.result_type(a.dtype, b.dtype))
    out[..., 0] = ay * bz - az * by
    out[..., 1] = az * bx - ax * bz
    out[..., 2] = ax * by - ay * bx
    return out


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """Roll, pitch, yaw (extrinsic x-y-z, as PyBullet reports them) of quaternions ``[..., 4]``."""
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3), dtype=np.result_type(q.dtype, np.float32))
    out[..., 0] = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    # Clipped by hand: np.clip's dispatch costs more than the two ufuncs on a few rows.
    out[..., 1] = np.arcsin(np.minimum(np.maximum(2 * (w * y - z * x), -1.0), 1.0))
    out[..., 2] = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return out


def rotate_by_quat(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors ``v [..., 3]`` by unit quaternions ``q [..., 4]``."""
    qv = q[..., 1:]
    t = 2 * cross(qv, v)
    return v + q[..., :1] * t + cross(qv, t)
