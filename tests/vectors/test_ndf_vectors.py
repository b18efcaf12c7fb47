"""The shared NDF normalization vectors: the Python core must reproduce every case.

`ndf_normalization.json` holds PNG inputs (base64) with the decode encoding and
normalization mode, and the expected scale, integral, peak, a few texels and the isotropy
verdict (or the expected error). Among them a round lobe with one painted glint, which the
isotropy rule must keep anisotropic, and a rim-only NDF. It also holds each preset's texels
and isotropy error at 32², so the browser's ports of `ndf.presets` and `ndf.symmetry` are
checked too. Python and JS agree to RELATIVE_TOLERANCE = 1e-12 (not bit for bit: their
sums run in different orders). `node --test tests/js/`
checks the same file against the browser's port in `static/js/ndf/`. Regenerate after a deliberate change with
`python tests/vectors/test_ndf_vectors.py --write`.
"""

from __future__ import annotations

import base64
import io
import json
import sys
from pathlib import Path

import numpy as np
import png
import pytest

from ndfshade_core.errors import InputError
from ndfshade_core.ndf import decode_ndf_bytes, normalize_ndf, sample_bilinear
from ndfshade_core.ndf.presets import PRESETS, beckmann
from ndfshade_core.ndf.projection import pixel_centres
from ndfshade_core.ndf.symmetry import is_isotropic, isotropy_error

VECTOR_FILE = Path(__file__).with_name("ndf_normalization.json")
RELATIVE_TOLERANCE = 1e-12


def _png(rows: np.ndarray, **kwargs) -> bytes:
    buffer = io.BytesIO()
    height, width = rows.shape[:2]
    png.Writer(width, height, **kwargs).write(buffer, rows.reshape(height, -1).tolist())
    return buffer.getvalue()


def _blob(size: int, centre: tuple[float, float], sigma: float, peak: int, colour=(1.0, 1.0, 1.0)) -> np.ndarray:
    y, x = np.mgrid[0:size, 0:size]
    g = np.exp(-((x - centre[0]) ** 2 + (y - centre[1]) ** 2) / (2 * sigma**2))
    return np.round(g[:, :, None] * np.asarray(colour) * peak).astype(np.int64)


GLINT_CASE = "round lobe with a painted glint (anisotropic)"
RIM_CASE = "rim only"


def glint_on_lobe(size: int = 128) -> np.ndarray:
    """A round Beckmann lobe (peak 0.2) plus one sharp glint at the texel centre nearest
    (0.4, 0.26), about 4× the lobe's peak and under 1 % of its mass: the case a relative-L1
    isotropy rule erased. Greyscale 16-bit values."""
    lobe = beckmann(size, 0.35)[..., 0]
    lobe = lobe / lobe.max() * 0.2
    x, y = pixel_centres(size, size)
    j, i = int(round((0.4 + 1) * size / 2 - 0.5)), int(round((1 - 0.26) * size / 2 - 0.5))
    glint = 0.8 * np.exp(-((x - x[i, j]) ** 2 + (y - y[i, j]) ** 2) / (2 * 0.01**2))
    return np.round(np.clip(lobe + glint, 0.0, 1.0) * 65535).astype(np.int64)


def _rim(size: int = 32) -> np.ndarray:
    x, y = pixel_centres(size, size)
    r = np.sqrt(x * x + y * y)
    return (((r <= 1.0) & (r > 1.0 - 2.0 / size)) * 255).astype(np.int64)


def _inputs() -> list[dict]:
    """The cases: name, PNG bytes, encoding, mode (deterministic, no randomness)."""
    rgb8 = _blob(32, (20.0, 11.0), 4.0, 255, (1.0, 0.6, 0.3))
    alpha = np.round(np.linspace(0, 255, 32))[None, :, None].repeat(32, 0).astype(np.int64)
    rgba8 = np.concatenate([_blob(32, (16.0, 16.0), 8.0, 255), alpha], axis=2)
    rgb16 = _blob(24, (12.0, 9.0), 5.0, 65535, (0.3, 1.0, 0.7))
    grey8 = _blob(17, (8.0, 8.0), 3.0, 255)[:, :, 0]
    odd = _blob(7, (3.0, 2.0), 2.0, 255)[:5, :, :]
    single = np.zeros((512, 512), dtype=np.int64)
    single[255, 255] = 255
    corners = np.zeros((16, 16, 3), dtype=np.int64)
    corners[0, 0] = corners[15, 15] = 255
    red_only = np.zeros((16, 16, 3), dtype=np.int64)
    red_only[6:10, 6:10, 0] = 200
    palette_indices = (np.arange(64).reshape(8, 8) % 3).astype(np.int64)
    palette = [(255, 0, 0, 255), (10, 200, 30, 128), (40, 40, 250, 0)]
    return [
        {
            "name": "rgb8 tinted blob, luminance",
            "png": _png(rgb8, greyscale=False, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "rgba8 alpha multiplies",
            "png": _png(rgba8, greyscale=False, alpha=True, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "rgb16 per-channel",
            "png": _png(rgb16, greyscale=False, bitdepth=16),
            "encoding": "linear",
            "mode": "per-channel",
        },
        {"name": "grey8 none", "png": _png(grey8, greyscale=True, bitdepth=8), "encoding": "linear", "mode": "none"},
        {
            "name": "rgb8 srgb encoding",
            "png": _png(rgb8, greyscale=False, bitdepth=8),
            "encoding": "srgb",
            "mode": "luminance",
        },
        {
            "name": "odd 7x5 disk mask",
            "png": _png(odd, greyscale=False, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "single texel of 512x512 (peak 65536)",
            "png": _png(single, greyscale=True, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "palette with tRNS",
            "png": _png(palette_indices, palette=palette, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": GLINT_CASE,
            "png": _png(glint_on_lobe(), greyscale=True, bitdepth=16),
            "encoding": "linear",
            "mode": "luminance",
        },
        {"name": RIM_CASE, "png": _png(_rim(), greyscale=True, bitdepth=8), "encoding": "linear", "mode": "luminance"},
        {
            "name": "empty",
            "png": _png(np.zeros((8, 8), dtype=np.int64), greyscale=True, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "painted only outside the disk",
            "png": _png(corners, greyscale=False, bitdepth=8),
            "encoding": "linear",
            "mode": "luminance",
        },
        {
            "name": "per-channel with dead channels",
            "png": _png(red_only, greyscale=False, bitdepth=8),
            "encoding": "linear",
            "mode": "per-channel",
        },
    ]


def _probe_texels(data: np.ndarray) -> list[list[int]]:
    """Where to compare texels: the peak, the centre, a corner and two fixed spots."""
    height, width = data.shape[:2]
    peak = np.unravel_index(np.argmax(data[:, :, 1]), data.shape[:2])
    spots = {
        (int(peak[0]), int(peak[1])),
        (height // 2, width // 2),
        (0, 0),
        (height // 3, (2 * width) // 3),
        ((3 * height) // 4, width // 4),
    }
    return [list(s) for s in sorted(spots)]


def expected_for(case: dict) -> dict:
    """What the Python core says about one case."""
    try:
        result = normalize_ndf(decode_ndf_bytes(case["png"], encoding=case["encoding"]), case["mode"])
    except InputError as exc:
        return {"error": exc.message, "field": exc.field}
    return {
        "width": result.data.shape[1],
        "height": result.data.shape[0],
        "scale": list(result.scale),
        "integral": list(result.integral),
        "peak": result.peak,
        "texels": [{"row": r, "col": c, "rgb": result.data[r, c].tolist()} for r, c in _probe_texels(result.data)],
        "isotropy_error": isotropy_error(result.data),
        "isotropic": is_isotropic(result.data),
        "samples": _samples(result.data),
    }


# Off-axis, mirror-asymmetric points: the browser's bilinear lookup must read the same
# texels (a flipped row or column would not).
SAMPLE_POINTS = [(0.31, 0.17), (-0.42, 0.05), (0.1, -0.6), (0.73, 0.52), (-0.2, -0.35), (0.4, 0.26)]


def _samples(data: np.ndarray) -> list[dict]:
    x, y = np.array(SAMPLE_POINTS).T
    return [
        {"x": a, "y": b, "rgb": rgb.tolist()} for a, b, rgb in zip(x.tolist(), y.tolist(), sample_bilinear(data, x, y))
    ]


PRESET_SIZE = 32
PRESET_TEXELS = [[16, 16], [15, 16], [10, 20], [4, 16], [16, 2], [22, 9]]


def preset_vectors() -> dict:
    """Each preset (default parameters) at PRESET_SIZE²: probe texels and isotropy error."""
    out = {}
    for name, make in PRESETS.items():
        data = make(PRESET_SIZE)
        out[name] = {
            "texels": [{"row": r, "col": c, "rgb": data[r, c].tolist()} for r, c in PRESET_TEXELS],
            "isotropy_error": isotropy_error(data),
            "isotropic": is_isotropic(data),
        }
    return out


def build_vectors() -> dict:
    """The whole vector file as JSON-ready data."""
    cases = []
    for case in _inputs():
        cases.append(
            {
                "name": case["name"],
                "png_base64": base64.b64encode(case["png"]).decode("ascii"),
                "encoding": case["encoding"],
                "mode": case["mode"],
                "expected": expected_for(case),
            }
        )
    return {
        "format": "ndfshade.ndf-vectors/1",
        "relative_tolerance": RELATIVE_TOLERANCE,
        "cases": cases,
        "preset_size": PRESET_SIZE,
        "presets": preset_vectors(),
    }


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= RELATIVE_TOLERANCE * max(abs(a), abs(b), 1e-300)


VECTORS = json.loads(VECTOR_FILE.read_text()) if VECTOR_FILE.exists() else {"cases": []}


def test_vector_file_covers_every_case() -> None:
    assert [c["name"] for c in VECTORS["cases"]] == [c["name"] for c in _inputs()]
    assert sum("error" in c["expected"] for c in VECTORS["cases"]) == 3
    assert all("isotropic" in c["expected"] for c in VECTORS["cases"] if "error" not in c["expected"])


@pytest.mark.parametrize("case", VECTORS["cases"], ids=lambda c: c["name"])
def test_python_core_matches_vector(case: dict) -> None:
    expected = case["expected"]
    raw = decode_ndf_bytes(base64.b64decode(case["png_base64"]), encoding=case["encoding"])
    if "error" in expected:
        with pytest.raises(InputError) as info:
            normalize_ndf(raw, case["mode"])
        assert (info.value.message, info.value.field) == (expected["error"], expected["field"])
        return
    result = normalize_ndf(raw, case["mode"])
    assert result.data.shape[:2] == (expected["height"], expected["width"])
    assert all(_close(a, b) for a, b in zip(result.scale, expected["scale"]))
    assert all(_close(a, b) for a, b in zip(result.integral, expected["integral"]))
    assert _close(result.peak, expected["peak"])
    for texel in expected["texels"]:
        got = result.data[texel["row"], texel["col"]]
        assert all(_close(a, b) for a, b in zip(got, texel["rgb"])), texel
    for sample in expected["samples"]:
        got = sample_bilinear(result.data, np.array(sample["x"]), np.array(sample["y"]))
        assert all(_close(a, b) or abs(a - b) < 1e-300 for a, b in zip(got, sample["rgb"])), sample
    assert abs(isotropy_error(result.data) - expected["isotropy_error"]) <= 1e-9
    assert is_isotropic(result.data) == expected["isotropic"]


def test_the_glint_keeps_the_tangent_frame_and_a_round_blob_does_not_need_it() -> None:
    cases = {c["name"]: c["expected"] for c in VECTORS["cases"]}
    assert cases[GLINT_CASE]["isotropic"] is False and cases[GLINT_CASE]["isotropy_error"] > 0.5
    assert cases["grey8 none"]["isotropic"] is True  # a round blob centred on a texel
    assert not VECTORS["presets"]["silk"]["isotropic"]


def test_presets_and_isotropy_match_vectors() -> None:
    assert VECTORS["presets"].keys() == PRESETS.keys()
    for name, expected in VECTORS["presets"].items():
        data = PRESETS[name](VECTORS["preset_size"])
        for texel in expected["texels"]:
            assert np.allclose(data[texel["row"], texel["col"]], texel["rgb"], rtol=1e-12, atol=0), name
        assert _close(isotropy_error(data), expected["isotropy_error"]), name
        assert is_isotropic(data) == expected["isotropic"], name


if __name__ == "__main__":
    if sys.argv[1:] == ["--write"]:
        VECTOR_FILE.write_text(json.dumps(build_vectors(), indent=1) + "\n")
        print(f"wrote {VECTOR_FILE}")
    else:
        print("usage: python tests/vectors/test_ndf_vectors.py --write", file=sys.stderr)
