"""The display transform's GLSL (`static/shaders/display.glsl`): tone-map names and sources.

Linear radiance becomes 8-bit display values in exactly one GLSL function, `displayEncode`
(× 2^exposure, tone map, sRGB). The editor calls it in the view's fragment stage
(`DISPLAY_OUTPUT`); the server runs it as a full-screen pass over any float image
(`render.gl_display`), so thumbnails, the CLI and the editor show the same pixels.
"""

from __future__ import annotations

from ..errors import InputError
from .shaders import PRECISION_BLOCK, VERSION_LINE, ShaderVariant, read_chunk, stage_chunks

TONE_MAPS = ("neutral", "linear", "aces", "agx")
DEFAULT_TONE_MAP = "neutral"
DISPLAY_CHUNK = "display.glsl"
PASS_CHUNKS = {"vertex": ("display_pass.vert",), "fragment": (DISPLAY_CHUNK, "display_pass.frag")}


def check_tone_map(name: str) -> str:
    """`name` if it is a tone map, else an InputError naming the field `tone_map`."""
    if name not in TONE_MAPS:
        raise InputError(f"unknown tone map {name!r} (use one of {', '.join(TONE_MAPS)})", "tone_map")
    return name


def tone_map_define(name: str) -> str:
    """The define line selecting a tone map in display.glsl."""
    return f"#define TONE_MAP_{check_tone_map(name).upper()} 1\n"


def _body(names: tuple[str, ...]) -> str:
    return "".join(f"// ---- {name}\n{read_chunk(name)}" for name in names)


def display_pass_sources(tone_map: str) -> tuple[str, str]:
    """Vertex and fragment source of the full-screen display pass for one tone map."""
    return (
        VERSION_LINE + PRECISION_BLOCK + _body(PASS_CHUNKS["vertex"]),
        VERSION_LINE + tone_map_define(tone_map) + PRECISION_BLOCK + _body(PASS_CHUNKS["fragment"]),
    )


def straight_to_screen_fragment(variant: ShaderVariant, tone_map: str) -> str:
    """The fragment stage the editor draws its view with: the variant's, with `DISPLAY_OUTPUT`,
    the tone-map define and display.glsl before ndf.frag (static/shaders/README.md)."""
    chunks = stage_chunks(variant, "fragment")
    return (
        VERSION_LINE
        + variant.define_block()
        + "#define DISPLAY_OUTPUT\n"
        + tone_map_define(tone_map)
        + PRECISION_BLOCK
        + _body(chunks[:-1] + (DISPLAY_CHUNK,) + chunks[-1:])
    )
