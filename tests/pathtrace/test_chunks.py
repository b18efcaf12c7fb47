"""The pathtraced tier samples in chunks: progress after each, a callback that raises stops the render
there (the server's cooperative cancel), and watching never changes the image."""

from __future__ import annotations

import numpy as np
import pytest
from core.helpers import material_from_ndf, sphere_scene

from ndfshade_core.ndf import presets
from ndfshade_core.pathtrace.render import render_pathtraced

SCENE = sphere_scene(16, subdivisions=3)
MATERIAL = material_from_ndf(presets.beckmann(32, 0.3), kd=(0.3, 0.3, 0.3))
CHUNK_RAYS = 600  # about 3 samples per pixel of the ~190 covered pixels: several chunks at 12 spp


class Stop(Exception):
    """Raised by the progress callback to stop the render."""


def test_progress_rises_chunk_by_chunk_and_watching_changes_nothing():
    seen: list[tuple[int, int]] = []
    watched = render_pathtraced(
        SCENE,
        MATERIAL,
        spp=12,
        max_depth=2,
        chunk_rays=CHUNK_RAYS,
        progress=lambda done, asked: seen.append((done, asked)),
    )
    unwatched = render_pathtraced(SCENE, MATERIAL, spp=12, max_depth=2, chunk_rays=CHUNK_RAYS)
    done = [d for d, _ in seen]
    assert len(done) >= 3 and done == sorted(set(done)) and done[-1] == 12
    assert {asked for _, asked in seen} == {12}
    np.testing.assert_array_equal(watched, unwatched)


def test_a_callback_that_raises_stops_the_render_after_that_chunk():
    calls: list[int] = []

    def stop_after_first(done: int, asked: int) -> None:
        calls.append(done)
        raise Stop

    with pytest.raises(Stop):
        render_pathtraced(SCENE, MATERIAL, spp=12, max_depth=2, chunk_rays=CHUNK_RAYS, progress=stop_after_first)
    assert len(calls) == 1 and calls[0] < 12
