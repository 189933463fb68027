"""Shared test helpers: the stored CalculiX (independent solver) reference results."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

CCX_REFERENCE = Path(__file__).parent / "reference" / "ccx_crosscheck.json"


def _fingerprint(mesh) -> dict:
    return {"n_nodes": int(mesh.doflocs.shape[1]), "n_elements": int(mesh.t.shape[1]),
            "coordinate_sum_m": round(float(np.abs(mesh.doflocs).sum()), 6)}


@pytest.fixture(scope="session")
def ccx_reference():
    """ccx_reference(name, mesh) -> (CalculiX C3D10 results of case ``name`` from
    benchmarks/ccx_crosscheck.py, same_mesh). same_mesh: the mesh this run built is the
    one ccx solved (counts and coordinate checksum agree); if not (another gmsh
    version), tests compare at a discretisation tolerance instead of solver round-off."""
    data = json.loads(CCX_REFERENCE.read_text())

    def lookup(name, mesh):
        ref = data[name]
        same = all(abs(ref[k] - v) <= 1e-6 * max(1.0, abs(v))
                   for k, v in _fingerprint(mesh).items())
        return ref, same

    return lookup
