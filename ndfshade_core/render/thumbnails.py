"""Material thumbnails: one fixed, flattering scene per builtin mesh, rendered on the warm GL
renderer of the calling thread/process (the server's workers call `render_thumbnail`).
An uploaded mesh gets the sphere's lights and a camera framing its bounding sphere. Every scene is
lit by the key/fill/rim rig and the builtin studio environment (`THUMBNAIL_ENVIRONMENT`). The
default tier is `auto` (`ndfshade_core/render/auto.py`) at `THUMBNAIL_BUDGET_DB`, which also picks the
environment's sample count N unless `env_samples` is given; the choice and N are written into the
PNG as iTXt chunks (`TIER_CHUNK`, `SAMPLES_CHUNK`: the N, or "auto: prefiltered" where auto lit the
environment by the split sum), so a cached thumbnail still says what drew it.
"""

from __future__ import annotations

import functools
import math
from dataclasses import replace

from ..environment.sampling import check_env_samples
from ..environment.spec import EnvironmentSpec
from ..errors import InputError
from ..imageio import encode_png8
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..options import DEFAULT_ENV_SAMPLES, RenderOptions
from ..scene import Camera, Light, MeshSpec, Scene
from . import render
from .auto import choose_tier
from .display import DEFAULT_TONE_MAP, check_tone_map
from .shaders import select_variant

THUMBNAIL_MESHES: dict[str, tuple[MeshSpec, Camera]] = {
    "sphere": (MeshSpec("sphere", (("subdivisions", 5),)), Camera(eye=(0.0, 0.0, 4.2), yfov_deg=30.0)),
    "torus": (MeshSpec("torus", ()), Camera(eye=(0.0, 2.2, 2.6), yfov_deg=38.0)),
    "plane": (MeshSpec("plane", (("segments", 8),)), Camera(eye=(0.0, -2.4, 2.4), yfov_deg=42.0)),
    "cloth": (MeshSpec("cloth", (("resolution", 160),)), Camera(eye=(0.0, -1.8, 3.0), yfov_deg=44.0)),
}
# Key (upper right, front), cool fill (left), rim (upper left, behind): the editor's default rig.
THUMBNAIL_LIGHTS = (
    Light(vector=(1.0, 1.2, 1.4), intensity=2.5),
    Light(vector=(-1.2, 0.2, 0.6), color=(0.85, 0.9, 1.0), intensity=0.6),
    Light(vector=(-0.6, 0.7, -1.2), intensity=1.5),
)
THUMBNAIL_BACKGROUND = (0.03, 0.03, 0.035)
# The studio at 0.35 beside the rig: metals get soft boxes to reflect while the rig's highlights,
# which show the painted lobe's shape, stay on top; the backdrop stays the plain dark colour.
THUMBNAIL_ENVIRONMENT = EnvironmentSpec(builtin="studio", intensity=0.35, background="colour")
MAX_ENV_SAMPLES = 256  # a thumbnail's N at most: auto's largest choice (1024² at N = 1024 takes minutes)
SCENE_VERSION = 4  # the thumbnail scene's version (server cache keys); 2: the studio environment,
# 3: auto may light it prefiltered; 4: the prefiltered isotropic lobe read along the plane of incidence
SIZE_RANGE = (16, 2048)
THUMBNAIL_TIERS = ("auto", "ndf", "vertex", "pixel", "reference")
DEFAULT_THUMBNAIL_TIER = "auto"
THUMBNAIL_BUDGET_DB = 40.0  # the editor's auto budget (static/js/ui/trade-panel.js AUTO_BUDGET_DB)
TIER_CHUNK = "ndfshade:tier"  # iTXt key of an auto thumbnail: "auto: <tier> (<reason>)"
# iTXt key: the environment's sample count N drawn with ("auto: N" when auto chose)
SAMPLES_CHUNK = "ndfshade:env_samples"
FRAMING_DIRECTION = (0.0, 0.3, 1.0)  # an uploaded mesh is seen from the front, a little above
FRAMING_FOV_DEG = 30.0
FRAMING_MARGIN = 1.08


def thumbnail_scene(size: int = 256, mesh: str = "sphere") -> Scene:
    """The square thumbnail scene for one of the builtin meshes."""
    if mesh not in THUMBNAIL_MESHES:
        raise InputError(f"unknown thumbnail mesh {mesh!r} (use one of {', '.join(THUMBNAIL_MESHES)})", "mesh")
    if not (isinstance(size, int) and SIZE_RANGE[0] <= size <= SIZE_RANGE[1]):
        raise InputError(f"must be an integer from {SIZE_RANGE[0]} to {SIZE_RANGE[1]}", "size")
    spec, camera = THUMBNAIL_MESHES[mesh]
    return Scene(
        mesh=spec,
        camera=camera,
        lights=THUMBNAIL_LIGHTS,
        width=size,
        height=size,
        background=THUMBNAIL_BACKGROUND,
        environment=THUMBNAIL_ENVIRONMENT,
    )


def check_thumbnail_samples(value: object) -> int:
    """`value` if it is a thumbnail's sample count N (1 to MAX_ENV_SAMPLES), else an error naming env_samples."""
    count = check_env_samples(value)
    if count > MAX_ENV_SAMPLES:
        raise InputError(f"must be an integer from 1 to {MAX_ENV_SAMPLES} for a thumbnail", "env_samples")
    return count


def framing_camera(mesh: MeshData) -> Camera:
    """A camera that sees the whole bounding sphere of `mesh` (Y up), with a small margin."""
    centre, radius = mesh.bounding_sphere
    radius = radius if radius > 0 else 1.0
    distance = FRAMING_MARGIN * radius / math.sin(math.radians(FRAMING_FOV_DEG) / 2)
    direction = [c / math.hypot(*FRAMING_DIRECTION) for c in FRAMING_DIRECTION]
    x, y, z = (float(c + distance * d) for c, d in zip(centre, direction))
    target = (float(centre[0]), float(centre[1]), float(centre[2]))
    return Camera(eye=(x, y, z), target=target, yfov_deg=FRAMING_FOV_DEG)


@functools.lru_cache(maxsize=len(THUMBNAIL_MESHES))
def thumbnail_mesh(mesh: str) -> MeshData:
    """The builtin mesh, built once per process (the same object keeps GPU buffers warm)."""
    return build_mesh(THUMBNAIL_MESHES[mesh][0])


def render_thumbnail(
    material: Material,
    size: int = 256,
    mesh: str = "sphere",
    tier: str = DEFAULT_THUMBNAIL_TIER,
    tone_map: str = DEFAULT_TONE_MAP,
    uploaded: MeshData | None = None,
    env_samples: int | None = None,
) -> bytes:
    """An 8-bit sRGB PNG of `material` on the thumbnail scene, or on `uploaded` (`mesh` is then its
    id), through the display pass; tier `auto` renders in `auto.choose_tier`'s tier (and N, unless
    `env_samples` fixes it) for this scene and names it in the PNG's `TIER_CHUNK`. Without auto, N
    is `env_samples` or the default; the N drawn with is in `SAMPLES_CHUNK`."""
    from .gl_display import display_pixels  # loads OpenGL: only when a thumbnail is drawn

    if tier not in THUMBNAIL_TIERS:
        raise InputError(f"unknown tier {tier!r} (use one of {', '.join(THUMBNAIL_TIERS)})", "tier")
    check_tone_map(tone_map)
    if env_samples is not None:
        check_thumbnail_samples(env_samples)
    if uploaded is None:
        scene = thumbnail_scene(size, mesh)
    else:
        scene = replace(
            thumbnail_scene(size),
            mesh=MeshSpec(builtin=None, parameters=(), mesh_id=mesh),
            camera=framing_camera(uploaded),
        )
    built = thumbnail_mesh(mesh) if uploaded is None else uploaded
    options = RenderOptions(tier="pixel" if tier == "auto" else tier, env_samples=env_samples or DEFAULT_ENV_SAMPLES)
    text = {}
    if tier == "auto":
        choice = choose_tier(scene, material, THUMBNAIL_BUDGET_DB, built, env_samples=env_samples)
        text = {TIER_CHUNK: f"auto: {choice.tier} ({choice.reason})"}
        options = choice.applied(options)
        if env_samples is None and choice.env_method == "prefiltered":
            text[SAMPLES_CHUNK] = "auto: prefiltered"
        elif env_samples is None and choice.env_samples is not None:
            text[SAMPLES_CHUNK] = f"auto: {choice.env_samples}"
    if options.tier != "reference" and select_variant(scene, material, options, built).variant.env_samples:
        text.setdefault(SAMPLES_CHUNK, str(options.env_samples))
    image = render(scene, material, options, built)
    return encode_png8(display_pixels(image, scene.exposure, tone_map), text)
