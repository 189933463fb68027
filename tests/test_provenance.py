"""Identity and provenance of the stage products, and the failure paths of a study
(docs/studies.md "Identity and provenance", "Failures").

Outside references: the layering contract (a stage's model version changes with the code
of its layer and the layers below, never above), checked on a copy of the package with
one file edited; the files on disk after an injected fault or a killed process (no torn
file, no finished row without its files); which points share a mesh and a body, from
what each depends on (docs/model.md §8: a body at the reference temperature, scaled by
E(T)/E_ref).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import COARSE, IMPROVED

from cagebench.config import load_case
from cagebench.core.provenance import LIBRARIES, STAGES

SRC = Path(__file__).resolve().parents[1] / "src" / "cagebench"
E_TABLE = "materials.cage.youngs_modulus_mpa"
COARSE_LEVELS = "".join(f'"{s.split("=")[0]}" = [{s.split("=")[1]}]\n' for s in COARSE)


def study_file(path: Path, case: Path, parameters: str, t_end=0.002) -> Path:
    path.write_text(f'[study]\nname = "t"\ncase = "{case}"\nt_end_s = {t_end}\n[parameters]\n'
                    f'{parameters}{COARSE_LEVELS}')
    return path


def fake_stage(monkeypatch, calls, bodies: Path | None = None):
    """Replace the body build and the run of a point by stand-ins that record their calls
    (the identity logic is tested without physics); the body builds' E_ref go to the
    file ``bodies`` (Dask pickles the task: a list would be a copy)."""
    from cagebench.studies import runner

    class Product:
        def __init__(self, case):
            self.summary = {k: case.operating.temperature_c for k in runner.OUTPUTS + runner.RUN_OUTPUTS}

    def run(case, out, **kw):
        (Path(out) / "run.h5").write_text("stand-in")
        calls.append(Path(out).name)
        return Product(case), Product(case)

    def body(case_path, sets, cache_dir):
        if bodies is not None:
            with open(bodies, "a") as fh:
                fh.write(f"{load_case(case_path, sets).materials.cage.youngs_modulus_ref}\n")
        return "stand-in.h5"

    monkeypatch.setattr("cagebench.pipeline.simulate_with_stress", run)
    monkeypatch.setattr(runner, "build_body", body)


# ---------------------------------------------------------------- identity
def test_model_version_follows_the_layers(tmp_path):
    """On a copy of the package: an edit changes the model version of its stage and of
    every stage above it, not of those below; studies/cli are not part of any model.
    Outside a git checkout the commit is "unknown"."""
    copy = tmp_path / "cagebench"
    shutil.copytree(SRC, copy, ignore=shutil.ignore_patterns("__pycache__"))
    probe = ("import json, sys; sys.path.insert(0, sys.argv[1]); "
             "from cagebench.core.provenance import STAGES, git_state, model_version; "
             "print(json.dumps([{s: model_version(s) for s in STAGES}, git_state()]))")

    def versions():
        r = subprocess.run([sys.executable, "-c", probe, str(tmp_path)], capture_output=True,
                           text=True, check=True, cwd=tmp_path)
        return json.loads(r.stdout)

    base, git = versions()
    assert git == ["unknown", None]
    for edited, changed in (("studies/runner.py", set()), ("dynamics/rhs.py", {"run"}),
                            ("fe/assembly.py", {"flexbody", "run"}),
                            ("mesh/crown.py", {"mesh", "flexbody", "run"}),
                            ("config/materials.py", {"mesh", "flexbody", "run"})):
        original = (copy / edited).read_bytes()
        (copy / edited).write_bytes(original + b"\n# an edit\n")
        now, _ = versions()
        (copy / edited).write_bytes(original)
        assert {s for s in STAGES if now[s] != base[s]} == changed, edited


def test_mesh_and_body_keys_follow_what_they_depend_on():
    """Speed and temperature change neither mesh nor body (the body is built at the
    reference temperature and scaled to each run's E(T)), nor do the E(T) table away from
    its first row and the allowable stress; the geometry changes both, E_ref, ν and the
    density the body."""
    from cagebench.mesh import mesh_hash
    from cagebench.pipeline.caches import flexbody_key

    def keys(*sets):
        c = load_case(IMPROVED, COARSE + list(sets))
        return mesh_hash(c), flexbody_key(c)

    ref = keys()
    for same in ("operating.inner_speed_rpm=20000", "operating.temperature_c=60",
                 f"{E_TABLE}=[[25.0, 6000.0], [80.0, 4000.0]]",
                 "materials.cage.allowable_stress_mpa=80"):
        assert keys(same) == ref, same
    assert keys("cage.pocket_clearance_mm=0.30")[0] != ref[0]
    for body_only in (f"{E_TABLE}=[[25.0, 7000.0], [80.0, 5000.0]]",
                      "materials.cage.poisson_ratio=0.35"):
        m, b = keys(body_only)
        assert m == ref[0] and b != ref[1], body_only
    m, b = keys("materials.cage.density_kg_m3=1500")
    assert m != ref[0] and b != ref[1]
    # ν(T): the body cannot be scaled, so each operating temperature has its own (not speed)
    nu_T = "materials.cage.poisson_ratio=[[25.0, 0.42], [80.0, 0.44]]"
    hot = keys(nu_T, "operating.temperature_c=80")
    assert hot[0] == ref[0] and hot[1] != keys(nu_T)[1]
    assert keys(nu_T, "operating.temperature_c=80", "operating.inner_speed_rpm=20000") == hot


def test_identity_is_the_resolved_case(tmp_path):
    """A variant file that `extends` the base and sets a key is the base with that --set
    (the same resolved case); another value or another simulated time make another
    identity, and `differences` names the part."""
    from cagebench.core import provenance as P

    variant = tmp_path / "variant.toml"
    variant.write_text(f'[case]\nextends = "{IMPROVED}"\n[operating]\ninner_speed_rpm = 25000\n')
    by_file, by_set = load_case(variant), load_case(IMPROVED, ["operating.inner_speed_rpm=25000"])
    assert P.case_hash(by_file) == P.case_hash(by_set) != P.case_hash(load_case(IMPROVED))
    assert P.run_identity(by_file, t_end_s=0.01) == P.run_identity(by_set, t_end_s=0.01)
    assert P.differences(P.run_identity(by_set, t_end_s=0.01),
                         P.run_identity(by_set, t_end_s=0.02)) == ["options"]
    assert P.differences(P.run_identity(load_case(IMPROVED), t_end_s=0.01),
                         P.run_identity(by_set, t_end_s=0.01)) == ["case"]


def test_rerun_recomputes_exactly_the_points_whose_inputs_changed(tmp_path, scheduler, monkeypatch,
                                                                   capsys):
    """The same study twice: nothing recomputed. A variant file that `extends` the base
    without changing it: nothing (the identity is the resolved case, not the file). Then
    the simulated time, the base case and the model version each recompute every point,
    with one line naming what differs, and no file of the old computation stays."""
    from cagebench.core import provenance as P
    from cagebench.studies import load_study, run_study

    calls = []
    fake_stage(monkeypatch, calls)
    out = tmp_path / "out"
    variant = tmp_path / "variant.toml"
    variant.write_text(f'[case]\nextends = "{IMPROVED}"\n')
    levels = '"cage.pocket_clearance_mm" = [0.23, 0.30]\n'

    def run(case=IMPROVED, t_end=0.002):
        calls.clear()
        rows = run_study(load_study(study_file(tmp_path / "s.toml", case, levels, t_end)), out,
                         scheduler=scheduler, progress=False)
        assert list(rows["status"]) == ["done", "done"]
        return sorted(calls), capsys.readouterr().err

    def recomputed(part, **change):
        names, err = run(**change)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].endswith(f"computed for another {part}"), err
        return names

    both, _ = run()
    assert len(both) == 2
    assert run() == ([], "") and run(variant) == ([], "")
    stale = out / "points" / both[0] / "stale.txt"
    stale.write_text("from the old computation")
    assert recomputed("options", case=variant, t_end=0.003) == both          # simulated time
    variant.write_text(variant.read_text() + "[operating]\ninner_speed_rpm = 25000\n")
    assert recomputed("case", case=variant, t_end=0.003) == both             # the base case
    monkeypatch.setattr(P, "model_version", lambda stage="run": "another model")
    assert recomputed("model", case=variant, t_end=0.003) == both            # the code
    assert not stale.exists()
    row = json.loads((out / "points" / both[0] / "result.json").read_text())
    assert row["identity"]["model"] == "another model" and row["identity"]["options"]["t_end_s"] == 0.003


def test_one_body_per_mesh_and_material(tmp_path, scheduler, monkeypatch):
    """Points differing in temperature share a body; a point whose E_ref differs gets its
    own, built from its own material (not the first point's)."""
    from cagebench.studies import load_study, run_study

    calls, bodies = [], tmp_path / "bodies.txt"
    fake_stage(monkeypatch, calls, bodies)
    levels = ('"operating.temperature_c" = [25.0, 60.0]\n'
              f'"{E_TABLE}" = [[[25.0, 6000.0], [80.0, 5000.0]], [[25.0, 7000.0], [80.0, 5000.0]]]\n')
    rows = run_study(load_study(study_file(tmp_path / "s.toml", IMPROVED, levels)), tmp_path / "out",
                     scheduler=scheduler, progress=False)
    assert len(rows) == 4 and len(calls) == 4
    assert sorted(float(e) for e in bodies.read_text().split()) == [6.0e9, 7.0e9]


# ---------------------------------------------------------------- a real study with a fault
def fault_in(monkeypatch, h5_name: str, dataset: str, at):
    """An OSError raised while ``dataset`` is written into the temporary of ``h5_name`` of
    the point directories for which ``at(point_dir)`` holds (a fault inside the write)."""
    import h5py

    original = h5py.Group.__setitem__

    def torn(self, name, value):
        where = Path(self.file.filename)
        if where.name.startswith(f".{h5_name}.tmp") and name == dataset and at(where.parent):
            raise OSError(f"injected fault while writing {h5_name}")
        return original(self, name, value)

    monkeypatch.setattr(h5py.Group, "__setitem__", torn)


def _runs_at(speed_rpm):
    def at(point_dir):
        import h5py

        with h5py.File(point_dir / "run.h5", "r") as run:              # the point's speed
            return abs(run["inner_ring/speed"][0] - speed_rpm * np.pi / 30) < 1.0
    return at


@pytest.fixture(scope="module")
def faulty_study(tmp_path_factory, scheduler):
    """`cagebench study` of two points on one geometry (two speeds: one mesh, one body),
    the 20 000 r/min point failing inside its stress.h5 write (an injected exception)."""
    import contextlib
    import io

    from cagebench.cli import main

    tmp = tmp_path_factory.mktemp("faulty")
    f = study_file(tmp / "s.toml", IMPROVED, '"operating.inner_speed_rpm" = [20000, 26000]\n')
    out = tmp / "out"
    err = io.StringIO()
    with pytest.MonkeyPatch.context() as mp:
        fault_in(mp, "stress.h5", "claw_radial_max", _runs_at(20000))
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["study", str(f), "--out", str(out), "--scheduler", scheduler, "--no-progress"])
    return f, out, rc, err.getvalue()


def test_a_failing_point_is_a_row_and_the_command_exits_1(faulty_study, scheduler, capsys,
                                                          monkeypatch):
    """(a) the failing point is a `failed` row naming the error, the other point is done,
    the command exits 1 naming the failed point; (b) the failure inside stress.h5's write
    left no stress.h5 and no temporary file; a rerun failing inside run.h5's write leaves
    no run.h5; each rerun recomputes the failed point only."""
    import pyarrow.parquet as pq

    from cagebench.cli import main

    f, out, rc, err = faulty_study
    rows = pq.read_table(out / "results.parquet").to_pylist()
    assert [r["status"] for r in rows] == ["failed", "done"]             # design order
    failed, done = rows
    assert "injected fault" in failed["error"]
    assert rc == 1 and f"point {failed['id']} failed: OSError: injected fault" in err, err
    bad = out / "points" / failed["id"]
    assert (bad / "run.h5").is_file() and not (bad / "stress.h5").exists()
    assert not [p for p in out.rglob(".*tmp*")], "a temporary file stayed"
    assert len(list((out / "meshes").glob("*/mesh.json"))) == 1          # one geometry
    assert len(list((out / "meshes").glob("*/flexbody-*.h5"))) == 1      # one body for both speeds
    kept = (out / "points" / done["id"] / "result.json").stat().st_mtime_ns
    study = ["study", str(f), "--out", str(out), "--scheduler", scheduler, "--no-progress"]
    with monkeypatch.context() as mp:                     # the rerun fails inside run.h5's write
        fault_in(mp, "run.h5", "cage/omega", lambda d: d.name == failed["id"])
        assert main(study) == 1
    assert json.loads((bad / "result.json").read_text())["status"] == "failed"
    assert not (bad / "run.h5").exists() and not [p for p in out.rglob(".*tmp*")]
    assert main(study) == 0                               # the fault is gone: computed
    capsys.readouterr()
    assert (out / "points" / done["id"] / "result.json").stat().st_mtime_ns == kept
    assert json.loads((bad / "result.json").read_text())["status"] == "done"


def _check_record(record: dict, case=None):
    assert record["cagebench_version"] and record["git_commit"]
    assert set(record["model_version"]) == set(STAGES)
    assert set(record["libraries"]) == set(LIBRARIES) and all(record["libraries"].values())
    if case is not None:
        assert record["resolved_case"] == json.loads(json.dumps(case.raw))
        assert record["case_hash"]


def test_every_output_records_its_provenance(faulty_study):
    """run.h5, summary.json, stress.h5, stress.json, result.json, flexbody.h5, mesh.json
    and the results tables carry the versions and the resolved case."""
    import h5py
    import pyarrow.parquet as pq

    from cagebench.studies import load_study, overrides

    f, out, _, _ = faulty_study
    study = load_study(f)
    point = study.points[1]
    case = load_case(IMPROVED, overrides(point))
    d = next(p.parent for p in (out / "points").glob("*/result.json")
             if json.loads(p.read_text())["operating.inner_speed_rpm"] == 26000)
    for name in ("run.h5", "stress.h5"):
        with h5py.File(d / name, "r") as h5:
            _check_record(json.loads(h5.attrs["provenance"]), case)
    for name in ("summary.json", "stress.json", "result.json"):
        _check_record(json.loads((d / name).read_text())["provenance"], case)
    assert json.loads((d / "summary.json").read_text())["provenance"]["options"]["t_end_s"] == 0.002
    (body,) = (out / "meshes").glob("*/flexbody-*.h5")
    with h5py.File(body, "r") as h5:
        record = json.loads(h5.attrs["provenance"])
    _check_record(record)
    assert record["case_hash"]                      # the case it was built for (one of the two)
    _check_record(json.loads((body.parent / "mesh.json").read_text())["provenance"])
    table = json.loads((out / "results.provenance.json").read_text())
    _check_record(table)
    assert table["resolved_case"] == json.loads(json.dumps(load_case(IMPROVED).raw))
    assert set(table["points"]) == {p.parent.name for p in (out / "points").glob("*/result.json")}
    meta = pq.read_schema(out / "results.parquet").metadata[b"cagebench.provenance"]
    assert json.loads(meta) == table


# ---------------------------------------------------------------- torn writes, corrupt caches
def test_a_killed_writer_leaves_the_old_file_whole(tmp_path):
    """(b) A process killed (SIGKILL) inside an atomic write: the target keeps its old
    content, whole."""
    target = tmp_path / "results.csv"
    target.write_text("old, whole\n")
    code = ("import os, sys; from cagebench.core.atomic import atomic_path\n"
            "with atomic_path(sys.argv[1]) as tmp:\n"
            "    tmp.write_text('new, half'); os.kill(os.getpid(), 9)\n")
    r = subprocess.run([sys.executable, "-c", code, str(target)], env={**os.environ, "PYTHONPATH": str(SRC.parent)})
    assert r.returncode == -9
    assert target.read_text() == "old, whole\n"


def test_a_fault_inside_a_table_write_keeps_the_old_table(tmp_path, monkeypatch):
    """(b) An exception inside the CSV or the Parquet write: both tables stay as they were,
    no temporary is left."""
    import csv

    import pyarrow.parquet as pq

    from cagebench.studies.runner import write_table

    rows = [{"id": "a", "x": 1.0, "status": "done"}, {"id": "b", "x": 2.0, "status": "done"}]
    write_table(rows, tmp_path, {"model_version": {}})
    before = {n: (tmp_path / n).read_bytes() for n in ("results.csv", "results.parquet")}
    newer = rows + [{"id": "c", "x": 3.0, "status": "done"}]

    def half(self, rows_):
        self.writerow(rows_[0])
        raise OSError("injected fault in the CSV write")

    def torn(table, where, **kw):
        Path(where).write_bytes(b"PAR1 half")
        raise OSError("injected fault in the Parquet write")

    for target, fake in ((csv.DictWriter, ("writerows", half)), (pq, ("write_table", torn))):
        with monkeypatch.context() as m:
            m.setattr(target, *fake)
            with pytest.raises(OSError, match="injected"):
                write_table(newer, tmp_path, {"model_version": {}})
        assert {n: (tmp_path / n).read_bytes() for n in before} == before
    assert not [p for p in tmp_path.iterdir() if ".tmp-" in p.name]
    assert pq.read_table(tmp_path / "results.parquet").num_rows == 2


def test_a_corrupt_cached_mesh_or_body_is_rebuilt(faulty_study, tmp_path, monkeypatch):
    """(c) A cached body that is not a readable flexbody.h5 is rebuilt (the build stands in
    by the good body: what is tested is that the cache builds instead of reading), and
    written whole again; a cached mesh whose cage.msh changed after it was written is
    remeshed (and the bodies beside it go with it)."""
    from cagebench.flexbody.io import read_flexbody
    from cagebench.pipeline.caches import cached_flexbody, cached_mesh

    _, out, _, _ = faulty_study
    cache = tmp_path / "meshes"
    shutil.copytree(out / "meshes", cache)
    case = load_case(IMPROVED, COARSE)
    (body_path,) = cache.glob("*/flexbody-*.h5")
    good = read_flexbody(body_path)
    builds = []
    monkeypatch.setattr("cagebench.flexbody.pipeline.build_flexbody",
                        lambda *a, **k: builds.append(a) or (good, None))
    assert cached_flexbody(case, cache_dir=cache)[1] == body_path and not builds     # intact: read
    body_path.write_bytes(body_path.read_bytes()[:4096])                                # torn
    _, path = cached_flexbody(case, cache_dir=cache)
    assert path == body_path and len(builds) == 1
    np.testing.assert_array_equal(read_flexbody(path).eigenvalues, good.eigenvalues)
    msh = body_path.parent / "cage.msh"
    msh.write_text(msh.read_text().replace("$Nodes", "$Nodes\n% corrupted", 1))
    mesh = cached_mesh(case, cache_dir=cache)
    assert not mesh.reused and "corrupted" not in mesh.msh_path.read_text()
    assert not list(mesh.directory.glob("flexbody-*.h5"))
    assert cached_mesh(case, cache_dir=cache).reused                     # intact now
