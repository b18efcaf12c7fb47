"""The shared `prefiltered` vectors: what M is drawn from on the GPU (its lobe table and texel
tangents) and the directional table of `ndfshade_core.render.env_prefiltered` for small NDFs, against
`static/js/env/prefiltered.js` (`node --test tests/js/`); M itself is held to its definition on GL by
tests/gl/test_prefilter_pass.py. The sums run in different orders and the two libms differ in the last
bits of atan2, acos and log2, so the tolerance is RELATIVE_TOLERANCE of each array's largest value.
Regenerate after a deliberate change with `python tests/vectors/test_env_prefiltered_vectors.py --write`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.render.env_prefiltered import directional_table, map_lobes, prefiltered_map, texel_tangents
from ndfshade_core.shading import Terms

VECTOR_FILE = Path(__file__).with_name("env_prefiltered.json")
RELATIVE_TOLERANCE = 1e-9


def _ndfs() -> dict[str, tuple[np.ndarray, tuple[float, float, float] | None]]:
    """Normalized NDFs by name, with the tangent axis (environment frame) of an anisotropic one."""
    x = np.linspace(-1.0, 1.0, 24)
    tint = np.stack([np.ones(24 * 24), 0.8 + 0.2 * np.tile(x, 24), np.full(24 * 24, 0.6)], axis=-1).reshape(24, 24, 3)
    return {
        "beckmann 0.3 (16², isotropic)": (normalize_ndf(PRESETS["beckmann"](16, 0.3)).data, None),
        "ggx 0.15 x 0.45 (24², tinted, anisotropic)": (
            normalize_ndf(PRESETS["ggx"](24, 0.15, 0.45) * tint).data,
            (0.6, 0.0, 0.8),
        ),
    }


TERMS = {
    "v-groove, seed": Terms(),
    "no G, microfacet": Terms(shadowing=False, specular_convention="microfacet"),
    "S dropped (ndf tier)": Terms(shadowing=False, fresnel=False, drop_s=True),
}


def _smooth_map() -> np.ndarray:
    generator = np.random.default_rng(21)
    return generator.uniform(0.1, 2.0, (16, 32, 3))


def _terms_json(terms: Terms) -> dict:
    return {
        "shadowing": terms.shadowing,
        "specularConvention": terms.specular_convention,
        "masking": None,
        "dropS": terms.drop_s,
    }


def build_vectors() -> dict:
    maps, tables = [], []
    for name, (ndf, axis) in _ndfs().items():
        width, lobes = map_lobes(ndf)
        ndf_json = {"width": ndf.shape[1], "height": ndf.shape[0], "data": ndf.ravel().tolist()}
        maps.append(
            {
                "name": name,
                "ndf": ndf_json,
                "tangent_axis": axis,
                "width": width,
                "lobes": lobes.ravel().tolist(),
                "tangents": texel_tangents(width, axis).ravel().tolist(),
            }
        )
        for terms_name, terms in TERMS.items():
            tables.append(
                {
                    "name": f"{name}, {terms_name}",
                    "ndf": ndf_json,
                    "terms": _terms_json(terms),
                    "anisotropic": axis is not None,
                    "expected": directional_table(ndf, terms, axis is not None).ravel().tolist(),
                }
            )
    return {
        "format": "ndfshade env prefiltered vectors 2",
        "relative_tolerance": RELATIVE_TOLERANCE,
        "maps": maps,
        "tables": tables,
    }


VECTORS = json.loads(VECTOR_FILE.read_text()) if VECTOR_FILE.exists() else {"maps": [], "tables": []}


def _assert_close(got, expected) -> None:
    got, expected = np.asarray(got, dtype=np.float64).ravel(), np.asarray(expected, dtype=np.float64)
    assert got.shape == expected.shape
    assert np.all(np.abs(got - expected) <= RELATIVE_TOLERANCE * np.abs(expected).max())


def test_the_vector_file_is_what_python_builds_now() -> None:
    assert [case["name"] for case in VECTORS["maps"]] == list(_ndfs())
    assert len(VECTORS["tables"]) == len(_ndfs()) * len(TERMS)
    built = build_vectors()
    for case, fresh in zip(VECTORS["maps"], built["maps"]):
        assert case["width"] == fresh["width"]
        _assert_close(fresh["lobes"], case["lobes"])
        _assert_close(fresh["tangents"], case["tangents"])
    for case, fresh in zip(VECTORS["tables"], built["tables"]):
        _assert_close(fresh["expected"], case["expected"])


@pytest.mark.parametrize("name", list(_ndfs()))
def test_a_constant_map_prefilters_to_itself(name: str) -> None:
    ndf, axis = _ndfs()[name]
    np.testing.assert_allclose(prefiltered_map(np.full((8, 16, 3), 0.7), ndf, axis), 0.7, rtol=1e-12)


if __name__ == "__main__" and "--write" in sys.argv:
    VECTOR_FILE.write_text(json.dumps(build_vectors()) + "\n")
    print(f"wrote {VECTOR_FILE}")
