"""M drawn on GL (`gl_prefilter`, env_prefilter.frag) against its float64 definition
(`env_prefiltered.prefiltered_map`) on the shared vectors' NDFs and on the studio: the same sums
but for float32 and the GPU's filtering weights (llvmpipe's 8-bit sub-texel fractions: the measured
worst is 2e-3 of the map's largest value). Build times printed."""

from __future__ import annotations

import time

import numpy as np
import pytest
from OpenGL import GL
from vectors.test_env_prefiltered_vectors import _ndfs, _smooth_map

from ndfshade_core.environment.builtin import builtin_radiance
from ndfshade_core.environment.prefilter import split_environment
from ndfshade_core.ndf.normalize import normalize_ndf
from ndfshade_core.ndf.presets import PRESETS
from ndfshade_core.render.env_prefiltered import MAP_SCALES, map_lobes, prefiltered_map, texel_tangents
from ndfshade_core.render.gl_environment import upload_environment
from ndfshade_core.render.gl_prefilter import PrefilterPass

pytestmark = pytest.mark.gl
TOLERANCE = 5e-3  # of the map's largest value


def _drawn(smooth: np.ndarray, ndf: np.ndarray, axis) -> tuple[np.ndarray, float]:
    """M from the GL pass (stacked as prefiltered_map stacks it) and the build's milliseconds."""
    textures = upload_environment(smooth)  # smooth has no sparse texels left to split off
    try:
        began = time.perf_counter()
        width, lobes = map_lobes(ndf)
        texture = PrefilterPass().build(textures.map, textures.texel_solid_angle, lobes, texel_tangents(width, axis))
        GL.glFinish()
        ms = 1e3 * (time.perf_counter() - began)
        drawn = np.empty((len(MAP_SCALES), width // 2, width, 4), np.float32)
        GL.glBindTexture(GL.GL_TEXTURE_3D, texture)
        GL.glGetTexImage(GL.GL_TEXTURE_3D, 0, GL.GL_RGBA, GL.GL_FLOAT, drawn)
        GL.glBindTexture(GL.GL_TEXTURE_3D, 0)
        GL.glDeleteTextures([texture])
    finally:
        textures.delete()
    return drawn[..., :3].reshape(-1, width, 3), ms


def _assert_matches(smooth: np.ndarray, ndf: np.ndarray, axis, what: str) -> None:
    expected = prefiltered_map(smooth, ndf, axis)
    drawn, ms = _drawn(smooth, ndf, axis)
    error = np.abs(drawn - expected).max() / np.abs(expected).max()
    print(f"{what}: GL build {ms:.0f} ms, worst {error:.1e} of the largest value")
    assert drawn.shape == expected.shape
    assert error < TOLERANCE


@pytest.mark.parametrize("name", list(_ndfs()))
def test_the_pass_draws_the_definition_on_the_vector_maps(gl_context, name: str) -> None:
    ndf, axis = _ndfs()[name]
    _assert_matches(split_environment(_smooth_map())[0], ndf, axis, name)


@pytest.mark.parametrize("axis", [None, (0.6, 0.0, 0.8)], ids=["isotropic", "anisotropic"])
def test_the_pass_draws_the_definition_under_the_studio(gl_context, axis) -> None:
    ndf = normalize_ndf(PRESETS["ggx"](64, 0.1, 0.3 if axis else 0.1)).data
    _assert_matches(split_environment(builtin_radiance("studio"))[0], ndf, axis, f"studio, {axis or 'isotropic'}")
