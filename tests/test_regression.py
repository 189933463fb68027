"""Regression baselines of the reference cases (tests/reference/regression.json, made by
benchmarks/rebaseline.py): the 6208 improved and baseline crown cages, flexible, on the test
mesh (0.02 s), and the B7005C pair with its rigid cage (0.02 s); figures, tolerances and
their reasons in tests/regression.py and tests/reference/README.md. These pin the model
against unintended change; they are not a validation (the model's own earlier output).
"""
from __future__ import annotations

import warnings

import pytest

import regression as R

BASELINE = R.read_reference()


@pytest.mark.parametrize("spec", R.CASES, ids=[c.name for c in R.CASES])
def test_figures_match_the_baseline(spec, coarse_run):
    old = BASELINE["cases"].get(spec.name)
    assert old is not None, f"{spec.name}: no stored baseline; make one with `{R.REBASELINE}`"
    assert old["t_end_s"] == spec.t_end and old["set"] == list(spec.sets), \
        f"{spec.name}: the stored baseline is of another run; re-baseline: `{R.REBASELINE}`"
    summaries, body = coarse_run(spec)
    new = R.record_of(spec, summaries, body)
    note = R.mesh_note(old, new)
    if note:
        warnings.warn(note)
    rows = R.compare(spec, old, new)
    failed = [r.message() for r in rows if not r.ok]
    assert not failed, ("\n".join(failed) + f"\nIf the change is intended, review and "
                        f"re-baseline: `python benchmarks/rebaseline.py` (shows), `{R.REBASELINE}`")


def test_a_change_beyond_tolerance_fails_naming_the_figure():
    """The comparison itself, on the stored record: a peak 2.5 % higher fails with the
    figure, both values and the re-baselining command; on another mesh it passes at the
    wider tolerance; the unchanged record passes."""
    spec = R.CASES[0]
    old = BASELINE["cases"][spec.name]
    assert all(r.ok for r in R.compare(spec, old, old))
    moved = {**old, "figures": {**old["figures"],
                                "von_mises_max_mpa": 1.025 * old["figures"]["von_mises_max_mpa"]}}
    bad = [r for r in R.compare(spec, old, moved) if not r.ok]
    assert [r.key for r in bad] == ["von_mises_max_mpa"]
    text = bad[0].message()
    assert "von_mises_max_mpa" in text and f"{old['figures']['von_mises_max_mpa']!r}" in text
    assert "+2.500 %" in text and "tolerance 2 %" in text
    other = {**moved, "mesh": {**old["mesh"], "n_nodes": old["mesh"]["n_nodes"] + 1}}
    assert all(r.ok for r in R.compare(spec, old, other))
    assert R.REBASELINE in R.mesh_note(old, other)


def test_render_matches_the_baseline(coarse_cage, tmp_path):
    try:
        png = R.render_test_mesh(coarse_cage[1], tmp_path / "render.png")
    except Exception as e:                   # no OSMesa/EGL/X: nothing to compare
        pytest.skip(f"off-screen rendering unavailable here: {e}")
    d = R.image_difference(R.read_image(R.RENDER_REFERENCE), R.read_image(png))
    assert d["ok"], (f"render of the coarse test mesh differs from {R.RENDER_REFERENCE.name}: "
                     f"mean |difference| {d['mean']:.2f} (tolerance {R.RENDER_MEAN_TOL}), "
                     f"{100 * d['share']:.2f} % of pixels differ by > {R.RENDER_PIXEL_LEVEL} "
                     f"(tolerance {100 * R.RENDER_PIXEL_SHARE} %); if intended: `{R.REBASELINE}`")
