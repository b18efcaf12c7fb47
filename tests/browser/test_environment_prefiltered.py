"""The editor's renderer with the `prefiltered` environment method (M and the table built in the
module worker from the JS port) against the server's GL tier built by Python, same scene: ≥ 40 dB
on the mesh. (The whole frame under the studio at this view measures 37.5 dB for both methods,
sampled too: the background's edge pixels differ between the browser and the server.)"""

from __future__ import annotations

import base64

import numpy as np
import pytest

from ndfshade_core.material import parse_material
from ndfshade_core.metrics import psnr
from ndfshade_core.render import RenderOptions, render
from ndfshade_core.scene import parse_scene

from .pages import display
from .test_environment import pick

pytestmark = pytest.mark.browser
WIDTH, HEIGHT = 96, 80


@pytest.mark.parametrize("builtin, rotation", [("sunset", "70"), ("studio", "-30")])
def test_browser_prefiltered_matches_the_server_gl(editor, builtin, rotation):
    pick(editor, builtin)
    editor.page.fill("#environment-rotation", rotation)
    editor.page.dispatch_event("#environment-rotation", "input")
    editor.set_state({"view": {"yaw": 0.5, "pitch": 0.2}})
    editor.idle()
    scene = editor.call("([w, h]) => window.ndfshade.sceneJson(w, h)", [WIDTH, HEIGHT])
    material = editor.call("() => window.ndfshade.materialJson()")
    answer = editor.page.evaluate("([w, h]) => window.ndfshade.renderFloatPrefiltered(w, h, 'pixel')", [WIDTH, HEIGHT])
    mine = np.frombuffer(base64.b64decode(answer["pixels"]), dtype=np.float32).reshape(HEIGHT, WIDTH, 4)
    theirs = render(parse_scene(scene), parse_material(material), RenderOptions(tier="pixel", env_method="prefiltered"))
    mine_sampled = editor.render_float(WIDTH, HEIGHT, "pixel")
    sampled = render(parse_scene(scene), parse_material(material), RenderOptions(tier="pixel"))
    exposure = scene["exposure"]
    covered = (mine[..., 3] > 0) & (theirs[..., 3] > 0)
    on_mesh = psnr(display(mine, exposure)[covered], display(theirs, exposure)[covered])
    print(
        f"{builtin}: browser against server, "
        f"prefiltered {psnr(display(mine, exposure), display(theirs, exposure)):.1f} dB "
        f"({on_mesh:.1f} dB on the mesh; M and the table built in the worker in {answer['ms']:.0f} ms), "
        f"sampled {psnr(display(mine_sampled, exposure), display(sampled, exposure)):.1f} dB"
    )
    assert 0.2 < covered.mean() < 0.9
    assert on_mesh >= 40.0
    # and it is the prefiltered path that matches: the browser's prefiltered frame is not the server's sampled one
    assert psnr(display(mine, exposure)[covered], display(sampled, exposure)[covered]) < on_mesh - 3.0
