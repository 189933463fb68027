"""Time programmes: speeds and loads as piecewise-linear tables (njit evaluation).

Every channel is stored as a table [[t_s, value], ...] (SI value); a constant is a
one-row table, a ramp with a response time is a two-row table. Before the first
row the first value holds, after the last row the last value holds.
"""
from __future__ import annotations

import numba
import numpy as np

INNER_SPEED = 0     # rad/s about +X
OUTER_SPEED = 1     # rad/s about +X
AXIAL_LOAD = 2      # N on the inner ring along +X
RADIAL_LOAD = 3     # N on the inner ring along -Y (the gravity side)
MOMENT_Y = 4        # N m on the inner ring about +Y
MOMENT_Z = 5        # N m on the inner ring about +Z
ROTATING_LOAD = 6   # N, amplitude of a radial load turning with the inner ring
N_CHANNELS = 7
CHANNEL_NAMES = ("inner_speed", "outer_speed", "axial_load", "radial_load", "moment_y",
                 "moment_z", "rotating_load")


def as_table(value) -> np.ndarray:
    """A constant or [[t, v], ...] -> (n, 2) float array."""
    if isinstance(value, (int, float)):
        return np.array([[0.0, float(value)]])
    return np.asarray(value, dtype=float).reshape(-1, 2)


def ramp_table(start_value: float, end_value: float, start_s: float, response_time_s: float):
    """Linear ramp from start_value to end_value over response_time_s, from start_s."""
    # seed 001: moment ramp 0 -> 125 over a response time of 0.2 / 0.5 / 1.0 s
    if response_time_s <= 0.0:
        return [[start_s, end_value]]
    return [[start_s, start_value], [start_s + response_time_s, end_value]]


def pack_programmes(channels: dict) -> tuple[np.ndarray, np.ndarray]:
    """{name: constant or table} -> (tables (N_CHANNELS, n_max, 2), rows (N_CHANNELS,))."""
    tables = [as_table(channels.get(name, 0.0)) for name in CHANNEL_NAMES]
    n_max = max(len(t) for t in tables)
    tab = np.zeros((N_CHANNELS, n_max, 2))
    rows = np.zeros(N_CHANNELS, dtype=np.int64)
    for c, t in enumerate(tables):
        tab[c, :len(t)] = t
        rows[c] = len(t)
    return tab, rows


@numba.njit(cache=True)
def programme_value(tab, rows, channel, t):
    """Piecewise-linear value of `channel` at time t, held constant outside the table."""
    n = rows[channel]
    if t <= tab[channel, 0, 0] or n == 1:
        return tab[channel, 0, 1]
    for k in range(1, n):
        t1 = tab[channel, k, 0]
        if t <= t1:
            t0 = tab[channel, k - 1, 0]
            v0 = tab[channel, k - 1, 1]
            return v0 + (tab[channel, k, 1] - v0) * (t - t0) / (t1 - t0)
    return tab[channel, n - 1, 1]


@numba.njit(cache=True)
def programme_integral(tab, rows, channel, t):
    """Integral of the channel from 0 to t (e.g. spin angle from speed), t >= 0."""
    n = rows[channel]
    total = 0.0
    t_prev = 0.0
    v_prev = programme_value(tab, rows, channel, 0.0)
    for k in range(n):
        tk = tab[channel, k, 0]
        if tk <= t_prev:
            continue
        if tk >= t:
            break
        vk = tab[channel, k, 1]
        total += 0.5 * (v_prev + vk) * (tk - t_prev)
        t_prev, v_prev = tk, vk
    v_t = programme_value(tab, rows, channel, t)
    total += 0.5 * (v_prev + v_t) * (t - t_prev)
    return total


@numba.njit(cache=True)
def programme_slope(tab, rows, channel, t):
    """d/dt of the channel at t (right-hand slope of the table segment; 0 outside)."""
    n = rows[channel]
    if n == 1 or t < tab[channel, 0, 0]:
        return 0.0
    for k in range(1, n):
        t1 = tab[channel, k, 0]
        if t < t1:
            t0 = tab[channel, k - 1, 0]
            return (tab[channel, k, 1] - tab[channel, k - 1, 1]) / (t1 - t0)
    return 0.0
