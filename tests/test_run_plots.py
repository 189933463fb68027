"""The run's pictures (dynamics.plots, pipeline.write_run_plots): the whirl speed of an
orbit against a uniform circular orbit, the orbit normalised by the guide clearance
computed here from the drawing and the thermal expansion, and the files a run writes."""
from __future__ import annotations


import numpy as np
import pytest

from cagebench.config import load_case
from cagebench.dynamics.plots import whirl_speed_history
from cagebench.pipeline import simulate, write_run_plots

P6208 = "geometry/6208-crown-baseline.toml"
PAIR = "geometry/cmg-b7005c-pair.toml"


@pytest.mark.parametrize("omega", [850.0, -1300.0])
def test_whirl_speed_of_a_circular_orbit(omega):
    rng = np.random.default_rng(3)
    t = np.sort(rng.uniform(0.0, 0.02, 400))                     # uneven samples
    e = 37e-6
    w = whirl_speed_history(t, e * np.cos(omega * t + 0.4), e * np.sin(omega * t + 0.4), 9)
    np.testing.assert_allclose(w, omega, rtol=1e-9)


def test_whirl_speed_changes_with_the_orbit():
    t = np.linspace(0.0, 0.02, 2001)
    ang = 500.0 * t + 2e4 * t ** 2                               # whirl speed 500 + 4e4 t
    w = whirl_speed_history(t, np.cos(ang), np.sin(ang), 5)
    np.testing.assert_allclose(w[2:-2], 500.0 + 4e4 * t[2:-2], rtol=1e-9)


def _outer_land_clearance(case):
    """Radial guide clearance at T: outer-land radius (rings' CTE) less the cage's outer
    radius (cage's CTE)."""
    b, c, m, op = case.bearing, case.cage, case.materials, case.operating
    dT = op.temperature_c - op.dimension_temperature_c
    return 0.5 * (b.outer_land_diameter * (1 + m.rings.thermal_expansion * dT)
                  - c.outer_diameter * (1 + m.cage.thermal_expansion * dT))


@pytest.fixture(scope="module")
def run_6208(tmp_path_factory):
    out = tmp_path_factory.mktemp("plots")
    case = load_case(P6208, ["operating.temperature_c=60.0"])    # the clearance grows with T
    return case, out, simulate(case, out, 3e-3, plots=True, progress_bar=False)


def test_run_writes_its_pictures_and_the_orbit_is_over_the_guide_clearance(run_6208):
    case, out, res = run_6208
    assert case.cage.guidance == "outer-land"
    for name in ("orbit.png", "run_history.png"):
        assert (out / name).stat().st_size > 10_000, name
    C = _outer_land_clearance(case)
    figs = write_run_plots(res, case, out)
    orbit = figs[out / "orbit.png"].axes[0]
    drawn = np.vstack([ln.get_xydata() for ln in orbit.lines[:2]])    # start-up, window
    k = len(orbit.lines[0].get_xydata())
    expected = res.cage_position[:, 1:] / C
    np.testing.assert_allclose(drawn[:k], expected[:k], rtol=1e-12)
    np.testing.assert_allclose(drawn[k:], expected[k - 1:], rtol=1e-12)
    circle = orbit.lines[2].get_xydata()
    np.testing.assert_allclose(np.hypot(*circle.T), 1.0, rtol=1e-12)
    history = figs[out / "run_history.png"].axes
    np.testing.assert_allclose(history[1].lines[0].get_ydata(), res.pocket_normal_force.max(axis=1))
    spin = history[3].lines
    assert len(spin) == res.model.n_balls + 1                     # the balls and the window mark


def test_a_pair_gets_the_pictures_of_both_cages(tmp_path):
    case = load_case(PAIR)
    res = simulate(case, tmp_path, 1e-3, plots=True, progress_bar=False)
    assert res.model.n_rows == 2
    for name in ("orbit", "run_history", "orbit_row2", "run_history_row2"):
        assert (tmp_path / f"{name}.png").is_file(), name


def test_no_pictures_without_plots(tmp_path):
    simulate(load_case(P6208), tmp_path, 1e-3, progress_bar=False)
    assert not list(tmp_path.glob("*.png"))
