"""Stress of the flexible cage over a bearing run (PHYSICS.md §7).

    report = cage_stress(results, body)            # results of a flexible-cage simulate()

σ(x, t) = Σ_i q_i(t) S_i(x) at the body's surface nodes (float32 products, as the
stress shapes are stored; 1e-7 relative): the retained coordinates are
the integrated ones of the run, the quasi-static ones Λ_r⁻¹(Φ_p,rᵀ F(t) + ω_c(t)² c_r)
from the recorded pocket forces (their octant patch loads, flexcage.octant_patch_loads)
and cage speed. Done in node blocks sized to the number of samples, never as one
(nodes × 6 × samples) array. Reports the maximum von Mises stress over time and space,
where (node, region) and when, the equivalent (elastic) strain σ_vm/E, the claw
deformation (largest radial elastic displacement of the claw tips), the time series of
both maxima and the field of maxima over time (``stress.h5``, ``stress_envelope.vtu``).
"""
from __future__ import annotations

import dataclasses
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

BLOCK_FLOATS = 20_000_000        # per node block: block × 6 × samples float32 (80 MB)


@dataclass
class CageStress:
    t: np.ndarray                      # (n_t,) s
    von_mises_max_t: np.ndarray        # (n_t,) Pa, max over the surface
    claw_radial_max_t: np.ndarray      # (n_t,) m, max |radial elastic displacement| of claw tips
    envelope: np.ndarray               # (n_s,) Pa, max over time at each surface node
    envelope_sample: np.ndarray        # (n_s,) sample index of that maximum
    summary: dict = field(default_factory=dict)
    modal_history: np.ndarray | None = field(default=None, repr=False)   # (n, n_t) q(t)


def modal_history(res, body) -> np.ndarray:
    """(n_coordinates, n_t) modal coordinates of a flexible-cage run."""
    from cagebench.dynamics import rhs as R
    from cagebench.dynamics.flexcage import octant_patch_loads, quasi_static_coordinates
    from cagebench.dynamics.results import per_ball_columns
    from cagebench.dynamics.state import cage_offset, modal_offset

    model = res.model
    Z, n = model.n_balls, model.n_modes
    if n == 0 or n != int(body.retained.sum()):
        raise ValueError("cage_stress: the run has no flexible cage of this body")
    mo = modal_offset(Z, model.n_rows)
    c0 = cage_offset(Z, model.n_rows)
    f_local = per_ball_columns(res.diag, Z, R.DG_POCKET_FLOCAL)      # (n_t, Z, 3)
    sides = per_ball_columns(res.diag, Z, R.DG_POCKET_SIDES)         # offset octant
    Q = np.empty((body.n_coordinates, len(res.t)))
    Q[body.retained] = res.Y[:, mo:mo + n].T
    Q[~body.retained] = quasi_static_coordinates(body, octant_patch_loads(f_local, sides),
                                                 res.Y[:, c0 + 9]).T
    return Q


def cage_stress(res, body, progress=None) -> CageStress:
    """Von Mises stress, equivalent strain and claw deformation of a flexible-cage run.

    Maxima and the envelope are taken over the analysis window of the dynamics metrics
    (t ≥ start + SETTLE_FRACTION (t_end − start): the start-up from the kinematic initial
    state is dropped); the whole-run maximum is reported too (``..._whole_run``)."""
    from cagebench.dynamics.metrics import window_start
    from cagebench.flexbody.body import REGION_NAMES

    Q = modal_history(res, body)
    n_s, n_t = len(body.surface_nodes), Q.shape[1]
    t = np.asarray(res.t)
    w0 = window_start(t)
    env = np.empty(n_s)
    when = np.empty(n_s, dtype=np.int64)
    vm_t = np.zeros(n_t)
    # float32 BLAS, as the shapes are stored: 2.4x faster, 1e-7 relative
    for nodes, vm in body.von_mises_blocks(Q, max(16, BLOCK_FLOATS // (6 * n_t)), np.float32):
        env[nodes], when[nodes] = vm[:, w0:].max(axis=1), w0 + vm[:, w0:].argmax(axis=1)
        np.maximum(vm_t, vm.max(axis=0), out=vm_t)
        if progress is not None:
            progress(nodes.stop / n_s)
    claw_t = claw_tip_radial(body, Q)
    i = int(np.argmax(env))
    k = w0 + int(np.argmax(claw_t[w0:]))
    node = int(body.surface_nodes[i])
    summary = {
        "window_start_s": float(t[w0]),
        "von_mises_max_mpa": float(env[i] / 1e6),
        "von_mises_max_time_s": float(res.t[when[i]]),
        "von_mises_max_region": REGION_NAMES.get(int(body.surface_regions[i]), "unclassified"),
        "von_mises_max_at_mm": (1e3 * body.nodes[node]).round(4).tolist(),
        "equivalent_strain_max_percent": float(100 * env[i] / body.youngs_modulus),
        "claw_deformation_max_um": float(1e6 * claw_t[k]),
        "claw_deformation_max_time_s": float(res.t[k]),
        "von_mises_mean_of_max_mpa": float(vm_t[w0:].mean() / 1e6),
        "von_mises_max_mpa_whole_run": float(vm_t.max() / 1e6),
        "von_mises_max_time_s_whole_run": float(t[int(np.argmax(vm_t))]),
        "claw_deformation_max_um_whole_run": float(1e6 * claw_t.max()),
        "youngs_modulus_mpa": body.youngs_modulus / 1e6,
        "temperature_c": body.temperature_c,
        "n_samples": n_t, "n_surface_nodes": n_s,
    }
    return CageStress(res.t, vm_t, claw_t, env, when, summary, Q)


def claw_tip_radial(body, Q) -> np.ndarray:
    """(n_t,) largest |radial elastic displacement| over the claw-tip surface nodes."""
    tips = body.surface_nodes[body.surface_regions == 3]
    if len(tips) == 0:
        return np.zeros(Q.shape[1])
    from cagebench.flexbody.body import radial_directions

    er = radial_directions(body.nodes[tips])
    shapes = np.einsum("nci,nc->ni", body.mode_shapes[tips].astype(float), er)   # (n_tips, n)
    return np.abs(shapes @ Q).max(axis=0)


def write_stress(stress: CageStress, body, out_dir) -> dict:
    """DIR/stress.h5, DIR/stress_envelope.vtu, DIR/stress.json; returns the file paths."""
    import h5py
    import meshio

    from cagebench.atomic import atomic_path, write_text

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / "stress.h5") as tmp, h5py.File(tmp, "w") as h5:
        h5.attrs["units"] = "SI: s, Pa, m"
        h5.attrs["summary"] = json.dumps(stress.summary)
        h5["time"] = stress.t
        h5["von_mises_max"] = stress.von_mises_max_t
        h5["claw_radial_max"] = stress.claw_radial_max_t
        h5["surface/nodes"] = body.nodes[body.surface_nodes]
        h5["surface/regions"] = body.surface_regions
        h5["surface/von_mises_envelope"] = stress.envelope
        h5["surface/envelope_time"] = stress.t[stress.envelope_sample]
    field_ = np.zeros(len(body.nodes))
    field_[body.surface_nodes] = stress.envelope / 1e6
    t_max = np.zeros(len(body.nodes))
    t_max[body.surface_nodes] = stress.t[stress.envelope_sample]
    mesh = meshio.Mesh(1e3 * body.nodes, [("tetra10", body.elements)],
                       point_data={"von_mises_max_mpa": field_, "time_of_max_s": t_max})
    with atomic_path(out / "stress_envelope.vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    write_text(out / "stress.json", json.dumps(stress.summary, indent=1) + "\n")
    return {"stress_h5": str(out / "stress.h5"), "envelope_vtu": str(out / "stress_envelope.vtu")}


def write_stress_series(stress: CageStress, body, out_dir, n_frames: int = 100) -> Path:
    """DIR/stress_series.xdmf (+ .h5): von Mises on the mesh at ``n_frames`` samples evenly
    spread over the analysis window, for ParaView's time controls (MPa, mm, time in s;
    interior nodes 0: the stress shapes are stored on the surface)."""
    import shutil
    import tempfile

    import meshio

    from cagebench.dynamics.metrics import window_start

    t = np.asarray(stress.t)
    first = window_start(t)
    frames = np.unique(np.linspace(first, len(t) - 1, min(n_frames, len(t) - first)).astype(int))
    vm = np.empty((len(body.surface_nodes), len(frames)))
    for nodes, v in body.von_mises_blocks(stress.modal_history[:, frames], dtype=np.float32):
        vm[nodes] = v / 1e6
    out = Path(out_dir).resolve()
    tmp = Path(tempfile.mkdtemp(prefix=".stress_series-", dir=out))
    cwd = os.getcwd()
    try:
        os.chdir(tmp)                 # meshio writes the .h5 into the working directory
        field_ = np.zeros(len(body.nodes))
        with meshio.xdmf.TimeSeriesWriter("stress_series.xdmf") as w:
            w.write_points_cells(1e3 * body.nodes, [("tetra10", body.elements)])
            for k, i in enumerate(frames):
                field_[body.surface_nodes] = vm[:, k]
                w.write_data(float(t[i]), point_data={"von_mises_mpa": field_.copy()})
        for f in tmp.iterdir():                 # the .h5 first: the .xdmf names it
            if f.suffix == ".h5":
                f.replace(out / f.name)
        (tmp / "stress_series.xdmf").replace(out / "stress_series.xdmf")
    finally:
        os.chdir(cwd)
        shutil.rmtree(tmp, ignore_errors=True)
    return out / "stress_series.xdmf"


def render_envelope(stress: CageStress, body, path, window_size=(1400, 1000)) -> Path:
    """Off-screen PNG of the von Mises envelope (max over time) on the cage surface."""
    import pyvista as pv

    from cagebench.flexbody.render import _surface_grid
    from cagebench.render import save_screenshot

    pv.OFF_SCREEN = True
    surf = _surface_grid(body)
    vals = np.zeros(len(body.nodes))
    vals[body.surface_nodes] = stress.envelope / 1e6
    surf.point_data["von Mises max [MPa]"] = vals[surf.point_data["node"]]
    p = pv.Plotter(off_screen=True, window_size=window_size)
    p.add_mesh(surf, scalars="von Mises max [MPa]", cmap="turbo", smooth_shading=True)
    s = stress.summary
    p.add_text(f"max {s['von_mises_max_mpa']:.1f} MPa ({s['von_mises_max_region']}) at "
               f"t = {1e3 * s['von_mises_max_time_s']:.2f} ms; claw deformation "
               f"{s['claw_deformation_max_um']:.0f} um", font_size=10)
    p.view_vector((1.0, 0.35, 0.55), viewup=(0, 0, 1))
    p.set_background("white")
    return save_screenshot(p, path)


def plot_history(stress: CageStress, res, path) -> Path:
    """PNG: surface maximum of von Mises, claw deformation and the speeds over the run."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cagebench.atomic import atomic_path
    from cagebench.dynamics import rhs as R
    from cagebench.dynamics.state import cage_offset

    t_ms = 1e3 * stress.t
    rpm = 60 / (2 * np.pi)
    c0 = cage_offset(res.model.n_balls, res.model.n_rows)
    fig, ax = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    ax[0].plot(t_ms, stress.von_mises_max_t / 1e6, lw=0.6)
    ax[0].axvline(1e3 * stress.summary["window_start_s"], color="grey", ls="--", lw=0.8)
    ax[0].set_ylabel("von Mises max [MPa]")
    ax[1].plot(t_ms, 1e6 * stress.claw_radial_max_t, lw=0.6, color="C1")
    ax[1].set_ylabel("claw deformation [µm]")
    ax[2].plot(t_ms, rpm * res.d(R.DG_SPEED_INNER), label="inner ring")
    ax[2].plot(t_ms, rpm * res.Y[:, c0 + 9], label="cage", lw=0.8)
    ax[2].set_ylabel("speed [r/min]")
    ax[2].set_xlabel("time [ms]")
    ax[2].legend(loc="best")
    for a in ax:
        a.grid(alpha=0.3)
    s = stress.summary
    ax[0].set_title(f"max {s['von_mises_max_mpa']:.1f} MPa ({s['von_mises_max_region']}) after "
                    f"{1e3 * s['window_start_s']:.0f} ms (dashed: start of the analysis window)",
                    fontsize=9)
    fig.tight_layout()
    with atomic_path(Path(path)) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return Path(path)


def simulate_with_stress(case, out_dir=None, t_end=None, flexbody=None, progress_bar=True,
                         render=True, mesh_dir=None, series=None):
    """Flexible-cage bearing run and its cage stress (the main job of the workbench).

    ``flexbody``: a FlexBody, a flexbody.h5 path, or None for the case's body from the
    mesher's cache (built on first use, ``flexbody.pipeline.cached_flexbody``) or from the
    mesh in ``mesh_dir``. The body is scaled to the
    operating temperature (E(T), PHYSICS §8) and given the modal damping ratio
    ``simulation.modal_damping``. Writes DIR/run.h5, summary.json (with
    ``cage_strength``), stress.h5, stress.json, stress_envelope.vtu, and with ``render``
    stress.png and stress_history.png, with ``series`` (default: as ``render``)
    stress_series.xdmf/.h5 (~40 MB at the production mesh).
    Returns (Results, CageStress).
    """
    from cagebench.dynamics.run import SimulationError, simulate
    from cagebench.flexbody.temperature import flexbody_at_temperature

    T = case.operating.temperature_c
    mat = case.materials.cage
    out = Path(out_dir) if out_dir is not None else None
    if flexbody is None and mesh_dir is None and not mat.poisson_varies:
        from cagebench.flexbody.pipeline import cached_flexbody

        body, _ = cached_flexbody(case, progress=progress_bar)
    elif flexbody is None:
        from cagebench.flexbody.pipeline import build_flexbody

        body, _ = build_flexbody(case, temperature_c=T, mesh_dir=mesh_dir,
                                 progress=progress_bar, write_vtu=False)
    elif isinstance(flexbody, (str, Path)):
        from cagebench.flexbody.io import read_flexbody

        body = read_flexbody(flexbody)
    else:
        body = flexbody
    if body.temperature_c is None or abs(body.temperature_c - T) > 1e-9:
        body = flexbody_at_temperature(body, mat, T)
    zeta = case.simulation.modal_damping                     # ζ of the cage modes (config)
    body = dataclasses.replace(body, damping_ratio=np.full(body.n_coordinates, zeta))
    failure = None
    try:
        res = simulate(case, out, t_end=t_end, rigid_cage=False, flexbody=body,
                       progress_bar=progress_bar)
    except SimulationError as e:            # keep what was computed: stress up to t_reached
        if e.results is None or len(e.results.t) < 2:
            raise
        failure, res = e, e.results
    from tqdm import tqdm

    with tqdm(total=1.0, desc="cage stress", disable=not progress_bar, leave=False,
              bar_format="{l_bar}{bar}| {n:.0%} [{elapsed}<{remaining}]") as bar:
        def progress(fraction):
            bar.n = fraction
            bar.refresh()

        stress = cage_stress(res, body, progress=progress)
    stress.summary.update(verdict(stress.summary, mat, T))
    if failure is not None:
        stress.summary.update(partial=True, t_reached_s=failure.t_reached,
                              failure=failure.what)
    if out is not None:
        write_stress(stress, body, out)
        if (render if series is None else series):
            write_stress_series(stress, body, out)
        _merge_summary(out / "summary.json", stress.summary)
        if render:
            render_envelope(stress, body, out / "stress.png")
            plot_history(stress, res, out / "stress_history.png")
    if failure is not None:
        raise failure
    res.summary["cage_strength"] = stress.summary
    return res, stress


def verdict(summary: dict, material, temperature_c: float) -> dict:
    """Safety factor against the material's allowable stress at T, if the user gave one
    (``materials.cage.allowable_stress_mpa``; cagebench ships no strength data)."""
    allow = material.allowable_stress(temperature_c)
    if allow is None:
        return {"allowable_stress_mpa": None, "safety_factor": None,
                "verdict": "no allowable stress given (materials.cage.allowable_stress_mpa)"}
    sf = allow / (1e6 * summary["von_mises_max_mpa"])
    return {"allowable_stress_mpa": allow / 1e6, "safety_factor": sf,
            "verdict": "below the allowable stress" if sf >= 1.0 else "EXCEEDS the allowable stress"}


def _merge_summary(path: Path, strength: dict):
    from cagebench.atomic import write_text

    data = json.loads(path.read_text()) if path.is_file() else {}
    data["cage_strength"] = strength
    write_text(path, json.dumps(data, indent=1, default=float) + "\n")
