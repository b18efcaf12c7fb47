"""The shared environment prefilter vectors: the split into sparse lights and a smooth rest, the
mip chain and the irradiance map of `ndfshade_core.environment.prefilter`, for small maps.

`node --test tests/js/` checks the same file against `static/js/env/prefilter.js`. The sums run
in different orders, so the tolerance is RELATIVE_TOLERANCE = 1e-12 of each array's largest
value. Regenerate after a deliberate change with
`python tests/vectors/test_env_prefilter_vectors.py --write`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.environment.prefilter import irradiance_map, mip_chain, split_environment

VECTOR_FILE = Path(__file__).with_name("env_prefilter.json")
RELATIVE_TOLERANCE = 1e-12


def _inputs() -> dict[str, np.ndarray]:
    generator = np.random.default_rng(12)
    sky = generator.uniform(0.0, 1.0, (8, 16, 3))
    sky[2, 11] = (300.0, 250.0, 200.0)  # sparse
    sky[6, 3] = (200.0, 150.0, 100.0)  # sparse too
    odd = generator.uniform(0.0, 2.0, (5, 9, 3))
    smooth = np.linspace(0.1, 1.0, 6 * 12 * 3).reshape(6, 12, 3)
    coarse = {
        f"coarse {h}x{w} (supersampled)": generator.uniform(0.5, 1.5, (h, w, 3))
        for h, w in ((1, 1), (8, 1), (1, 8), (2, 4), (3, 5))
    }
    return {"random 8x16 with two suns": sky, "odd 5x9": odd, **coarse, "smooth ramp 6x12 (no sparse texel)": smooth}


def build_vectors() -> dict:
    cases = []
    for name, radiance in _inputs().items():
        smooth, directions, power = split_environment(radiance)
        cases.append(
            {
                "name": name,
                "height": radiance.shape[0],
                "width": radiance.shape[1],
                "data": radiance.ravel().tolist(),
                "expected": {
                    "smooth": smooth.ravel().tolist(),
                    "directions": directions.ravel().tolist(),
                    "power": power.ravel().tolist(),
                    "mips": [
                        {"width": level.shape[1], "height": level.shape[0], "data": level.ravel().tolist()}
                        for level in mip_chain(radiance)
                    ],
                    "irradiance": irradiance_map(smooth).ravel().tolist(),
                },
            }
        )
    return {"format": "ndfshade env prefilter vectors 1", "relative_tolerance": RELATIVE_TOLERANCE, "cases": cases}


def _assert_close(got, expected) -> None:
    got, expected = np.asarray(got, dtype=np.float64), np.asarray(expected, dtype=np.float64)
    assert got.shape == expected.shape
    scale = max(float(np.abs(expected).max(initial=0.0)), 1e-300)
    assert np.all(np.abs(got - expected) <= RELATIVE_TOLERANCE * scale)


VECTORS = json.loads(VECTOR_FILE.read_text()) if VECTOR_FILE.exists() else {"cases": []}


def test_vector_file_covers_every_case() -> None:
    assert [case["name"] for case in VECTORS["cases"]] == list(_inputs())
    counts = [len(case["expected"]["power"]) // 3 for case in VECTORS["cases"]]
    assert counts[0] == 2 and counts[-1] == 0


@pytest.mark.parametrize("case", VECTORS["cases"], ids=lambda case: case["name"])
def test_python_prefilter_matches_the_vector(case: dict) -> None:
    radiance = np.asarray(case["data"]).reshape(case["height"], case["width"], 3)
    expected = case["expected"]
    smooth, directions, power = split_environment(radiance)
    _assert_close(smooth.ravel(), expected["smooth"])
    _assert_close(directions.ravel(), expected["directions"])
    _assert_close(power.ravel(), expected["power"])
    levels = mip_chain(radiance)
    assert [(level.shape[1], level.shape[0]) for level in levels] == [
        (m["width"], m["height"]) for m in expected["mips"]
    ]
    for level, wanted in zip(levels, expected["mips"]):
        _assert_close(level.ravel(), wanted["data"])
    _assert_close(irradiance_map(smooth).ravel(), expected["irradiance"])


def test_irradiance_of_a_constant_map_is_pi_times_it() -> None:
    """∫ c max(n·l, 0) dω = π c for every normal."""
    np.testing.assert_allclose(irradiance_map(np.full((64, 128, 3), 0.5)), np.pi * 0.5, rtol=1e-3)


def test_the_mip_chain_keeps_the_mean_and_ends_at_one_texel() -> None:
    radiance = np.random.default_rng(3).uniform(0.0, 1.0, (16, 32, 3))
    levels = mip_chain(radiance)
    assert levels[-1].shape == (1, 1, 3) and len(levels) == 6
    np.testing.assert_allclose(levels[-1][0, 0], radiance.mean(axis=(0, 1)), rtol=1e-12)


if __name__ == "__main__" and "--write" in sys.argv:
    VECTOR_FILE.write_text(json.dumps(build_vectors()) + "\n")
    print(f"wrote {VECTOR_FILE}")
