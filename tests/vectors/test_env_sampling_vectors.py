"""The shared NDF importance-sampling vectors: Python's tables and samples against the file.

`env_sampling.json` holds small normalized NDFs (texels as numbers, so no decoder is
involved), the marginal and conditional CDFs of `ndfshade_core.environment.sampling` and the
samples (x, y, density) for a few sample counts. `node --test tests/js/` checks the same file
against `static/js/env/sampling.js`. Both sides sum in the same order; the tolerance is
RELATIVE_TOLERANCE = 1e-12 like the other vector files. Regenerate after a deliberate change
with `python tests/vectors/test_env_sampling_vectors.py --write`.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from ndfshade_core.environment.sampling import build_tables, draw_samples, hammersley
from ndfshade_core.ndf import normalize_ndf
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.ndf.projection import pixel_centres

VECTOR_FILE = Path(__file__).with_name("env_sampling.json")
RELATIVE_TOLERANCE = 1e-12
SAMPLE_COUNTS = (1, 5, 16)


def _inputs() -> dict[str, np.ndarray]:
    x, y = pixel_centres(6, 10)
    skewed = PRESETS["ggx"](10, 0.5, 0.2)[2:8] * (1.0 + 0.5 * x + 0.35 * y)[..., None]
    single = np.zeros((7, 7, 3))
    single[2, 4] = 1.0
    tinted = PRESETS["beckmann"](8, 0.4) * np.array([1.0, 0.5, 0.25])
    return {
        "beckmann 8x8": normalize_ndf(PRESETS["beckmann"](8, 0.3)).data,
        "skewed ggx 6x10 (non-square, asymmetric)": normalize_ndf(skewed).data,
        "single texel 7x7": normalize_ndf(single).data,
        "tinted per-channel 8x8": normalize_ndf(tinted, "per-channel").data,
    }


def build_vectors() -> dict:
    cases = []
    for name, data in _inputs().items():
        tables = build_tables(data)
        cases.append(
            {
                "name": name,
                "height": data.shape[0],
                "width": data.shape[1],
                "data": data.ravel().tolist(),
                "expected": {
                    "total": tables.total,
                    "row_cdf": tables.row_cdf.tolist(),
                    "column_cdf": tables.column_cdf.ravel().tolist(),
                    "samples": {str(n): draw_samples(tables, n).ravel().tolist() for n in SAMPLE_COUNTS},
                },
            }
        )
    return {
        "format": "ndfshade env sampling vectors 1",
        "relative_tolerance": RELATIVE_TOLERANCE,
        "hammersley_16": hammersley(16).ravel().tolist(),
        "cases": cases,
    }


def _assert_close(got, expected) -> None:
    got, expected = np.asarray(got, dtype=np.float64), np.asarray(expected, dtype=np.float64)
    assert got.shape == expected.shape
    scale = np.maximum(np.maximum(np.abs(got), np.abs(expected)), 1e-300)
    assert np.all(np.abs(got - expected) <= RELATIVE_TOLERANCE * scale), np.max(np.abs(got - expected) / scale)


VECTORS = json.loads(VECTOR_FILE.read_text()) if VECTOR_FILE.exists() else {"cases": []}


def test_vector_file_covers_every_case() -> None:
    assert [case["name"] for case in VECTORS["cases"]] == list(_inputs())
    _assert_close(hammersley(16).ravel(), VECTORS["hammersley_16"])


@pytest.mark.parametrize("case", VECTORS["cases"], ids=lambda case: case["name"])
def test_python_tables_and_samples_match_the_vector(case: dict) -> None:
    data = np.asarray(case["data"]).reshape(case["height"], case["width"], 3)
    tables = build_tables(data)
    expected = case["expected"]
    _assert_close(tables.total, expected["total"])
    _assert_close(tables.row_cdf, expected["row_cdf"])
    _assert_close(tables.column_cdf.ravel(), expected["column_cdf"])
    for count, samples in expected["samples"].items():
        _assert_close(draw_samples(tables, int(count)).ravel(), samples)


if __name__ == "__main__" and "--write" in sys.argv:
    VECTOR_FILE.write_text(json.dumps(build_vectors(), indent=1) + "\n")
    print(f"wrote {VECTOR_FILE}")
