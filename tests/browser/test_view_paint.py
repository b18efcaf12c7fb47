"""Paint on the lit view through real pointer events: a dab on the mesh at pixel P puts the
chosen light's specular maximum at P; symmetry, undo and the orbit escape work as on the disk."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.browser
SIZE = 256
KEY = {"type": "directional", "vector": [1, 1, 1], "color": [1, 1, 1], "intensity": 2}
FRONT = {"type": "directional", "vector": [0.2, 0.3, 1], "color": [1, 1, 1], "intensity": 2}
DABS = [(150, 100), (96, 150), (170, 170)]  # (column, row) on the 256² canvas


def prepare(editor, symmetry: str = "none") -> None:
    """Empty NDF, specular only, two lights, small sharp brush, paint-on-view on (by the page's controls)."""
    editor.set_state({"params": {"ka": [0, 0, 0], "kd": [0, 0, 0]}, "scene": {"lights": [KEY, FRONT]}})
    editor.page.click("#clear")  # last, so the undo step before a dab is the clear
    editor.page.evaluate(
        """(s) => {
        for (const [id, value] of [["brush-size", 0.03], ["brush-hardness", 0], ["brush-opacity", 1]]) {
            document.getElementById(id).value = String(value);
        }
        document.getElementById("symmetry").value = s;
    }""",
        symmetry,
    )
    editor.page.check("#view-paint")
    editor.page.select_option("#view-paint-light", "1")  # L2
    editor.idle()


def click_pixel(editor, column: int, row: int, modifiers: str = "") -> None:
    point = editor.call("([j, i]) => window.ndfshade.viewToClient(j, i)", [column, row])
    editor.page.mouse.move(point["x"], point["y"])
    editor.page.mouse.down()
    editor.page.mouse.up()
    editor.idle()


def specular_peak(editor, light: dict) -> tuple[int, int]:
    """(column, row) of the brightest pixel with only `light` on."""
    lights = editor.state()["scene"]["lights"]
    editor.set_state({"scene": {"lights": [light]}})
    image = editor.render_float(SIZE, SIZE)
    editor.set_state({"scene": {"lights": lights}})
    row, column = np.unravel_index(np.argmax(image[..., :3].sum(-1)), image.shape[:2])
    return int(column), int(row)


def test_a_dab_on_the_mesh_puts_the_lights_highlight_under_the_brush(editor, capsys):
    """Each of DABS on one page (off-centre both ways, so a flipped or swapped axis misses), the NDF
    cleared before each, so no dab lights another's pixel."""
    for dab in DABS:
        prepare(editor)
        click_pixel(editor, *dab)
        state = editor.state()
        assert state["normalization"]["error"] is None and state["canUndo"], f"dab {dab} painted the NDF as one edit"
        column, row = specular_peak(editor, FRONT)
        distance = float(np.hypot(column - dab[0], row - dab[1]))
        with capsys.disabled():
            print(f"\ndab at {dab}: L2's specular maximum at {(column, row)}, {distance:.2f} px away")
        assert distance <= 3.0, dab
        # the other light's highlight of the same disk point lies elsewhere: the menu chose L2
        other = specular_peak(editor, KEY)
        assert np.hypot(other[0] - dab[0], other[1] - dab[1]) > 10, dab


def test_symmetry_undo_and_the_background(editor):
    prepare(editor, "mirror-x")
    before = editor.texels().copy()
    click_pixel(editor, 4, 4)  # the backdrop: nothing painted, no undo step
    assert np.array_equal(editor.texels(), before)
    click_pixel(editor, *DABS[0])
    painted = editor.texels().astype(int)
    assert painted.max() > 0 and np.array_equal(painted, painted[:, ::-1]), "mirror x applies to view dabs"
    editor.page.keyboard.press("Control+z")
    editor.idle()
    assert np.array_equal(editor.texels(), before), "the dab is one undo step"
    editor.page.keyboard.press("Control+z")
    editor.idle()
    assert editor.texels().max() > 0, "the next undo step is the clear, not the click on the backdrop"


def test_drag_paints_and_alt_drag_orbits(editor):
    prepare(editor)
    view = editor.state()["view"]
    start = editor.call("([j, i]) => window.ndfshade.viewToClient(j, i)", [110, 128])
    end = editor.call("([j, i]) => window.ndfshade.viewToClient(j, i)", [150, 128])
    page = editor.page
    page.mouse.move(start["x"], start["y"])
    page.mouse.down()
    page.mouse.move(end["x"], end["y"], steps=8)
    page.mouse.up()
    editor.idle()
    state = editor.state()
    assert state["view"] == view and state["normalization"]["error"] is None
    page.keyboard.down("Alt")
    page.mouse.move(start["x"], start["y"])
    page.mouse.down()
    page.mouse.move(end["x"], end["y"], steps=4)
    page.mouse.up()
    page.keyboard.up("Alt")
    editor.idle()
    assert editor.state()["view"]["yaw"] != view["yaw"]


def test_uv_tangents_are_fetched_before_the_first_dab_on_an_isotropic_ndf(editor):
    """An isotropic NDF needs no tangents, so the mesh comes without them; the view's frame
    (tangents from UVs) must still be the one the dab is painted in."""
    editor.call("() => window.ndfshade.loadPreset('beckmann', {mx: 0.3, my: 0.3})")
    editor.idle()
    editor.page.select_option("#tangent-source", "uv")
    editor.idle()
    assert not editor.state()["variant"]["tangentFromUv"]  # isotropic: the mesh was not asked for tangents
    prepare(editor)
    point = editor.call("([j, i]) => window.ndfshade.viewToClient(j, i)", list(DABS[0]))
    editor.page.mouse.move(point["x"], point["y"])  # hovering asks for the tangents
    editor.idle()
    click_pixel(editor, *DABS[0])
    assert editor.state()["variant"]["tangentFromUv"]
    column, row = specular_peak(editor, FRONT)
    assert np.hypot(column - DABS[0][0], row - DABS[0][1]) <= 3.0
