"""Design-of-experiments studies: designs, bad input, a Dask run, resume.

Outside references: the defining property of a Latin hypercube (each of the n equal
bins of every parameter holds exactly one point); a direct single run of the same
point (the study must reproduce it exactly, whatever worker ran it).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from cagebench.config import ConfigError
from cagebench.studies import design_points, load_study
from conftest import HEAVY_S, QUICK_S, time_limit
from test_report import broken_links

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "geometry" / "6208-crown-improved.toml"
TINY = f"""
[study]
name = "tiny"
case = "{CASE}"
t_end_s = 0.002
[parameters]
"cage.pocket_clearance_mm" = [0.23, 0.30]
"mesh.size_mm" = [3.0]
"mesh.refine_size_mm" = [1.5]
"cage.claw_root_fillet_mm" = [0.0]
"cage.edge_fillet_mm" = [0.0]
"""


def cli(*args, cwd=None, timeout=HEAVY_S):
    return subprocess.run([sys.executable, "-m", "cagebench.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"},
                          timeout=timeout)


def test_full_factorial_and_latin_hypercube():
    pts = design_points({"a": [1, 2, 3], "b": [10, 20]}, "full-factorial", 0, 1)
    assert len(pts) == 6 and {(p["a"], p["b"]) for p in pts} == {(a, b) for a in (1, 2, 3) for b in (10, 20)}
    n = 16
    pts = design_points({"x": (2.0, 2.6), "y": (0.2, 0.3)}, "latin-hypercube", n, 7)
    for k, (lo, hi) in (("x", (2.0, 2.6)), ("y", (0.2, 0.3))):
        v = np.array([p[k] for p in pts])
        bins = np.floor((v - lo) / (hi - lo) * n).astype(int)
        assert sorted(bins) == list(range(n))                   # one point per stratum
    assert design_points({"x": (0.0, 1.0)}, "latin-hypercube", 5, 7) == \
        design_points({"x": (0.0, 1.0)}, "latin-hypercube", 5, 7)          # reproducible


@pytest.mark.parametrize("body, key", [
    ('[study]\ncase = "{case}"\ndesign = "random"\n[parameters]\n"cage.claw_length_mm" = [2.3]', "study.design"),
    ('[study]\ncase = "{case}"\n[parameters]\n', "parameters"),
    ('[study]\ncase = "nope.toml"\n[parameters]\n"cage.claw_length_mm" = [2.3]', "study.case"),
    ('[study]\ncase = "{case}"\ncolour = 1\n[parameters]\n"cage.claw_length_mm" = [2.3]', "study.colour"),
    ('[study]\ncase = "{case}"\n[parameters]\n"cage.claw_length_mm" = 2.3', "parameters.cage.claw_length_mm"),
    ('[study]\ncase = "{case}"\ndesign = "latin-hypercube"\nsamples = 4\n[parameters]\n'
     '"cage.claw_length_mm" = {{ min = 2.6, max = 2.0 }}', "parameters.cage.claw_length_mm"),
    ('[study]\ncase = "{case}"\nt_end_s = -1\n[parameters]\n"cage.claw_length_mm" = [2.3]', "study.t_end_s"),
    # a level the case rejects: named with its point, before any work
    ('[study]\ncase = "{case}"\n[parameters]\n"cage.pocket_clearance_mm" = [0.23, -0.1]',
     "point 2 (cage.pocket_clearance_mm=-0.1): cage.pocket_clearance_mm"),
    ('[study]\ncase = "{case}"\n[parameters]\n"cage.no_such_key" = [1]', "cage.no_such_key"),
])
def test_bad_study_is_one_line_and_exit_2(tmp_path, body, key):
    f = tmp_path / "s.toml"
    f.write_text(body.format(case=CASE))
    r = cli("study", f, "--out", tmp_path / "out", timeout=QUICK_S)
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert r.returncode == 2 and len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert key in lines[0]
    assert not (tmp_path / "out").exists()


def test_study_runs_on_dask_and_resumes(tmp_path):
    f = tmp_path / "tiny.toml"
    f.write_text(TINY)
    out = tmp_path / "out"
    r = cli("study", f, "--out", out, "--no-progress")
    assert r.returncode == 0, r.stderr
    rows = [json.loads(p.read_text()) for p in sorted((out / "points").glob("*/result.json"))]
    assert len(rows) == 2 and all(x["status"] == "done" for x in rows)
    for name in ("results.csv", "results.parquet", "main_effects.png", "study.json", "report.html"):
        assert (out / name).is_file(), name
    assert broken_links(out / "report.html") == []                       # studies.report
    assert len(list((out / "meshes").glob("*/flexbody-*.h5"))) == 2      # one per geometry
    import pyarrow.parquet as pq

    t = pq.read_table(out / "results.parquet").to_pylist()
    assert [x["cage.pocket_clearance_mm"] for x in t] == [0.23, 0.30]      # design order
    # the larger clearance thins the walls (docs/geometry.md): more stress (seed 002)
    assert t[1]["von_mises_max_mpa"] > t[0]["von_mises_max_mpa"]
    # resume: nothing recomputed; then a lost point is recomputed alone
    stamps = {p: p.stat().st_mtime_ns for p in (out / "points").glob("*/result.json")}
    assert cli("study", f, "--out", out, "--no-progress").returncode == 0
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    lost, kept = sorted(stamps)
    lost.unlink()
    assert cli("study", f, "--out", out, "--no-progress").returncode == 0
    assert lost.is_file() and kept.stat().st_mtime_ns == stamps[kept]
    again = json.loads(lost.read_text())
    before = next(x for x in rows if x["id"] == lost.parent.name)
    assert again["von_mises_max_mpa"] == before["von_mises_max_mpa"]       # deterministic


def _dask(*args, cwd):
    """A `dask` command-line process (the venv's entry point), its output kept out of the test's."""
    exe = Path(sys.executable).with_name("dask")
    return subprocess.Popen([str(exe), *map(str, args)], cwd=cwd, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, env={**os.environ, "PYTHONWARNINGS": "ignore"})


def test_study_on_a_cluster_started_from_the_command_line(tmp_path):
    """`dask scheduler` and two `dask worker` processes, as a user starts them, and the study
    command pointed at them with --scheduler: every point finishes, on both workers."""
    from dask.distributed import Client

    info = tmp_path / "scheduler.json"
    procs = [_dask("scheduler", "--scheduler-file", info, "--host", "127.0.0.1", "--port", "0",
                   "--no-dashboard", cwd=tmp_path)]
    try:
        with time_limit(QUICK_S, "starting the cluster"):
            while not info.is_file():
                time.sleep(0.2)
            procs += [_dask("worker", "--scheduler-file", info, "--nthreads", 1, "--memory-limit", 0,
                            "--no-dashboard", "--local-directory", tmp_path / f"w{i}", cwd=tmp_path)
                      for i in range(2)]
            with Client(scheduler_file=str(info), timeout=60) as client:
                client.wait_for_workers(2, timeout=QUICK_S)
                workers = set(client.scheduler_info()["workers"])
        f = tmp_path / "tiny.toml"
        f.write_text(TINY)
        out = tmp_path / "out"
        r = cli("study", f, "--out", out, "--no-progress", "--scheduler",
                json.loads(info.read_text())["address"])
        assert r.returncode == 0, r.stderr
        rows = [json.loads(p.read_text()) for p in sorted((out / "points").glob("*/result.json"))]
        assert len(rows) == 2 and all(x["status"] == "done" for x in rows)
        assert {x["worker"] for x in rows} == workers      # the two bodies, one per worker
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=QUICK_S)


def test_study_point_equals_a_direct_run(tmp_path):
    """The study's row of a point is what `simulate` gives for the same --set values."""
    from cagebench.config import load_case
    from cagebench.pipeline import simulate_with_stress
    from cagebench.studies import overrides
    from cagebench.studies.runner import build_body, run_point

    study_file = tmp_path / "tiny.toml"
    study_file.write_text(TINY)
    study = load_study(study_file)
    point = study.points[1]
    sets = overrides(point)
    built = build_body(str(CASE), sets, str(tmp_path / "meshes"))
    row = run_point(str(CASE), sets, point, str(tmp_path / "p"), built, study.t_end, False)
    _, stress = simulate_with_stress(load_case(CASE, sets), None, t_end=study.t_end,
                                     flexbody=built["flexbody"], progress_bar=False)
    assert row["status"] == "done"
    assert row["von_mises_max_mpa"] == stress.summary["von_mises_max_mpa"]
    # the row says where its wall time went: the body build's stages and the run's
    t = row["timing_s"]
    assert set(t) == {"mesh_s", "body_s", "body", "dynamics", "stress", "write"}
    run_stages = sum(v for k, v in t.items() if k not in ("mesh_s", "body_s"))
    assert all(v >= 0 for v in t.values()) and run_stages <= row["elapsed_s"] + 0.05   # rounding


def test_a_poisson_ratio_varying_with_temperature_gets_a_body_at_each_temperature(tmp_path):
    """ν(T) cannot be scaled from the reference temperature: the study's body of a point at
    80 °C is built at 80 °C with ν(80 °C), and the point runs (it failed at scaling before)."""
    from cagebench.config import load_case
    from cagebench.flexbody.io import read_flexbody
    from cagebench.studies.runner import build_body, run_point

    sets = ["operating.temperature_c=80", "materials.cage.poisson_ratio=[[25.0, 0.42], [80.0, 0.44]]",
            "mesh.size_mm=3.0", "mesh.refine_size_mm=1.5", "cage.claw_root_fillet_mm=0.0",
            "cage.edge_fillet_mm=0.0"]
    built = build_body(str(CASE), sets, str(tmp_path / "meshes"))
    body = read_flexbody(built["flexbody"])
    mat = load_case(CASE, sets).materials.cage
    assert body.temperature_c == 80.0 and body.poisson_ratio == pytest.approx(0.44)
    assert body.youngs_modulus == pytest.approx(mat.youngs_modulus(80.0))
    row = run_point(str(CASE), sets, {}, str(tmp_path / "p"), built, 0.0005, False)
    assert row["status"] == "done", row.get("error")


def test_load_study_rejects_too_many_points(tmp_path):
    f = tmp_path / "big.toml"
    levels = list(range(101))
    f.write_text(f'[study]\ncase = "{CASE}"\n[parameters]\n"a.b" = {levels}\n"c.d" = {levels}\n')
    with pytest.raises(ConfigError, match="at most"):
        load_study(f)


def test_shipped_study_is_valid():
    r = cli("study", ROOT / "geometry" / "studies" / "6208-doe.toml", "--out", "unused", "--check",
            timeout=QUICK_S)
    assert r.returncode == 0, r.stderr
    assert "8 points" in r.stdout


def test_study_on_a_given_scheduler(tmp_path):
    """--scheduler: the study runs on a cluster it did not start (here a one-worker
    LocalCluster standing in for a remote one) and leaves it running."""
    from dask.distributed import Client, LocalCluster

    from cagebench.studies import run_study

    f = tmp_path / "one.toml"
    f.write_text(TINY.replace("[0.23, 0.30]", "[0.23]"))
    with time_limit(HEAVY_S, "the study on a given scheduler"), \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                         dashboard_address=None) as cluster:
        table = run_study(load_study(f), tmp_path / "out", scheduler=cluster.scheduler_address,
                          progress=False)
        assert list(table["status"]) == ["done"]
        with Client(cluster.scheduler_address, timeout=QUICK_S) as c:      # still up after the study
            assert len(c.scheduler_info()["workers"]) == 1
