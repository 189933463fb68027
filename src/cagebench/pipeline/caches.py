"""Content-addressed caches of the stage products: the cage mesh (meshes/<content hash>/)
and the reduced flexible body stored next to it.

    mesh = cached_mesh(case)                 # CageMesh, meshed on first use
    body, path = cached_flexbody(case)       # FlexBody at the reference temperature
"""
from __future__ import annotations


def cached_mesh(case, progress: bool = False, cache_dir=None, **options):
    """The case's CageMesh from the mesher's content-hash cache (``cache_dir``, default
    ./meshes or $CAGEBENCH_MESH_CACHE): meshed on the first call, reused afterwards.
    ``options``: further keywords of cagebench.mesh.mesh_case (size_mm, order, force, ...)."""
    from cagebench.mesh import mesh_case

    return mesh_case(case, progress=progress, cache_dir=cache_dir, **options)


def body_temperature(case) -> float:
    """The temperature (°C) the case's cached body is built at: the cage material's
    reference temperature, where each run scales the body to its own E(T); or, if ν varies
    with temperature (the basis itself changes, flexbody.temperature), the operating one."""
    mat = case.materials.cage
    return case.operating.temperature_c if mat.poisson_varies else mat.reference_temperature_c


def flexbody_key(case) -> str:
    """What the cached body depends on beyond its mesh (12 hex digits of a sha256): the
    cage material at ``body_temperature`` — E and ν there, that temperature — the density,
    the basis defaults and the model version of the flexible-body stage (core.provenance:
    mesher, FE, reduction). Not the operating point: with ν constant each run scales the
    body from E_ref to its own E(T) (docs/model.md §8), so points differing in speed,
    temperature, the rest of the E(T) table or the allowable stress share one body; with
    ν(T) each operating temperature has its own."""
    from cagebench.core.provenance import digest, model_version
    from cagebench.flexbody.reduction import DAMPING_RATIO, FREQUENCY_LIMIT_HZ, N_MODES

    mat = case.materials.cage
    T = body_temperature(case)
    return digest(dict(youngs_modulus=mat.youngs_modulus(T), temperature_c=T,
                       poisson_ratio=mat.poisson_ratio(T), density=mat.density,
                       n_modes=N_MODES, limit=FREQUENCY_LIMIT_HZ, damping=DAMPING_RATIO,
                       model=model_version("flexbody")))[:12]


def body_key(case) -> str:
    """Which cached body a case runs with: its mesh's content hash and ``flexbody_key``
    (cases with equal keys share one flexbody.h5)."""
    from cagebench.mesh import mesh_hash

    return f"{mesh_hash(case)}-{flexbody_key(case)}"


def cached_flexbody(case, progress: bool = False, cache_dir=None):
    """The case's FlexBody at ``body_temperature`` (the reference temperature unless ν
    varies with T), from the mesher's cache.

    The body is stored next to its cached mesh as ``flexbody-<key>.h5`` (``flexbody_key``):
    the first call builds it (~30 s at the production mesh, 292 k DOF), later ones read it
    (~0.2 s).
    ``cache_dir``: the mesher's cache directory (default ./meshes).
    Returns (FlexBody, path)."""
    from cagebench.flexbody.io import read_flexbody, write_flexbody
    from cagebench.flexbody.pipeline import build_flexbody

    mesh = cached_mesh(case, progress=progress, cache_dir=cache_dir)
    path = mesh.directory / f"flexbody-{flexbody_key(case)}.h5"
    if path.is_file():
        try:
            return read_flexbody(path), path
        except Exception:                          # unreadable or corrupt: rebuild over it
            pass
    mat = case.materials.cage
    body, _ = build_flexbody(mesh, material=mat, name=case.name, progress=progress, write_vtu=False,
                             temperature_c=body_temperature(case) if mat.poisson_varies else None)
    write_flexbody(body, path, material=case.materials.cage, case=case)      # atomic
    return body, path
