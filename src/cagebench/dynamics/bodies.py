"""Bodies of the bearing model and their parameters, packed for the compiled RHS.

`build_model(case)` turns a validated Case into a `Model`: a float parameter vector
`p`, an integer vector `ip` (indices below), the programme tables and the masses.
Geometry (PHYSICS.md §1-2, docs/dynamics.md): groove curvature centres sit at fixed
points of the ring frames; the inner ring has 5 free DOF, the outer ring is fixed in
space and spins at its programme speed.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from . import programmes as prog
from .hertz import HUNT_CROSSLEY, LINEAR, effective_modulus
from .quasistatic import groove_centres  # one definition of the groove geometry
from .thermal import clearances
from .state import state_size

# ---- float parameters p[...]
P_D = 0              # ball diameter
P_DM = 1             # pitch diameter
P_M_BALL = 2
P_J_BALL = 3         # m D^2 / 10
P_FI = 4
P_FO = 5
P_RIC = 6            # inner groove curvature centre: radius in the ring frame
P_XIC = 7            #   and axial position
P_ROC = 8            # outer groove curvature centre
P_XOC = 9
P_EI = 10            # E' ball / inner ring
P_EO = 11            # E' ball / outer ring
P_RACE_DAMP = 12
P_M_RING = 13
P_IX_RING = 14
P_IT_RING = 15
P_M_CAGE = 16
P_IX_CAGE = 17
P_IT_CAGE = 18
P_R_POCKET = 19      # radius of the pocket-centre circle (d_m / 2)
P_GAP = 20           # radial pocket gap g = R_pocket - D/2
P_KC = 21
P_KN = 22
P_CBC = 23
P_MU_BC = 24
P_VREG_BC = 25
P_LAND_R = 26
P_LAND_L = 27
P_LAND_C = 28
P_ETA = 29           # oil viscosity at the operating temperature
P_K_SOLID = 30
P_MU_CL = 31
P_H_CONTACT = 32
P_C_SOLID = 33
P_VREG_CL = 34
P_GX = 35            # gravity vector (3)
P_ROT_PHASE = 38
P_CONTACT_RADIUS_I = 39   # deformed-surface radius for the strip method
P_CONTACT_RADIUS_O = 40
P_TRACTION = 41      # 6 traction parameters of the ball–inner race contacts
P_ROW_X = 47         # axial position of row r's pitch plane (2)
P_ROW_SIGN = 49      # +1: the row carries a +X thrust of the shaft, -1: mirrored (2)
P_ROW_SHIFT = 51     # axial shift of row r's inner groove centres on the shaft (preload) (2)
P_TRACTION_OUTER = 53  # 6 traction parameters of the ball–outer race contacts
P_POCKET_X = 59      # axial position of the pocket-centre plane from the cage mass centre
P_LINEAR = 60        # start of an n x n matrix for the analytic test ODE (KIND_LINEAR)
N_P = 60
P_FLEX = N_P         # start of the flexible-cage block (flexcage.layout) when IP_FLEX

# ---- integer parameters ip[...]
IP_KIND = 0          # KIND_BEARING or KIND_LINEAR (integrator tests)
IP_Z = 1
IP_NMODES = 2
IP_RING_FREE = 3     # bit mask over x, y, z, theta_y, theta_z
IP_CAGE_ON = 4       # 0: no cage (balls only), 1: rigid cage
IP_GUIDANCE = 5      # -1 ball guided, 0 outer land, 1 inner land
IP_TRACTION = 6      # traction model id of the inner race contacts; -1 = all traction off
IP_NSTRIPS = 7
IP_RACE_DAMP_MODEL = 8
IP_NLIN = 9          # size of the analytic test system
IP_ROWS = 10         # rows on the shaft: 1, or 2 for a pair
IP_TRACTION_OUTER = 11  # traction model id of the outer race contacts
IP_FLEX = 12         # 1: the cage is the reduced flexible body of p[P_FLEX:] (IP_NMODES retained)
N_IP = 13

KIND_BEARING = 0
KIND_LINEAR = 1
ALL_FREE = 0b11111


@dataclass
class Model:
    """Everything the compiled RHS needs, plus the bookkeeping around it."""
    p: np.ndarray
    ip: np.ndarray
    tab: np.ndarray
    rows: np.ndarray
    n_balls: int                                 # per row
    n_modes: int = 0
    info: dict = field(default_factory=dict)     # masses, geometry, for docs and metrics
    n_rows: int = 1

    @property
    def size(self) -> int:
        return state_size(self.n_balls, self.n_modes, self.n_rows)

    def programme(self, channel: int, t: float) -> float:
        return float(prog.programme_value(self.tab, self.rows, channel, t))


ROW_SIGNS = {"single": (1.0,), "back-to-back": (1.0, -1.0), "face-to-face": (-1.0, 1.0),
             "tandem": (1.0, 1.0)}


def rows_of(bearing):
    """(axial positions, signs) of the rows: row 0 at -spacing/2, row 1 at +spacing/2.
    Back-to-back: contact lines open outwards (apexes outside the pair)."""
    signs = ROW_SIGNS[bearing.arrangement]
    if len(signs) == 1:
        return (0.0,), signs
    h = 0.5 * bearing.pair_spacing
    return (-h, h), signs


def preload_shift(case) -> float:
    """Axial approach x_p of one row under the preload alone (quasi-static): the inner
    groove centres of row r sit s_r x_p further along the shaft (rigid preload)."""
    from .quasistatic import quasi_static_for

    Fp = case.operating.preload
    if Fp <= 0.0:
        return 0.0
    mat, T = case.materials, case.operating.temperature_c
    qs = quasi_static_for(case.bearing, mat.balls.youngs_modulus(T), mat.balls.poisson_ratio(T),
                          mat.rings.youngs_modulus(T), mat.rings.poisson_ratio(T), Fa=Fp)
    return float(qs.displacement[0])


def ring_free_mask(held) -> int:
    """Bit mask of the free inner-ring DOFs (x, y, z, theta_y, theta_z)."""
    mask = ALL_FREE
    if "axial" in held:
        mask &= ~0b00001
    if "tilt" in held:
        mask &= ~0b11000
    return mask


def cage_section(case):
    """Axial length, volume and mass-centre position of the cage.

    Crown cage: the exact volume and centre of the solid (OpenCASCADE, docs/geometry.md),
    the length from the back face to the claw tips; the centre lies behind the pocket-
    centre plane (x_cm < 0: the back ring is the heavy side). Window cage (not modelled
    as a solid yet): an annulus less Z spheres cut by the radial slab,
    π(R_p² t − t³/12) each, symmetric about the pocket plane (x_cm = 0).
    """
    b, c = case.bearing, case.cage
    if c.type == "crown":
        from ..mesh.feasibility import crown_geometry

        g = crown_geometry(case)
        volume, centre = _crown_mass_properties(g)
        return (g.claw_length - g.x_back) * 1e-3, volume * 1e-9, centre[0] * 1e-3
    Rp = c.pocket_radius(b.ball_diameter)
    ri, ro = 0.5 * c.bore, 0.5 * c.outer_diameter
    t = ro - ri
    v_ring = math.pi * (ro * ro - ri * ri) * c.width
    v_pocket = math.pi * (Rp * Rp * t - t ** 3 / 12.0)    # sphere cut by a radial slab
    return c.width, max(v_ring - b.n_balls * v_pocket, 0.2 * v_ring), 0.0


@functools.lru_cache(maxsize=64)
def _crown_mass_properties(geometry):
    from ..mesh.crown import cad_mass_properties

    return cad_mass_properties(geometry)


def _race_damping(lub):
    if lub.race_damping == "hunt-crossley":
        return HUNT_CROSSLEY, lub.race_damping_value
    if lub.race_damping == "linear":
        return LINEAR, lub.race_damping_value
    return HUNT_CROSSLEY, 0.0


def traction_vector(traction):
    """(model id or -1, params[6]) for a config Traction."""
    from .traction import traction_params

    if traction.model == "none":
        return -1, np.zeros(6)
    return traction_params(traction.model, **traction.coefficients)


def build_model(case, rigid_cage=True, gravity=None, flexbody=None) -> Model:
    """Model of `case` (a validated Case) with a rigid cage, or with the reduced flexible
    cage ``flexbody`` (a FlexBody at the operating temperature, flexcage.py)."""
    from .pocket import ball_in_concave_sphere_Kn
    from .traction import deformed_surface_radius

    b, c, mat, op, lub, sim = (case.bearing, case.cage, case.materials, case.operating,
                               case.lubricant, case.simulation)
    T = op.temperature_c
    D, dm, Z = b.ball_diameter, b.pitch_diameter, b.n_balls
    p = np.zeros(N_P)
    ip = np.zeros(N_IP, dtype=np.int64)
    p[P_D], p[P_DM] = D, dm
    m_ball = mat.balls.density * math.pi * D ** 3 / 6.0
    p[P_M_BALL], p[P_J_BALL] = m_ball, m_ball * D * D / 10.0      # solid sphere, PHYSICS.md §1
    p[P_FI], p[P_FO] = b.inner_groove_curvature, b.outer_groove_curvature
    p[P_RIC], p[P_XIC], p[P_ROC], p[P_XOC] = groove_centres(
        D, b.inner_groove_curvature, b.outer_groove_curvature, dm, b.free_contact_angle,
        b.radial_clearance, b.type == "deep-groove")
    Eb, nub = mat.balls.youngs_modulus(T), mat.balls.poisson_ratio(T)
    Er, nur = mat.rings.youngs_modulus(T), mat.rings.poisson_ratio(T)
    p[P_EI] = p[P_EO] = effective_modulus(Eb, nub, Er, nur)
    model_id, p[P_RACE_DAMP] = _race_damping(lub)
    ip[IP_RACE_DAMP_MODEL] = model_id
    # inner ring: annulus from the bore to the inner land, the ring width
    r1, r2, w = 0.5 * b.bore, 0.5 * b.inner_land_diameter, b.width
    m_ring = mat.rings.density * math.pi * (r2 * r2 - r1 * r1) * w
    p[P_M_RING] = m_ring
    p[P_IX_RING] = 0.5 * m_ring * (r1 * r1 + r2 * r2)
    p[P_IT_RING] = m_ring * (3 * (r1 * r1 + r2 * r2) + w * w) / 12.0
    # cage
    length, volume, x_cm = cage_section(case)
    ri, ro = 0.5 * c.bore, 0.5 * c.outer_diameter
    m_cage = mat.cage.density * volume
    p[P_M_CAGE] = m_cage
    p[P_IX_CAGE] = 0.5 * m_cage * (ri * ri + ro * ro)
    p[P_IT_CAGE] = m_cage * (3 * (ri * ri + ro * ro) + length ** 2) / 12.0
    p[P_POCKET_X] = -x_cm                  # the pockets sit ahead of the mass centre
    hot = clearances(case)                          # PHYSICS.md §8: clearances at T
    p[P_R_POCKET], p[P_GAP] = hot.pocket_circle_radius, hot.pocket_gap
    p[P_KC] = lub.pocket.film_stiffness
    p[P_KN] = ball_in_concave_sphere_Kn(hot.ball_diameter, hot.pocket_radius, Eb, nub,
                                        mat.cage.youngs_modulus(T), mat.cage.poisson_ratio(T))
    p[P_CBC], p[P_MU_BC], p[P_VREG_BC] = (lub.pocket.damping, lub.pocket.friction,
                                          lub.pocket.regularisation_speed)
    # guide land (docs/dynamics.md: land width = min(cage length, (B - D)/2))
    guidance = {"outer-land": 0, "inner-land": 1, "ball": -1}[c.guidance]
    ip[IP_GUIDANCE] = guidance
    if guidance >= 0:
        p[P_LAND_R] = hot.land_radius
        p[P_LAND_L] = min(length, 0.5 * (b.width - D))
        p[P_LAND_C] = hot.land_clearance
    if lub.vogel is not None:
        from .lubricant import vogel_viscosity
        p[P_ETA] = vogel_viscosity(T, *lub.vogel)
    else:
        p[P_ETA] = lub.viscosity
    p[P_K_SOLID], p[P_MU_CL], p[P_H_CONTACT] = (lub.land.solid_stiffness, lub.land.friction,
                                                lub.land.contact_film)
    p[P_C_SOLID], p[P_VREG_CL] = lub.land.solid_damping, lub.land.regularisation_speed
    g = sim.gravity if gravity is None else gravity
    p[P_GX:P_GX + 3] = 0.0, -g, 0.0
    p[P_ROT_PHASE] = op.rotating_load_phase
    p[P_CONTACT_RADIUS_I] = deformed_surface_radius(D, b.inner_groove_curvature)
    p[P_CONTACT_RADIUS_O] = deformed_surface_radius(D, b.outer_groove_curvature)
    ip[IP_TRACTION], p[P_TRACTION:P_TRACTION + 6] = traction_vector(lub.inner_race_traction)
    ip[IP_TRACTION_OUTER], p[P_TRACTION_OUTER:P_TRACTION_OUTER + 6] = traction_vector(
        lub.outer_race_traction)
    ip[IP_KIND], ip[IP_Z], ip[IP_NMODES] = KIND_BEARING, Z, 0
    ip[IP_RING_FREE] = ring_free_mask(op.inner_ring_held)
    ip[IP_CAGE_ON] = 1 if rigid_cage else 0
    xs, signs = rows_of(b)
    n_rows = len(signs)
    if n_rows == 2:          # a shaft carrying two inner rings at x = -+ spacing/2
        p[P_IT_RING] = 2.0 * p[P_IT_RING] + 2.0 * m_ring * xs[1] ** 2
        p[P_IX_RING] *= 2.0
        p[P_M_RING] = m_ring = 2.0 * m_ring
    ip[IP_ROWS] = n_rows
    x_p = preload_shift(case) if n_rows == 2 else 0.0
    for r in range(n_rows):
        p[P_ROW_X + r], p[P_ROW_SIGN + r] = xs[r], signs[r]
        p[P_ROW_SHIFT + r] = signs[r] * x_p if b.arrangement != "tandem" else 0.0
    ip[IP_NSTRIPS] = sim.n_strips
    tab, rows = prog.pack_programmes(dict(
        inner_speed=op.inner_speed, outer_speed=op.outer_speed, axial_load=op.axial_load,
        radial_load=op.radial_load, moment_y=op.moment_y, moment_z=op.moment,
        rotating_load=op.rotating_load))
    info = dict(ball_mass_kg=m_ball, ring_mass_kg=m_ring, cage_mass_kg=m_cage,
                cage_length_m=length, cage_mass_centre_x_m=x_cm, land_width_m=p[P_LAND_L],
                land_clearance_m=p[P_LAND_C], viscosity_pa_s=p[P_ETA],
                pocket_stiffness_n_m1p5=p[P_KN], pocket_wear_k=lub.pocket.specific_wear_rate,
                land_wear_k=lub.land.specific_wear_rate, rows=n_rows, preload_shift_m=x_p)
    n_q = 0
    if flexbody is not None:
        from . import flexcage

        if n_rows != 1:
            from cagebench.config import ConfigError
            raise ConfigError("bearing.arrangement", b.arrangement, "single (flexible cage)")
        block, n_q = flexcage.pack(flexbody, Z, P_FLEX)
        p = np.concatenate([p, block])
        ip[IP_FLEX], ip[IP_NMODES] = 1, n_q
        info.update(flexbody_mass_kg=flexbody.mass, n_retained=n_q,
                    n_quasi_static=int(flexbody.n_coordinates - n_q),
                    flexbody_temperature_c=flexbody.temperature_c)
    return Model(p, ip, tab, rows, Z, n_q, info, n_rows)


def linear_test_model(A: np.ndarray) -> Model:
    """A model whose RHS is y' = A y (integrator tests against expm(A t))."""
    n = A.shape[0]
    p = np.zeros(N_P + n * n)
    p[P_LINEAR:] = A.ravel()
    ip = np.zeros(N_IP, dtype=np.int64)
    ip[IP_KIND], ip[IP_NLIN] = KIND_LINEAR, n
    tab, rows = prog.pack_programmes({})
    m = Model(p, ip, tab, rows, 0, 0, {})
    m.info["size"] = n
    return m
