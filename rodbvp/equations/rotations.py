"""Unit quaternions (w, x, y, z) of frame rotations, vectorised along axis 0.

The material frame (e1, e2, e3) is stored as the quaternion q with R(q) = [e1 e2 e3];
q' = q (x) (0, omega) / 2 for the frame's angular velocity omega in its own components
(``def:Streqs``).
"""

from __future__ import annotations

import numpy as np


def quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions stored along axis 0 (shape (4, ...))."""
    a0, a1, a2, a3 = a
    b0, b1, b2, b3 = b
    return np.array([
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1,
        a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0,
    ])


def quaternion_about_z(angle: np.ndarray) -> np.ndarray:
    """Unit quaternions of rotations by ``angle`` about the third axis, shape (4, ...)."""
    angle = np.asarray(angle, dtype=float)
    zero = np.zeros_like(angle)
    return np.array([np.cos(angle / 2), zero, zero, np.sin(angle / 2)])


def quaternion_from_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of one rotation matrix (Shepperd's method)."""
    trace = np.trace(R)
    candidates = np.array([trace, R[0, 0], R[1, 1], R[2, 2]])
    k = int(np.argmax(candidates))
    if k == 0:
        w = 0.5 * np.sqrt(1.0 + trace)
        return np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w),
                         (R[1, 0] - R[0, 1]) / (4 * w)])
    i, j, l = (k - 1), k % 3, (k + 1) % 3
    v = np.empty(3)
    v[i] = 0.5 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[l, l])
    v[j] = (R[j, i] + R[i, j]) / (4 * v[i])
    v[l] = (R[l, i] + R[i, l]) / (4 * v[i])
    w = (R[l, j] - R[j, l]) / (4 * v[i])
    return np.array([w, *v])


def matrix_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (3, 3, ...) whose columns are e1, e2, e3, from unit quaternions (4, ...)."""
    w, x, y, z = q
    return np.array([
        [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z],
    ])
