"""[operating], [lubricant], [simulation]: the running condition (dynamics stage).

Speeds and loads are constants or time tables [[t_s, value], ...]; see docs/dynamics.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .reader import RPM, Section


@dataclass(frozen=True)
class Operating:
    inner_speed: float | list      # rad/s, or [[t_s, rad/s], ...]
    outer_speed: float | list
    axial_load: float | list       # N
    radial_load: float | list      # N
    moment: float | list           # N·m
    temperature_c: float


def parse_operating(s: Section) -> Operating:
    spd = dict(lo=-2e5, hi=2e5, scale=RPM)
    op = Operating(
        inner_speed=s.table_or_number("inner_speed_rpm", 0.0, **spd),
        outer_speed=s.table_or_number("outer_speed_rpm", 0.0, **spd),
        axial_load=s.table_or_number("axial_load_n", 0.0, lo=-1e6, hi=1e6),
        radial_load=s.table_or_number("radial_load_n", 0.0, lo=0.0, hi=1e6),
        moment=s.table_or_number("moment_nm", 0.0, lo=-1e5, hi=1e5),
        temperature_c=s.number("temperature_c", 25.0, lo=-100.0, hi=300.0),
    )
    s.finish()
    return op


@dataclass(frozen=True)
class Lubricant:
    name: str
    raw: dict = field(default_factory=dict)


def parse_lubricant(s: Section) -> Lubricant:
    s.used.update(s.table)          # the dynamics stage reads and checks its keys
    return Lubricant(s.string("name", ""), dict(s.table))


@dataclass(frozen=True)
class Simulation:
    t_end: float
    rtol: float
    raw: dict = field(default_factory=dict)


def parse_simulation(s: Section) -> Simulation:
    t_end = s.number("t_end_s", 0.1, lo=0.0, lo_open=True, hi=100.0)
    rtol = s.number("rtol", 1e-6, lo=0.0, lo_open=True, hi=0.1)
    s.used.update(s.table)
    return Simulation(t_end, rtol, dict(s.table))
