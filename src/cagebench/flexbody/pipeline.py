"""Case -> mesh -> full FE model -> reduced flexible body -> flexbody.h5 (+ modes.vtu, modes.json)."""
from __future__ import annotations

import resource
import time
from pathlib import Path

import numpy as np

from .model import assemble_full_model
from .reduction import DAMPING_RATIO, FREQUENCY_LIMIT_HZ, N_MODES, reduce

MM = 1e-3


def peak_rss_mb() -> float:
    """Peak resident memory of this process (resource.getrusage, Linux kB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def mesh_file(mesh_dir) -> Path:
    """The cage.msh of a mesh directory (or a .msh file itself); ConfigError keyed --mesh."""
    from cagebench.config import ConfigError

    path = Path(mesh_dir) / "cage.msh" if Path(mesh_dir).is_dir() else Path(mesh_dir)
    if not path.is_file():
        raise ConfigError("--mesh", str(mesh_dir), "a mesh directory holding cage.msh, or a .msh file")
    return path


def case_mesh(case, mesh_dir=None, progress=False):
    """(msh path, CrownGeometry or None) from a mesh directory or the mesher's cache."""
    if mesh_dir is not None:
        path = mesh_file(mesh_dir)
        try:
            from cagebench.mesh import load_geometry
            geometry = load_geometry(path.parent)
        except Exception:
            geometry = None
        return path, geometry
    from cagebench.mesh import mesh_case

    result = mesh_case(case, progress=progress)
    return result.msh_path, result.geometry


def cached_flexbody(case, progress: bool = False, cache_dir=None):
    """The case's FlexBody at the reference temperature, from the mesher's cache.

    The body is stored next to its cached mesh as ``flexbody-<key>.h5``, the key a hash of
    what it depends on beyond the mesh (the cage material, the basis defaults, the code
    version): the first call builds it (~20 s at the production mesh), later ones read it
    (~1 s). ``cache_dir``: the mesher's cache directory (default ./meshes).
    Returns (FlexBody, path)."""
    import hashlib
    import json

    from cagebench import __version__
    from cagebench.mesh import mesh_case

    from .io import read_flexbody, write_flexbody

    mesh = mesh_case(case, progress=progress, cache_dir=cache_dir)
    raw = case.raw.get("materials", {}).get("cage", {})
    key = hashlib.sha256(json.dumps(dict(material=raw, n_modes=N_MODES, limit=FREQUENCY_LIMIT_HZ,
                                         damping=DAMPING_RATIO, version=__version__),
                                    sort_keys=True, default=str).encode()).hexdigest()[:12]
    path = mesh.directory / f"flexbody-{key}.h5"
    if path.is_file():
        try:
            return read_flexbody(path), path
        except (OSError, ValueError, KeyError):
            pass                                   # unreadable: rebuild over it
    body, _ = build_flexbody(case, mesh_dir=mesh.directory, progress=progress, write_vtu=False)
    write_flexbody(body, path, material=case.materials.cage)      # atomic
    return body, path


def surface_regions(geometry, nodes_m, surface):
    if geometry is None:
        return None
    return geometry.classify_region(nodes_m[surface] / MM)


def full_model_of_case(case, mesh_dir=None, temperature_c=None, progress=False):
    """(FullModel at E(T), ν(T) of the cage material, CrownGeometry, msh path)."""
    mat = case.materials.cage
    T = mat.reference_temperature_c if temperature_c is None else temperature_c
    path, geometry = case_mesh(case, mesh_dir, progress)
    from cagebench.fe.mesh_io import read_gmsh

    try:
        femesh = read_gmsh(path)
    except Exception as e:          # gmsh raises bare Exceptions; a given mesh may be anything
        if mesh_dir is None:
            raise
        from cagebench.config import ConfigError
        why = " ".join(str(e).split())
        raise ConfigError("--mesh", str(mesh_dir), f"a second-order Gmsh mesh of the cage ({why})") from None
    model = assemble_full_model(femesh, mat.youngs_modulus(T), mat.poisson_ratio(T), mat.density,
                                mesh_path=path)
    return model, geometry, path


def build_flexbody(case, out_dir=None, n_modes: int = N_MODES, temperature_c=None, mesh_dir=None,
                   frequency_limit_hz: float = FREQUENCY_LIMIT_HZ,
                   damping_ratio: float = DAMPING_RATIO, progress: bool = False, write_vtu=True):
    """Build the reduced body of ``case`` and (if ``out_dir``) write its files.

    The FE solve is done at the reference temperature (first row of the E(T) table) and
    scaled to ``temperature_c``; if ν varies with T it is done at T directly.
    Returns (FlexBody, summary dict).
    """
    from tqdm import tqdm

    from .io import modes_summary, write_flexbody, write_json, write_modes_vtu
    from .temperature import flexbody_at_temperature

    t0 = time.perf_counter()
    mat = case.materials.cage
    if temperature_c is not None:
        mat.youngs_modulus(temperature_c)                 # ConfigError outside the table
    T_fe = temperature_c if (mat.poisson_varies and temperature_c is not None) else None
    bar = tqdm(total=6, desc="flexbody", unit="step", disable=not progress, leave=False)
    bar.set_description("mesh and assembly")
    try:
        model, geometry, path = full_model_of_case(case, mesh_dir, T_fe, progress=False)
    except BaseException:
        bar.close()                 # clear the bar's line: the error is then one clean line
        raise
    bar.update(1)
    regions = surface_regions(geometry, model.basis.mesh.doflocs.T, model.surface)
    T_body = mat.reference_temperature_c if T_fe is None else T_fe
    body = reduce(model, n_modes, frequency_limit_hz, damping_ratio, surface_regions=regions,
                  temperature_c=T_body, youngs_modulus_ref=mat.youngs_modulus_ref, progress=bar)
    model.free_memory()
    del model
    body.attrs["mesh_content_hash"] = _mesher_hash(path)
    if temperature_c is not None and T_fe is None:
        body = flexbody_at_temperature(body, mat, temperature_c)
    summary = None
    if out_dir is not None:
        bar.set_description("writing")
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        write_flexbody(body, out / "flexbody.h5", material=mat)
        if write_vtu:
            write_modes_vtu(body, out / "modes.vtu", n_modes=len(body.normal_mode_frequencies_hz))
        summary = modes_summary(body, elapsed_s=round(time.perf_counter() - t0, 3),
                                peak_rss_mb=round(peak_rss_mb(), 1), mesh=str(path),
                                case=case.name)
        write_json(summary, out / "modes.json")
        bar.update(1)
    bar.close()
    if summary is None:
        summary = modes_summary(body, elapsed_s=round(time.perf_counter() - t0, 3),
                                peak_rss_mb=round(peak_rss_mb(), 1), mesh=str(path), case=case.name)
    return body, summary


def static_case(case, speed_rpm: float, pocket_loads=(), out_dir=None, mesh_dir=None,
                n_modes: int = N_MODES, temperature_c=None, progress: bool = False):
    """Full vs reduced static solve for ``case``: centrifugal load at the cage speed
    ``speed_rpm`` plus ball loads [(pocket, direction index, N)]; writes static.vtu/json."""
    from tqdm import tqdm

    from .io import write_json
    from .static import RPM, compare, patch_loads, write_static_vtu

    t0 = time.perf_counter()
    mat = case.materials.cage
    bar = tqdm(total=6, desc="static", unit="step", disable=not progress, leave=False)
    try:
        model, geometry, path = full_model_of_case(case, mesh_dir, temperature_c, progress=False)
    except BaseException:
        bar.close()                 # clear the bar's line: the error is then one clean line
        raise
    n_pockets = len(model.interfaces["names"])
    outside = [j for j, _, _ in pocket_loads if not 1 <= j <= n_pockets]
    if outside:                     # a given mesh may have fewer pockets than the bearing has balls
        from cagebench.config import ConfigError
        bar.close()
        raise ConfigError("--pocket-load", f"pocket {outside[0]}", f"POCKET in 1..{n_pockets} "
                                                                  f"(the pockets of the mesh {path})")
    bar.update(1)
    regions = surface_regions(geometry, model.basis.mesh.doflocs.T, model.surface)
    body = reduce(model, n_modes, surface_regions=regions, temperature_c=temperature_c,
                  youngs_modulus_ref=mat.youngs_modulus_ref, progress=bar)
    loads = patch_loads(body.n_pockets, pocket_loads)
    bar.set_description("full static solve")
    result = compare(model, body, speed_rpm * RPM, loads)
    bar.update(1)
    full = result.pop("_full")
    result.pop("_reduced")
    result.update({"speed_rpm": speed_rpm, "pocket_loads": [list(p) for p in pocket_loads],
                   "temperature_c": mat.reference_temperature_c if temperature_c is None else temperature_c,
                   "n_dof": model.n_dof, "elapsed_s": round(time.perf_counter() - t0, 3),
                   "peak_rss_mb": round(peak_rss_mb(), 1), "mesh": str(path),
                   "full_claw_tip_max_radial_um": _claw_tip_radial(model, full["u"])})
    model.free_memory()
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        write_static_vtu(body, full, out / "static.vtu")
        write_json(result, out / "static.json")
    bar.close()
    return result


def _mesher_hash(msh_path):
    """The mesher's content hash (mesh.json next to cage.msh), or None."""
    import json

    try:
        return json.loads((Path(msh_path).parent / "mesh.json").read_text()).get("content_hash")
    except (OSError, ValueError):
        return None


def _claw_tip_radial(model, u):
    """Largest radial elastic displacement of the claw-tip nodes (µm; PHYSICS §7), if grouped."""
    nodes = model.femesh.node_groups.get("claw_tips")
    if nodes is None or not len(nodes):
        return None
    from .body import radial_directions

    er = radial_directions(model.basis.mesh.doflocs[:, nodes].T)
    return float(1e6 * np.abs((u.reshape(-1, 3)[nodes] * er).sum(axis=1)).max())
