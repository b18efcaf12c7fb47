"""The core's JSON formats (material, scene) as Pydantic types: the shape the server checks and publishes.

A shape fixes what JSON types, keys and enumerations a document may have (each enumeration is
the core's own constant); it validates into the plain dict it was given, which the core's
parsers (`ndfshade_core.material.parse_material`, `ndfshade_core.scene.parse_scene`) then read
for meaning: value ranges, references, images and rules between fields. So the core stays the
one place that knows what a material means, and the OpenAPI schema is these types themselves.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BeforeValidator, ConfigDict, Field, PlainValidator, with_config
from pydantic_core import PydanticCustomError
from typing_extensions import NotRequired, TypedDict

from ndfshade_core.environment.spec import BACKGROUNDS, BUILTIN_NAMES
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import MATERIAL_FORMAT, MAX_NAME_LENGTH, SHADOWING_MODES, TANGENT_SOURCES, Material
from ndfshade_core.ndf import NORMALIZE_MODES
from ndfshade_core.ndf.io import ENCODINGS
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.ndf.symmetry import ISOTROPY_MODES
from ndfshade_core.scene import LIGHT_TYPES, MAX_LIGHTS, MESH_PARAMETERS
from ndfshade_core.shading import SPECULAR_CONVENTIONS

# strict: no string is a number and no number a boolean; finite: 1e999 is refused like NaN
SHAPE = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False)
EXAMPLE_MATERIAL = Material(ndf_image=encode_png16(beckmann(8, 0.4)), name="example").to_json()


def _whole(value: Any) -> Any:
    """A float without fraction as the int it equals (JSON Schema's `integer`: 2.0 is one)."""
    return int(value) if isinstance(value, float) and value.is_integer() else value


def _shadowing(value: Any) -> bool | str:
    """`shadowing`: a boolean or one of the core's masking modes (exactly: 1 is not true)."""
    if isinstance(value, bool) or (isinstance(value, str) and value in SHADOWING_MODES):
        return value
    modes = ", ".join(SHADOWING_MODES)
    raise PydanticCustomError("shadowing_mode", "must be true, false or one of {modes}", {"modes": modes})


Integer = Annotated[int, BeforeValidator(_whole)]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
if TYPE_CHECKING:  # the checker sees strings; at run time Literals of the core's names validate and document them
    ShadowingMode = Any
    Normalize = str
    Encoding = str
    Isotropy = str
    TangentSource = str
    Convention = str
    Format = str
    LightType = str
    MeshBuiltin = str
    EnvironmentBuiltin = str
    Background = str
else:
    ShadowingMode = Literal[(True, False, *SHADOWING_MODES)]
    Normalize, Encoding, Isotropy = Literal[NORMALIZE_MODES], Literal[ENCODINGS], Literal[ISOTROPY_MODES]
    TangentSource, Convention = Literal[TANGENT_SOURCES], Literal[tuple(SPECULAR_CONVENTIONS)]
    Format = Literal[MATERIAL_FORMAT]
    LightType, MeshBuiltin = Literal[LIGHT_TYPES], Literal[tuple(MESH_PARAMETERS)]
    EnvironmentBuiltin, Background = Literal[BUILTIN_NAMES], Literal[BACKGROUNDS]
Shadowing = Annotated[
    bool | str,
    PlainValidator(_shadowing, json_schema_input_type=ShadowingMode),
    Field(description="true / vgroove: the seed's V-groove G; ndf: G1 derived from the NDF; false / none: G = 1"),
]
PngUri = Annotated[str, Field(description="a data:image/png;base64,... URI")]


@with_config(SHAPE)
class NdfShape(TypedDict):
    """The painted NDF: its image and how it is read."""

    image: PngUri
    normalize: NotRequired[Normalize]
    encoding: NotRequired[Encoding]
    isotropy: NotRequired[Isotropy]


@with_config(SHAPE)
class TangentShape(TypedDict):
    """Where the tangent frame comes from: a fixed axis or the mesh's UVs."""

    source: NotRequired[TangentSource]
    axis: NotRequired[Vec3]


@with_config(SHAPE)
class DerivedShape(TypedDict):
    """Output only (a download's analytic fits): read past, not stored, not part of the id."""

    fit: NotRequired[list[dict[str, Any]]]


@with_config(ConfigDict(**SHAPE, json_schema_extra={"examples": [EXAMPLE_MATERIAL]}))
class MaterialShape(TypedDict):
    """A material (docs/formats.md), images embedded as data URIs."""

    format: Format
    ndf: NdfShape
    name: NotRequired[Annotated[str, Field(max_length=MAX_NAME_LENGTH)]]
    ka: NotRequired[Vec3]
    kd: NotRequired[Vec3]
    ks: NotRequired[Vec3]
    f0: NotRequired[Vec3]
    shadowing: NotRequired[Shadowing]
    fresnel: NotRequired[bool]
    specular_convention: NotRequired[
        Annotated[Convention, Field(description="seed: S = Li G F / (pi n.l n.v) (default); microfacet: 4 for pi")]
    ]
    diffuse_texture: NotRequired[Annotated[str | None, Field(description="a PNG or JPEG data URI, or null")]]
    tangent: NotRequired[TangentShape]
    derived: NotRequired[DerivedShape]


def builtin_parameters() -> dict[str, tuple[type, list[str]]]:
    """Every builtin mesh parameter: its kind (int or float) and the meshes it applies to."""
    found: dict[str, tuple[type, list[str]]] = {}
    for mesh, parameters in MESH_PARAMETERS.items():
        for key, (kind, _, _) in parameters.items():
            found.setdefault(key, (kind, []))[1].append(mesh)
    return found


def _mesh_parameters() -> dict[str, Any]:
    """Every builtin mesh's parameters as optional keys, each naming the meshes it applies to."""
    return {
        key: NotRequired[
            Annotated[Integer if kind is int else float, Field(description=f"parameter of: {', '.join(names)}")]
        ]
        for key, (kind, names) in builtin_parameters().items()
    }


if TYPE_CHECKING:
    MeshShape = dict[str, Any]
else:
    MeshShape = with_config(
        ConfigDict(**SHAPE, json_schema_extra={"description": '{"builtin": name, ...parameters} or {"id": mesh id}'})
    )(
        TypedDict(
            "MeshShape",
            {
                "builtin": NotRequired[MeshBuiltin],
                "id": NotRequired[Annotated[str, Field(description="an uploaded mesh's id (32 hex digits)")]],
                **_mesh_parameters(),
            },
        )
    )


@with_config(SHAPE)
class CameraShape(TypedDict):
    """A look-at perspective camera."""

    eye: NotRequired[Vec3]
    target: NotRequired[Vec3]
    up: NotRequired[Vec3]
    yfov_deg: NotRequired[float]


@with_config(SHAPE)
class LightShape(TypedDict):
    """A directional light (`direction`, towards the light) or a point light (`position`)."""

    type: NotRequired[LightType]
    direction: NotRequired[Vec3]
    position: NotRequired[Vec3]
    color: NotRequired[Vec3]
    intensity: NotRequired[float]


@with_config(SHAPE)
class EnvironmentShape(TypedDict):
    """Environment lighting: exactly one of `image` and `builtin`."""

    image: NotRequired[Annotated[str | None, Field(description="env:<id> of an uploaded environment or a data: URI")]]
    builtin: NotRequired[EnvironmentBuiltin | None]
    intensity: NotRequired[float]
    rotation_deg: NotRequired[float]
    background: NotRequired[Background]


@with_config(SHAPE)
class SceneShape(TypedDict):
    """Everything but the material (docs/formats.md): mesh, camera, lights, environment, image size."""

    mesh: NotRequired[MeshShape]
    camera: NotRequired[CameraShape]
    lights: NotRequired[
        Annotated[
            list[LightShape],
            Field(
                max_length=MAX_LIGHTS, description=f"1 to {MAX_LIGHTS} lights, 0 to {MAX_LIGHTS} with an environment"
            ),
        ]
    ]
    environment: NotRequired[EnvironmentShape | None]
    width: NotRequired[Integer]
    height: NotRequired[Integer]
    background: NotRequired[Vec3]
    exposure: NotRequired[float]
