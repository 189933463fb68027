"""Reduced flexible cage body (PHYSICS §6–7): modes, pocket attachment modes, centrifugal
mode, stress shapes, rotating-frame modal matrices; written to flexbody.h5.

    from cagebench.flexbody import build_flexbody, read_flexbody
    body, summary = build_flexbody(case, "out/")          # mesh -> FE -> reduced body -> files
    body = read_flexbody("out/flexbody.h5").scaled(case.materials.cage.youngs_modulus(80.0), 80.0)
    q = body.static_coordinates(loads, omega)             # (Z, 6) patch loads, rad/s
    body.von_mises(q).max(), body.pocket_displacements(q)

Schema and modelling choices: docs/flexbody.md.
"""
from .body import REGION_NAMES, FlexBody
from .interface import DIRECTIONS, direction_index, pocket_loads
from .io import read_flexbody, write_flexbody, write_modes_vtu
from .model import FullModel, InertiaReliefSolver, assemble_full_model
from .pipeline import build_flexbody, static_case
from .reduction import reduce
from .temperature import flexbody_at_temperature

__all__ = ["FlexBody", "REGION_NAMES", "DIRECTIONS", "direction_index", "pocket_loads",
           "read_flexbody", "write_flexbody", "write_modes_vtu", "FullModel", "InertiaReliefSolver",
           "assemble_full_model", "build_flexbody", "static_case", "reduce", "flexbody_at_temperature"]
