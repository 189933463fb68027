"""Results of a run: the sampled histories, their views by body, run.h5 and summary.json.

Schema of run.h5: docs/dynamics.md (all SI: m, m/s, rad, rad/s, N, N m, W).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_path, write_text
from . import rhs as R
from .state import (ANGLES, BALL_SIZE, BALLS, CAGE_SIZE, RING, RING_RATE, acc_offset, cage_offset,
                    modal_offset)

SCHEMA_VERSION = 1


@dataclass
class Results:
    t: np.ndarray                 # (n,) sample times [s]
    Y: np.ndarray                 # (n, n_state) states
    diag: np.ndarray              # (n, n_diag) diagnostics (rhs.DG_*)
    model: object
    stats: dict
    start: dict
    case_name: str = ""
    y_end: np.ndarray | None = None
    summary: dict = field(default_factory=dict)

    # ---- views
    @property
    def n_balls(self):
        """All balls (Z per row times the rows)."""
        return self.model.n_balls * self.model.n_rows

    def _ball(self, k):
        Z = self.n_balls
        idx = BALLS + BALL_SIZE * np.arange(Z)[:, None] + k + np.arange(3)[None, :]
        return self.Y[:, idx]                                   # (n, Z, 3)

    @property
    def ball_position(self):
        return self._ball(0)

    @property
    def ball_velocity(self):
        return self._ball(3)

    @property
    def ball_omega(self):
        return self._ball(6)

    row = 0                       # the row whose cage the cage_* views show

    def _cage(self, k, m=3):
        c0 = cage_offset(self.model.n_balls, self.model.n_rows) + CAGE_SIZE * self.row
        return self.Y[:, c0 + k:c0 + k + m]

    def for_row(self, row: int) -> "Results":
        """The same results with the cage views on row `row` (0 or 1)."""
        import copy

        other = copy.copy(self)
        other.row = row
        return other

    @property
    def cage_position(self):
        return self._cage(0)

    @property
    def cage_angles(self):
        return self._cage(3)

    @property
    def cage_velocity(self):
        return self._cage(6)

    @property
    def cage_omega(self):
        return self._cage(9)

    @property
    def ring_position(self):
        return self.Y[:, RING:RING + 3]

    @property
    def ring_tilt(self):
        return self.Y[:, RING + 3:RING + 5]

    @property
    def ring_velocity(self):
        return self.Y[:, RING_RATE:RING_RATE + 3]

    @property
    def accumulators(self):
        a = acc_offset(self.model.n_balls, self.model.n_modes, self.model.n_rows)
        return self.Y[:, a:]

    def per_ball(self, k):
        Z = self.n_balls
        return self.diag[:, R.DG_GLOBAL + R.DG_BALL_SIZE * np.arange(Z) + k]   # (n, Z)

    def per_ball_vector(self, k, m=3):
        """(n, Z, m) per-ball diagnostics k .. k+m-1."""
        return per_ball_columns(self.diag, self.n_balls, k, m)

    @property
    def pocket_force(self):
        return self.per_ball_vector(R.DG_POCKET_F)

    @property
    def pocket_force_local(self):
        """Flexible cage: pocket forces in the pocket frames [axial, radial, circumferential]."""
        return self.per_ball_vector(R.DG_POCKET_FLOCAL)

    def d(self, k, m=1):
        return self.diag[:, k] if m == 1 else self.diag[:, k:k + m]


def per_ball_columns(diag, n_balls: int, k: int, m: int = 3) -> np.ndarray:
    """(n, n_balls, m) per-ball diagnostics k .. k+m-1 of a diagnostics history."""
    idx = R.DG_GLOBAL + R.DG_BALL_SIZE * np.arange(n_balls)[:, None] + k + np.arange(m)
    return diag[:, idx]


def write_results(res: Results, out_dir: Path, case=None):
    """DIR/run.h5 (time histories) and DIR/summary.json (metrics + run record)."""
    import h5py

    with atomic_path(out_dir / "run.h5") as tmp, h5py.File(tmp, "w") as f:
        f.attrs["schema_version"] = SCHEMA_VERSION
        f.attrs["case"] = res.case_name
        f.attrs["units"] = "SI (m, s, kg, N, N m, rad, rad/s, W)"
        f.attrs["cage"] = "flexible" if res.model.n_modes else "rigid"
        f.attrs["n_modal_coordinates"] = res.model.n_modes
        for k, v in res.stats.items():
            f.attrs[k] = v
        f.attrs["start"] = json.dumps(res.start)
        if case is not None:
            f.attrs["config_digest"] = case.digest("bearing", "cage", "materials", "operating",
                                                   "lubricant", "simulation")
        f["time"] = res.t
        f["state"] = res.Y
        f["state"].attrs["layout"] = "cagebench.dynamics.state (docs/dynamics.md)"
        g = f.create_group("inner_ring")
        g["position"] = res.ring_position
        g["tilt"] = res.ring_tilt
        g["velocity"] = res.ring_velocity
        g["spin_angle"] = res.Y[:, ANGLES]
        g["speed"] = res.d(R.DG_SPEED_INNER)
        g["friction_torque"] = -res.d(R.DG_TORQUE_INNER)
        g["external_force"] = res.d(R.DG_FEXT, 3)
        g["external_moment"] = res.d(R.DG_MEXT, 2)
        g = f.create_group("outer_ring")
        g["speed"] = res.d(R.DG_SPEED_OUTER)
        g["spin_angle"] = res.Y[:, ANGLES + 1]
        g["contact_torque"] = res.d(R.DG_TORQUE_OUTER)
        g = f.create_group("balls")
        g["position"] = res.ball_position
        g["velocity"] = res.ball_velocity
        g["omega"] = res.ball_omega
        g["inner_load"] = res.per_ball(R.DG_QI)
        g["outer_load"] = res.per_ball(R.DG_QO)
        g["inner_contact_angle"] = res.per_ball(R.DG_ALPHA_I)
        g["outer_contact_angle"] = res.per_ball(R.DG_ALPHA_O)
        f.attrs["rows"] = res.model.n_rows
        for r in range(res.model.n_rows):
            rr = res.for_row(r)
            g = f.create_group("cage" if r == 0 else f"cage_{r + 1}")
            g["position"] = rr.cage_position
            g["angles"] = rr.cage_angles
            g["velocity"] = rr.cage_velocity
            g["omega"] = rr.cage_omega
            if res.model.n_modes:
                n, mo = res.model.n_modes, modal_offset(res.model.n_balls, res.model.n_rows)
                g["modal_coordinates"] = res.Y[:, mo:mo + n]
                g["modal_velocities"] = res.Y[:, mo + n:mo + 2 * n]
                g["modal_coordinates"].attrs["basis"] = "retained coordinates of flexbody.h5"
        g = f.create_group("pockets")
        g["force"] = res.pocket_force
        g["normal_force"] = res.per_ball(R.DG_POCKET_FN)
        g["sliding_speed"] = res.per_ball(R.DG_POCKET_SLIDE)
        if res.model.n_modes:
            g["force_local"] = res.pocket_force_local
            g["force_local"].attrs["components"] = "axial, radial, circumferential (pocket frame)"
            g["wall_displacement"] = res.per_ball(R.DG_POCKET_WALL)
            g["offset_octant"] = res.per_ball_vector(R.DG_POCKET_SIDES)
            f["newton_iterations"] = res.d(R.DG_FLEX_NEWTON)
        for r in range(res.model.n_rows):
            o = 0 if r == 0 else R.DG_LAND_ROW2
            g = f.create_group("guide_land" if r == 0 else f"guide_land_{r + 1}")
            g["force"] = res.d(o + R.DG_LAND_FY, 2)
            g["torque"] = res.d(o + R.DG_LAND_TORQUE)
            g["solid_force"] = res.d(o + R.DG_LAND_SOLID)
            g["min_film"] = res.d(o + R.DG_LAND_HMIN)
        g = f.create_group("power")
        g["race_traction"] = res.d(R.DG_RACE_POWER)
        g["pocket_friction"] = res.d(R.DG_POCKET_POWER)
        f["accumulators"] = res.accumulators
        f["accumulators"].attrs["columns"] = "pocket_pv, land_pv, race_energy, pocket_energy"
    write_text(out_dir / "summary.json", json.dumps(
        dict(case=res.case_name, **res.summary, start=res.start.get("start"),
             status=res.stats.get("status"), t_reached_s=res.stats.get("t_reached")),
        indent=2, default=float))


def read_run(path) -> dict:
    """run.h5 -> nested dict of numpy arrays (attrs under '_attrs')."""
    import h5py

    out = {}
    with h5py.File(path, "r") as f:
        out["_attrs"] = dict(f.attrs)

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
        f.visititems(visit)
    return out
