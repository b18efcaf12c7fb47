"""Helpers for the browser suite: launch settings, an opened editor page and its hook calls."""

from __future__ import annotations

import base64
from dataclasses import dataclass, field

import numpy as np

CHROMIUM = "/usr/bin/chromium"
LAUNCH_FLAGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
VIEWPORT = {"width": 1280, "height": 800}
# the view draws the prefiltered build of the lobe it shows (not N = 16 while one is built)
PREFILTER_CURRENT = "() => { const p = window.ndfshade.prefilter(); return p.drawable && p.current; }"


@dataclass
class Editor:
    """A page with the editor loaded, plus what its console said."""

    page: object
    context: object
    errors: list = field(default_factory=list)

    def call(self, expression: str, *args):
        """Evaluate a function expression in the page (args passed as JSON)."""
        return self.page.evaluate(expression, *args)

    def idle(self) -> None:
        self.page.evaluate("() => window.ndfshade.idle()")

    def state(self) -> dict:
        return self.page.evaluate("() => window.ndfshade.getState()")

    def set_state(self, patch: dict) -> None:
        self.page.evaluate("(p) => window.ndfshade.setState(p)", patch)
        self.idle()

    def wait_prefiltered(self, timeout_ms: int = 180_000) -> None:
        """Until the view holds the prefiltered build of the lobe it draws (app/prefiltered-view.js), then idle."""
        self.page.wait_for_function(PREFILTER_CURRENT, timeout=timeout_ms)
        self.idle()

    def render_float(self, width: int, height: int, tier: str | None = None, full: bool = False) -> np.ndarray:
        """Float32 H×W×4 linear RGB + coverage of the current view, row 0 top (`full`: no term eliminated)."""
        text = self.page.evaluate(
            "([w, h, t, f]) => window.ndfshade.renderFloat(w, h, t ?? undefined, f)", [width, height, tier, full]
        )
        return np.frombuffer(base64.b64decode(text), dtype=np.float32).reshape(height, width, 4)

    def texels(self) -> np.ndarray:
        info = self.state()["ndf"]
        raw = base64.b64decode(self.page.evaluate("() => window.ndfshade.ndfTexels()"))
        return np.frombuffer(raw, dtype=np.uint16).reshape(info["height"], info["width"], 3)


def open_editor(browser, url: str, context=None, canvas=(256, 256), environment: bool = False) -> Editor:
    """Open the editor at `url` in a new context (or `context`), wait until it has drawn. A new
    draft opens lights only (most tests compare with lights-only renders) unless `environment`:
    then under the studio, as a user's does."""
    context = context or browser.new_context(viewport=VIEWPORT)
    page = context.new_page()
    editor = Editor(page=page, context=context)
    page.on("console", lambda message: message.type == "error" and editor.errors.append(message.text))
    page.on("pageerror", lambda error: editor.errors.append(str(error)))
    if canvas:  # fixed before the first frame, which would otherwise be drawn at the window's size
        page.add_init_script(f"window.ndfshadeCanvasSize = [{int(canvas[0])}, {int(canvas[1])}];")
    if not environment:
        page.add_init_script("window.ndfshadeLightsOnly = true;")
    page.goto(url)
    page.wait_for_function(
        "() => !!window.ndfshade", timeout=120_000
    )  # a loaded CI box: a second tab of one context took > 60 s
    editor.idle()
    return editor


def display(linear: np.ndarray, exposure: float = 0.0) -> np.ndarray:
    """Display values of linear RGB (the shared display transform)."""
    from ndfshade_core.colour import display_values

    return display_values(linear[..., :3], exposure)


def checker_png(path) -> None:
    """An sRGB 16×16 two-colour checker (8-bit RGB PNG) for the diffuse texture."""
    import png

    ij = np.add.outer(np.arange(16) // 4, np.arange(16) // 4) % 2
    rows = np.where(ij[..., None] == 1, [230, 120, 40], [30, 90, 200]).astype(np.uint8)
    with open(path, "wb") as handle:
        png.Writer(16, 16, greyscale=False).write(handle, rows.reshape(16, -1).tolist())
