"""The JSON request bodies as Pydantic models: one definition is both their validation and their OpenAPI schema.

A model checks its envelope itself (tier, switches, sample counts, budgets, the solve's size)
and the shape of the material and scene it carries (`shapes`); what a material or a scene
means is the core's to check, so routes hand `material` and `scene`, plain dicts as sent, to
the core's parsers. Rules between envelope fields raise `InputError` naming the field, which
`validation` reports as any other error. Bounds set at run time (`Limits`: name length, image
bytes, render pixels, the solve's largest size) are checked by the routes.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, PlainValidator, model_validator

from ndfshade_core.environment.sampling import MAX_ENV_SAMPLES
from ndfshade_core.errors import InputError
from ndfshade_core.infer.solve import DEFAULT_SMOOTH
from ndfshade_core.options import DEFAULT_ENV_SAMPLES, ENV_METHODS
from ndfshade_core.pathtrace.defaults import DEFAULT_MAX_DEPTH, DEFAULT_SPP
from ndfshade_core.render.display import DEFAULT_TONE_MAP, TONE_MAPS
from ndfshade_core.shading import TIERS

from .shapes import EXAMPLE_MATERIAL, SHAPE, Integer, MaterialShape, SceneShape

DEFAULT_BUDGET_DB = 40.0
MAX_BUDGET_DB = 1000.0
DEFAULT_INFER_SIZE = 64
MIN_INFER_SIZE = 8
MAX_SMOOTH = 1000.0
MAX_COORDINATE = 1e6
TARGET_TYPES = "data:image/png, data:image/jpeg, data:image/x-exr, data:image/vnd.radiance or data:application/x-npy"
DEFAULT_PATHTRACED_SIZE = 256
MIN_PATHTRACED_SIDE = 8
EXAMPLE_SCENE = {"width": 32, "height": 32, "mesh": {"builtin": "sphere", "subdivisions": 2}}

if TYPE_CHECKING:
    Tier = str
    EnvMethod = str
    ToneMap = str
else:
    Tier, EnvMethod, ToneMap = Literal[(*TIERS, "auto")], Literal[ENV_METHODS], Literal[TONE_MAPS]

BudgetDb = Annotated[
    float,
    Field(
        ge=0,
        le=MAX_BUDGET_DB,
        description=f"the PSNR (dB) against the reference to meet; default {DEFAULT_BUDGET_DB:g}",
    ),
]
Coordinate = Annotated[float, Field(ge=-MAX_COORDINATE, le=MAX_COORDINATE)]
Side = Annotated[int, Field(ge=MIN_PATHTRACED_SIDE)]


def _sides(value: Any) -> int | list[int]:
    """`size`: one side or [width, height], whole numbers of at least MIN_PATHTRACED_SIDE (errors name the item)."""
    items = list(value) if isinstance(value, list) else [value]
    if isinstance(value, list) and len(value) != 2:
        raise InputError("must be a side or [width, height]", "")
    for k, item in enumerate(items):
        item = int(item) if isinstance(item, float) and item.is_integer() else item
        where = f"[{k}]" if isinstance(value, list) else ""
        if not isinstance(item, int) or isinstance(item, bool):
            raise InputError(f"must be an integer, got {type(item).__name__}", where)
        if item < MIN_PATHTRACED_SIDE:
            raise InputError(f"must be at least {MIN_PATHTRACED_SIDE}, got {item}", where)
        items[k] = item
    return items if isinstance(value, list) else items[0]


def _config(example: dict[str, Any]) -> ConfigDict:
    """The models' strictness (`shapes.SHAPE`) with an example body for /docs and schemathesis."""
    return ConfigDict(**SHAPE, json_schema_extra={"examples": [example]})


class MaterialRequest(BaseModel):
    """`{"material": ...}`: the body of the analyses of one material (masking table, fits)."""

    model_config = _config({"material": EXAMPLE_MATERIAL})

    material: MaterialShape


class AutoRequest(BaseModel):
    """The auto tier's decision for a scene and a material, without the render."""

    model_config = _config({"scene": EXAMPLE_SCENE, "material": EXAMPLE_MATERIAL, "budget_db": 40})

    scene: SceneShape
    material: MaterialShape
    clamp_s: bool = False
    budget_db: BudgetDb = DEFAULT_BUDGET_DB


class RenderRequest(BaseModel):
    """A float render of a scene and a material in one tier (or the auto tier's choice)."""

    model_config = _config({"scene": EXAMPLE_SCENE, "material": EXAMPLE_MATERIAL, "tier": "reference"})

    scene: SceneShape
    material: MaterialShape
    tier: Tier = "pixel"
    clamp_s: bool = False
    vertex_ndf_coords: bool = False
    env_samples: Annotated[
        int,
        Field(
            ge=1,
            le=MAX_ENV_SAMPLES,
            description="GL tiers: importance samples of the NDF for the environment's specular term; "
            f"default {DEFAULT_ENV_SAMPLES}",
        ),
    ] = DEFAULT_ENV_SAMPLES
    env_method: Annotated[
        EnvMethod,
        Field(
            description="GL tiers: the environment's specular term by N importance samples per pixel "
            "(sampled, the default) or a split sum of the painted lobe (prefiltered)"
        ),
    ] = ENV_METHODS[0]
    budget_db: Annotated[BudgetDb, Field(description="tier auto only: the PSNR (dB) against the reference to meet")] = (
        DEFAULT_BUDGET_DB
    )

    @model_validator(mode="after")
    def _options_fit_the_tier(self) -> RenderRequest:
        """Switches that apply to one kind of tier are refused with another."""
        if self.vertex_ndf_coords and self.tier != "vertex":
            raise InputError("applies to tier vertex only", "vertex_ndf_coords")
        if "budget_db" in self.model_fields_set and self.tier != "auto":
            raise InputError("applies to tier auto only", "budget_db")
        if self.env_method != ENV_METHODS[0] and self.tier == "auto":
            raise InputError("applies to a fixed tier only (auto predicts the sampled method's error)", "env_method")
        return self

    def options(self) -> dict[str, Any]:
        """The render job's options (`queue.jobs.render`): the budget only for tier auto."""
        options = self.model_dump(exclude={"scene", "material", "budget_db"})
        return options | ({"budget_db": self.budget_db} if self.tier == "auto" else {})


class InferRequest(BaseModel):
    """Paint by example: the NDF that makes the reference tier reproduce `image` of `scene`."""

    model_config = ConfigDict(**SHAPE)

    scene: SceneShape
    material: MaterialShape
    image: Annotated[
        str,
        Field(
            description=f"the target as a base64 data URI ({TARGET_TYPES}; the bytes' magic decides), "
            "of the scene's size, at most `infer_pixels` pixels (docs: Limits)"
        ),
    ]
    mask: Annotated[str | None, Field(description="a base64 data URI (PNG or .npy): white pixels are used")] = None
    size: Annotated[
        Integer, Field(ge=MIN_INFER_SIZE, description=f"default {DEFAULT_INFER_SIZE}, at most `infer_ndf_size`")
    ] = DEFAULT_INFER_SIZE
    smooth: Annotated[float, Field(ge=0, le=MAX_SMOOTH, description=f"default {DEFAULT_SMOOTH}")] = DEFAULT_SMOOTH
    sphere: Annotated[
        Annotated[list[Coordinate], Field(min_length=3, max_length=3)] | None,
        Field(
            description="[cx, cy, r], r > 0: the image is a photo of a sphere inside this circle (pixels from the top "
            "left), lit by the scene's directional lights in view space; the scene's mesh and camera are not used"
        ),
    ] = None

    @model_validator(mode="after")
    def _sphere_has_a_radius(self) -> InferRequest:
        """A photographed sphere's circle is not a point."""
        if self.sphere is not None and self.sphere[2] <= 0:
            raise InputError("must be positive", "sphere[2]")
        return self


class PathtracedRequest(BaseModel):
    """A path-traced final render (`ndfshade render --tier pathtraced`) as a long job."""

    # seconds, not minutes: clients and fuzzers that send the example do not hold a worker long
    model_config = _config(
        {"scene": {"mesh": {"builtin": "sphere", "subdivisions": 2}}, "material": EXAMPLE_MATERIAL, "size": 8, "spp": 1}
        | {"max_depth": 2}
    )

    scene: SceneShape
    material: MaterialShape
    size: Annotated[
        int | list[int],
        PlainValidator(_sides, json_schema_input_type=Side | Annotated[list[Side], Field(min_length=2, max_length=2)]),
        Field(
            description=f"the side, or [width, height]; at most `pathtraced_size` (default {DEFAULT_PATHTRACED_SIZE})"
        ),
    ] = DEFAULT_PATHTRACED_SIZE
    spp: Annotated[
        Integer, Field(ge=1, description=f"samples per pixel, at most `pathtraced_spp`; default {DEFAULT_SPP}")
    ] = DEFAULT_SPP
    max_depth: Annotated[
        Integer,
        Field(
            ge=1,
            description=f"path vertices (2: direct light), at most `pathtraced_depth`; default {DEFAULT_MAX_DEPTH}",
        ),
    ] = DEFAULT_MAX_DEPTH
    tone_map: Annotated[ToneMap, Field(description="of the PNG result")] = DEFAULT_TONE_MAP

    def sides(self) -> tuple[int, int]:
        """(width, height) of `size`."""
        return (self.size, self.size) if isinstance(self.size, int) else (self.size[0], self.size[1])
