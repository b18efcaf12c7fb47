"""The reference tier's checkpoints: a render stops at the first one that raises, and the blocks
between them change no pixel (issue 23: cooperative cancellation of abandoned renders)."""

import numpy as np
import pytest

from ndfshade_core.ndf import presets
from ndfshade_core.render import RenderOptions, reference, render

from .helpers import material_from_ndf, sphere_scene

REFERENCE = RenderOptions(tier="reference")


class Stop(Exception):
    """What the test's checkpoint raises (a worker's is JobCancelled)."""


def test_blocks_change_no_pixel_and_a_raising_checkpoint_stops_the_render(monkeypatch: pytest.MonkeyPatch) -> None:
    scene, material = sphere_scene(96), material_from_ndf(presets.beckmann(64, 0.2, 0.4))
    calls: list[int] = []
    monkeypatch.setattr(reference, "MIN_BLOCK", 256)  # many blocks of the sphere's ~4 600 covered points
    blocked = render(scene, material, REFERENCE, checkpoint=lambda: calls.append(1))
    whole = render(scene, material, REFERENCE)  # without a checkpoint: one block
    assert len(calls) >= 4  # the raster's chunk, after it, after the surface points, each block
    assert np.array_equal(blocked, whole)

    def stop_at_second() -> None:
        calls.append(1)
        if len(calls) == 2:
            raise Stop

    calls.clear()
    with pytest.raises(Stop):
        render(scene, material, REFERENCE, checkpoint=stop_at_second)
    assert len(calls) == 2
