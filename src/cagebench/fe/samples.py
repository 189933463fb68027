"""Small curved second-order test meshes built with the gmsh OpenCASCADE kernel.

Used by the FE validation tests and the solver benchmark. Geometry is given in
metres and read with ``scale=1`` (the production cage mesh is in mm, scale 1e-3).
"""
from __future__ import annotations

import math

from ..mesh.crown import gmsh_session as _gmsh_session
from .mesh_io import FEMesh, from_gmsh_model


def _mesh_volume(gmsh, volumes, size: float, optimize: bool = True, threads: int = 1) -> FEMesh:
    gmsh.model.occ.synchronize()
    gmsh.model.addPhysicalGroup(3, volumes, name="cage")
    for i, (dim, tag) in enumerate(gmsh.model.getBoundary([(3, v) for v in volumes],
                                                          oriented=False)):
        gmsh.model.addPhysicalGroup(2, [tag], name=f"surface_{i + 1:02d}")
    gmsh.option.setNumber("Mesh.MeshSizeMax", size)
    gmsh.option.setNumber("Mesh.MeshSizeMin", size / 3)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.ElementOrder", 2)
    gmsh.option.setNumber("Mesh.SecondOrderLinear", 0)   # mid nodes on the CAD surface
    gmsh.option.setNumber("Mesh.HighOrderOptimize", 1 if optimize else 0)
    gmsh.option.setNumber("General.NumThreads", threads)
    gmsh.model.mesh.generate(3)
    return from_gmsh_model(gmsh, scale=1.0)


def sphere(radius: float = 1.0, size: float = 0.4) -> FEMesh:
    """Solid sphere; surface group ``surface_01``."""
    with _gmsh_session("sphere") as gmsh:
        v = gmsh.model.occ.addSphere(0, 0, 0, radius)
        return _mesh_volume(gmsh, [v], size)


def torus(ring_radius: float = 1.0, section_diameter: float = 0.1, size: float = 0.05) -> FEMesh:
    """Torus about the x axis (ring in the y-z plane), circular section."""
    with _gmsh_session("torus") as gmsh:
        v = gmsh.model.occ.addTorus(0, 0, 0, ring_radius, section_diameter / 2,
                                    zAxis=[1, 0, 0])
        return _mesh_volume(gmsh, [v], size)


def annulus(inner_radius: float, outer_radius: float, thickness: float, size: float,
            n_holes: int = 0, hole_radius: float = 0.0) -> FEMesh:
    """Flat annular disc about the x axis (mid-plane x = 0), optional axial through-holes
    on the mean radius (a crude cage-sized benchmark body)."""
    with _gmsh_session("annulus") as gmsh:
        occ = gmsh.model.occ
        outer = occ.addCylinder(-thickness / 2, 0, 0, thickness, 0, 0, outer_radius)
        inner = occ.addCylinder(-thickness / 2, 0, 0, thickness, 0, 0, inner_radius)
        tools = [(3, inner)]
        r_m = 0.5 * (inner_radius + outer_radius)
        for j in range(n_holes):
            th = 2 * math.pi * j / n_holes
            tools.append((3, occ.addCylinder(-thickness, r_m * math.cos(th),
                                             r_m * math.sin(th), 2 * thickness, 0, 0,
                                             hole_radius)))
        out, _ = occ.cut([(3, outer)], tools)
        return _mesh_volume(gmsh, [t for _, t in out], size)


def box(length: float, width: float, height: float, size: float) -> FEMesh:
    """Box [0, L] x [-w/2, w/2] x [-h/2, h/2] (beam along x)."""
    with _gmsh_session("box") as gmsh:
        v = gmsh.model.occ.addBox(0, -width / 2, -height / 2, length, width, height)
        return _mesh_volume(gmsh, [v], size, optimize=False)
