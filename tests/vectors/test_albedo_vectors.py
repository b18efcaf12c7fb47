"""The shared directional-albedo vectors: Python's `analysis.albedo` and the browser's
`static/js/analysis/albedo.js` (checked by `node --test tests/js/`) must reproduce every case.

`albedo.json` holds small NDFs as 16-bit PNG (base64), the material's terms and the expected
A(θv) per term and channel, with the energy-gain verdict. The two agree to
RELATIVE_TOLERANCE (their sums run in different orders). Regenerate after a deliberate change
with `python tests/vectors/test_albedo_vectors.py --write`.
"""

from __future__ import annotations

import base64
import json
import sys
from pathlib import Path

import numpy as np

from ndfshade_core.analysis.albedo import directional_albedo
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import Material
from ndfshade_core.ndf import presets

VECTOR_FILE = Path(__file__).with_name("albedo.json")
RELATIVE_TOLERANCE = 1e-9
ANGLES = [0.0, 20.0, 45.0, 70.0, 80.0, 89.0]


def _single_texel(size: int) -> np.ndarray:
    image = np.zeros((size, size, 3))
    image[size // 2 - 3, size // 2 + 2] = 1.0
    return image


CASES = [
    (
        "beckmann, microfacet, no G or F",
        presets.beckmann(24, 0.25),
        {"kd": [0.0, 0.0, 0.0], "shadowing": False, "fresnel": False, "specular_convention": "microfacet"},
    ),
    (
        "tinted anisotropic ggx, per channel, all terms",
        presets.ggx(20, 0.4, 0.15) * np.array([1.0, 0.5, 0.2]),
        {"kd": [0.1, 0.2, 0.3], "ks": [0.9, 0.8, 0.7], "f0": [0.6, 0.3, 0.9], "normalize": "per-channel"},
    ),
    ("velvet, seed", presets.velvet(24), {"kd": [0.05, 0.02, 0.02]}),
    ("star, microfacet", presets.star(24), {"specular_convention": "microfacet", "f0": [0.9, 0.9, 0.9]}),
    ("single texel", _single_texel(32), {"fresnel": False}),
    ("beckmann, masking from the NDF", presets.beckmann(24, 0.35), {"kd": [0.0, 0.0, 0.0], "masking": "ndf"}),
    # the isotropy rule (ndf.symmetry.is_isotropic) passes this one: its G1 table is by θ alone
    (
        "isotropic beckmann, masking from the NDF by θ",
        presets.beckmann(24, 0.5),
        {"kd": [0.0, 0.0, 0.0], "masking": "ndf"},
    ),
    (
        "anisotropic ggx, masking from the NDF by azimuth",
        presets.ggx(24, 0.6, 0.12),
        {"kd": [0.0, 0.0, 0.0], "masking": "ndf", "fresnel": False},
    ),
]


def _material(image: np.ndarray, fields: dict) -> Material:
    extra = dict(fields)
    normalize = extra.pop("normalize", "luminance")
    converted = {k: tuple(v) if isinstance(v, list) else v for k, v in extra.items()}
    return Material(ndf_image=encode_png16(image), ndf_normalize=normalize, **converted)


def build_vectors() -> dict:
    """The vector file's content, from the Python core."""
    cases = []
    for name, image, fields in CASES:
        material = _material(image, fields)
        albedo = directional_albedo(material, angles_deg=ANGLES)
        masking = {"masking_g1": list(material.masking_table())} if material.masking == "ndf" else {}
        cases.append(
            {
                "name": name,
                "png_base64": base64.b64encode(encode_png16(image)).decode("ascii"),
                "material": fields,
                **masking,
                "expected": albedo.to_json(),
            }
        )
    return {"format": "ndfshade.albedo-vectors/1", "relative_tolerance": RELATIVE_TOLERANCE, "cases": cases}


def test_vector_file_matches_the_python_core() -> None:
    stored = json.loads(VECTOR_FILE.read_text(encoding="utf-8"))
    fresh = build_vectors()
    assert [c["name"] for c in stored["cases"]] == [c["name"] for c in fresh["cases"]]
    for old, new in zip(stored["cases"], fresh["cases"]):
        for term in ("diffuse", "specular"):
            np.testing.assert_allclose(
                new["expected"][term], old["expected"][term], rtol=RELATIVE_TOLERANCE, atol=1e-300, err_msg=old["name"]
            )
        assert (old["expected"]["energy_gain"] is None) == (new["expected"]["energy_gain"] is None)


def test_vectors_cover_energy_gain_both_ways() -> None:
    verdicts = [c["expected"]["energy_gain"] for c in json.loads(VECTOR_FILE.read_text())["cases"]]
    assert any(v is None for v in verdicts) and any(v is not None for v in verdicts)


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        VECTOR_FILE.write_text(json.dumps(build_vectors(), indent=1) + "\n", encoding="utf-8")
        print(f"wrote {VECTOR_FILE}")
    else:
        print("usage: python tests/vectors/test_albedo_vectors.py --write", file=sys.stderr)
