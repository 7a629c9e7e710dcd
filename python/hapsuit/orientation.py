"""Orientation of one IMU from its gyroscope, accelerometer and magnetometer samples.

The algorithms live in the Rust core (``hapsuit._core``); this module checks the inputs and
names what is wrong. Quaternions are ``[w, x, y, z]`` (w ≥ 0), sensor to earth, earth frame NWU
(x magnetic north, y west, z up). Units: rad/s, m/s², µT, Hz, s.

- :func:`estimate_orientation`: whole arrays at a fixed rate (the batch path).
- :class:`OrientationFilter`: online, ``update(gyr, acc, mag, dt)`` per sample, with
  ``.quaternion`` and diagnostics (``mag_offset_ut``, ``mag_cal_covariance``,
  ``mag_cal_converged``, ``acc_rejected``, ``mag_rejected``, ``diagnostics``), and its state
  as VQF's ``getState``/``setState``/``resetState``: ``get_state()`` (a dict), ``set_state(d)``,
  ``reset()``.
- :data:`METHODS` and :func:`method_parameters`: the methods by name and their parameters.

Both paths compute the same thing, sample for sample.
"""

from __future__ import annotations

import math

import numpy as np

from hapsuit import _core

OrientationFilter = _core.OrientationFilter

#: The orientation methods, in the core's order (``"paper"`` first).
METHODS: tuple[str, ...] = tuple(_core.orientation_methods())


def method_parameters(method: str = "paper") -> dict[str, tuple[object, str]]:
    """``{name: (default, description)}`` of a method's parameters (ValueError if unknown)."""
    return {name: (default, doc) for name, default, doc in _core.orientation_parameters(method)}


def _samples(name: str, a, n: int | None) -> np.ndarray:
    arr = np.ascontiguousarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name} has {arr.shape[0]} samples, gyr has {n}")
    # A sum is finite when every term is (short of overflow, which the search below sorts out):
    # a cheap first look that allocates nothing, the full search only when it fails.
    if not math.isfinite(float(np.add.reduce(arr, axis=None))):
        bad = np.argwhere(~np.isfinite(arr))
        if len(bad):
            row, col = bad[0]
            raise ValueError(f"{name} is not finite at sample {row}, axis {'xyz'[col]}: {arr[row, col]}")
    return arr


def estimate_orientation(gyr, acc, mag, rate_hz: float, method: str = "paper", **params) -> np.ndarray:
    """The orientation of every sample, (N, 4) float64 ``[w, x, y, z]``, sensor to NWU.

    ``gyr`` [rad/s], ``acc`` [m/s²], ``mag`` [µT] are (N, 3) arrays in the sensor frame, sampled
    at ``rate_hz``; ``mag=None`` for 6-axis use. ``method`` is one of :data:`METHODS`; ``params``
    set the method's parameters by name (see :func:`method_parameters`). Bad shapes, non-finite
    samples, a non-positive rate, an unknown method or parameter raise ValueError.
    """
    gyr = _samples("gyr", gyr, None)
    n = gyr.shape[0]
    acc = _samples("acc", acc, n)
    mag = None if mag is None else _samples("mag", mag, n)
    rate_hz = float(rate_hz)
    if not (rate_hz > 0.0 and math.isfinite(rate_hz)):
        raise ValueError(f"rate_hz must be positive and finite, got {rate_hz}")
    return _core.estimate_orientation(method, gyr, acc, mag, rate_hz, params)


def error_deg(q_est, q_ref) -> np.ndarray:
    """The angle [°] of the rotation between two orientations, per row of (N, 4) arrays
    ``[w, x, y, z]`` (either sign of a quaternion): 2·acos|⟨q_est, q_ref⟩|."""
    a = np.asarray(q_est, dtype=np.float64)
    b = np.asarray(q_ref, dtype=np.float64)
    if a.shape != b.shape or a.ndim != 2 or a.shape[1] != 4:
        raise ValueError(f"expected two (N, 4) arrays of the same shape, got {a.shape} and {b.shape}")
    dot = np.abs(np.einsum("ij,ij->i", a, b)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(2.0 * np.arccos(np.clip(dot, 0.0, 1.0)))
