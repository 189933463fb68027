"""The material library (config.material_library): a case names an entry or overrides it
key by key; each entry carries its source; the seed entries hold the seeds' printed data."""
from __future__ import annotations

from pathlib import Path

import pytest

from cagebench.config import ConfigError, load_case
from cagebench.config.material_library import LIBRARY

P6208 = "geometry/6208-crown-baseline.toml"


def test_a_case_names_a_library_material():
    m = load_case(P6208, ['materials.cage="PA46-GF30"']).materials.cage
    # seed 002's cage material: 1410 kg/m³, E 6000 MPa at 25 °C and 5000 MPa at 80 °C, ν 0.42
    assert m.density == 1410.0 and m.poisson_ratio(25.0) == 0.42
    assert m.youngs_modulus(25.0) == 6.0e9 and m.youngs_modulus(80.0) == 5.0e9
    assert m.youngs_modulus(52.5) == pytest.approx(5.5e9, rel=1e-12)
    assert "seed 002" in m.source


def test_keys_given_with_the_library_override_it_one_by_one(tmp_path):
    text = Path(P6208).read_text()
    start = text.index("[materials.cage]")
    end = text.index("[materials.rings]")
    f = tmp_path / "peek.toml"
    f.write_text(text[:start] + '[materials.cage]\nlibrary = "PEEK"\n'
                 'thermal_expansion_per_k = 4.7e-5\n\n' + text[end:])
    raw = {**LIBRARY["PEEK"]}
    case = load_case(f, [])
    m = case.materials.cage
    assert m.thermal_expansion == 4.7e-5                          # the case's own value
    assert m.density == raw["density_kg_m3"] and m.youngs_modulus(25.0) == 1e6 * raw["youngs_modulus_mpa"]
    assert "thermal_expansion_per_k given in the case" in m.source


def test_an_unknown_material_is_refused_naming_the_key_and_the_library():
    with pytest.raises(ConfigError) as e:
        load_case(P6208, ['materials.balls="unobtainium"'])
    assert e.value.key == "materials.balls" and "Si3N4" in str(e.value)


@pytest.mark.parametrize("name", sorted(LIBRARY))
def test_every_entry_parses_for_every_body_and_says_where_it_comes_from(name):
    assert LIBRARY[name]["source"]
    for body in ("cage", "rings", "balls"):
        m = getattr(load_case(P6208, [f'materials.{body}="{name}"']).materials, body)
        assert m.density > 0 and m.source == LIBRARY[name]["source"]
