"""Small curved P2 meshes for the flexible-body tests (gmsh OpenCASCADE, no high-order
optimisation so they mesh in about a second).

- ``square_ring``: slender ring of square section about X (metres), for thin-ring theory.
- ``pocketed_ring``: a crude crown-cage stand-in in mm, an annulus with Z spherical
  pockets open to +x, physical groups ``cage`` and ``pocket_01`` ... (written as .msh).
"""
from __future__ import annotations

import math
from pathlib import Path

from ..mesh.crown import gmsh_session as _session


def _mesh(gmsh, size):
    opt = gmsh.option.setNumber
    opt("Mesh.MeshSizeMax", size)
    opt("Mesh.MeshSizeMin", size / 4)
    opt("Mesh.MeshSizeFromCurvature", 0)
    opt("Mesh.ElementOrder", 2)
    opt("Mesh.SecondOrderLinear", 0)
    opt("Mesh.HighOrderOptimize", 0)
    opt("General.NumThreads", 1)
    gmsh.model.mesh.generate(3)


def _annulus(occ, x0, length, r_in, r_out):
    outer = occ.addCylinder(x0, 0, 0, length, 0, 0, r_out)
    inner = occ.addCylinder(x0, 0, 0, length, 0, 0, r_in)
    out, _ = occ.cut([(3, outer)], [(3, inner)])
    return out


def square_ring(radius: float = 0.05, section: float = 0.003, size: float = 0.003):
    """FEMesh (m) of a ring of mean radius ``radius`` and square ``section`` about X."""
    from cagebench.fe.mesh_io import from_gmsh_model

    with _session("square_ring") as gmsh:
        vol = _annulus(gmsh.model.occ, -section / 2, section, radius - section / 2, radius + section / 2)
        gmsh.model.occ.synchronize()
        gmsh.model.addPhysicalGroup(3, [t for _, t in vol], name="cage")
        _mesh(gmsh, size)
        return from_gmsh_model(gmsh, scale=1.0)


def pocketed_ring(path, n_pockets: int = 5, pitch_radius: float = 30.0, pocket_radius: float = 4.4,
                  bore_radius: float = 27.0, outer_radius: float = 33.0, x_back: float = -6.5,
                  x_front: float = 2.0, size: float = 2.0) -> Path:
    """Write a crown-cage stand-in (mm) to ``path`` (.msh 4.1): groups cage, pocket_jj."""
    path = Path(path)
    with _session("pocketed_ring") as gmsh:
        occ = gmsh.model.occ
        ring = _annulus(occ, x_back, x_front - x_back, bore_radius, outer_radius)
        spheres = []
        for j in range(n_pockets):
            th = 2 * math.pi * j / n_pockets
            spheres.append((3, occ.addSphere(0, pitch_radius * math.cos(th), pitch_radius * math.sin(th),
                                             pocket_radius)))
        out, _ = occ.cut(ring, spheres)
        occ.synchronize()
        vol = [t for _, t in out]
        gmsh.model.addPhysicalGroup(3, vol, name="cage")
        faces = {j: [] for j in range(n_pockets)}
        for _, tag in gmsh.model.getBoundary(out, oriented=False, combined=True):
            if gmsh.model.getType(2, tag) != "Sphere":
                continue
            c = occ.getCenterOfMass(2, tag)
            j = round((math.atan2(c[2], c[1]) % (2 * math.pi)) / (2 * math.pi / n_pockets)) % n_pockets
            faces[j].append(tag)
        for j, tags in faces.items():
            gmsh.model.addPhysicalGroup(2, tags, name=f"pocket_{j + 1:02d}")
        _mesh(gmsh, size)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        path.parent.mkdir(parents=True, exist_ok=True)
        gmsh.write(str(path))
    return path
