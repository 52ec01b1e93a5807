"""The metals, the cycle and Schlick's Fresnel."""

import numpy as np
import pytest

from wgpu_skybox import PRESETS, cycle_material, material_at

from helpers import reference as ref

# In `make test-quick` (the representative subset), as well as in `make test`.
pytestmark = pytest.mark.quick


@pytest.mark.parametrize("t", [0.0, 1.5, 3.0, 6.0, 11.9, 12.0, 40.25])
def test_cycle_matches_the_spec_formula(t):
    np.testing.assert_allclose(cycle_material(t), ref.material(t), atol=1e-12)


def test_the_presets_are_the_documented_metals():
    assert set(PRESETS) == set(ref.MATERIALS)
    for name, value in ref.MATERIALS.items():
        np.testing.assert_allclose(PRESETS[name], value, atol=0)


def test_cycle_landmarks():
    metal = {name: np.array(value) for name, value in ref.MATERIALS.items()}
    np.testing.assert_allclose(cycle_material(0.0), metal["chrome"])
    np.testing.assert_allclose(cycle_material(3.0), metal["gold"])
    np.testing.assert_allclose(cycle_material(6.0), metal["copper"])
    np.testing.assert_allclose(cycle_material(9.0), metal["steel"])
    np.testing.assert_allclose(cycle_material(1.5), (metal["chrome"] + metal["gold"]) / 2)
    # 11.9 s: almost all the way from steel back to chrome.
    f = 11.9 / 3 - 3
    expected = metal["steel"] * (1 - f) + metal["chrome"] * f
    np.testing.assert_allclose(cycle_material(11.9), expected)


def test_named_and_custom_materials():
    np.testing.assert_allclose(material_at("gold", 5.0), ref.MATERIALS["gold"])
    np.testing.assert_allclose(material_at((0.1, 0.2, 0.3, 0.4), 0.0), (0.1, 0.2, 0.3, 0.4))
    for bad in ("brass", (1, 2, 3), (0.5, 0.5, 0.5, 2.0), (float("nan"),) * 4):
        with pytest.raises(ValueError):
            material_at(bad, 0.0)
