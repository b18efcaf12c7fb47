"""OpenAPI (JSON Schema) descriptions of the JSON bodies the core validates (documentation only).

The server validates material and scene JSON with the core's parsers, which name the
offending field; these schemas only document the shapes for /docs and API clients.
"""

from __future__ import annotations

from ndfshade_core.environment.spec import BACKGROUNDS, BUILTIN_NAMES
from ndfshade_core.imageio import encode_png16
from ndfshade_core.material import MATERIAL_FORMAT, TANGENT_SOURCES, Material
from ndfshade_core.mesh.builtin import BUILDERS
from ndfshade_core.ndf import NORMALIZE_MODES
from ndfshade_core.ndf.io import ENCODINGS
from ndfshade_core.ndf.presets import beckmann
from ndfshade_core.ndf.symmetry import ISOTROPY_MODES
from ndfshade_core.scene import MAX_LIGHTS
from ndfshade_core.shading import SPECULAR_CONVENTIONS, TIERS

_VEC3 = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
_PNG_URI = {"type": "string", "pattern": "^data:image/png;base64,", "description": "data:image/png;base64,... URI"}
_JPEG_URI = {"type": "string", "pattern": "^data:image/jpeg;base64,", "description": "data:image/jpeg;base64,... URI"}

EXAMPLE_MATERIAL = Material(ndf_image=encode_png16(beckmann(8, 0.4)), name="example").to_json()

MATERIAL_SCHEMA = {
    "type": "object",
    "example": EXAMPLE_MATERIAL,
    "required": ["format", "ndf"],
    "additionalProperties": False,
    "properties": {
        "format": {"type": "string", "enum": [MATERIAL_FORMAT]},
        "name": {"type": "string", "maxLength": 200},
        "ka": _VEC3,
        "kd": _VEC3,
        "ks": _VEC3,
        "f0": _VEC3,
        "shadowing": {"oneOf": [{"type": "boolean"}, {"type": "string", "enum": ["vgroove", "ndf", "none"]}]},
        "fresnel": {"type": "boolean"},
        "specular_convention": {
            "type": "string",
            "enum": list(SPECULAR_CONVENTIONS),
            "description": "seed: S = Li G F / (pi n.l n.v) (default); microfacet: 4 for pi",
        },
        "ndf": {
            "type": "object",
            "required": ["image"],
            "additionalProperties": False,
            "properties": {
                "image": _PNG_URI,
                "normalize": {"type": "string", "enum": list(NORMALIZE_MODES)},
                "encoding": {"type": "string", "enum": list(ENCODINGS)},
                "isotropy": {"type": "string", "enum": list(ISOTROPY_MODES)},
            },
        },
        "diffuse_texture": {"anyOf": [_PNG_URI, _JPEG_URI, {"type": "null"}]},
        "tangent": {
            "type": "object",
            "additionalProperties": False,
            "properties": {"source": {"type": "string", "enum": list(TANGENT_SOURCES)}, "axis": _VEC3},
        },
        "derived": {
            "type": "object",
            "additionalProperties": False,
            "description": "output only (a download's analytic fits): read past, not stored, not in the id",
            "properties": {"fit": {"type": "array", "items": {"type": "object"}}},
        },
    },
}

_LIGHT = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "type": {"type": "string", "enum": ["directional", "point"]},
        "direction": _VEC3,
        "position": _VEC3,
        "color": _VEC3,
        "intensity": {"type": "number"},
    },
}

SCENE_SCHEMA = {
    "type": "object",
    "additionalProperties": False,
    "properties": {
        "mesh": {
            "type": "object",
            "description": '{"builtin": name, ...parameters} or {"id": uploaded mesh id}',
            "properties": {
                "builtin": {"type": "string", "enum": list(BUILDERS)},
                "id": {"type": "string", "pattern": "^[0-9a-f]{32}$"},
            },
        },
        "camera": {
            "type": "object",
            "additionalProperties": False,
            "properties": {"eye": _VEC3, "target": _VEC3, "up": _VEC3, "yfov_deg": {"type": "number"}},
        },
        "lights": {
            "type": "array",
            "items": _LIGHT,
            "minItems": 0,
            "maxItems": MAX_LIGHTS,
            "description": "1 to 4 lights; 0 to 4 with an environment",
        },
        "environment": {
            "anyOf": [
                {"type": "null"},
                {
                    "type": "object",
                    "additionalProperties": False,
                    "description": "exactly one of image and builtin; image is env:<id> of an upload or a data: URI",
                    "properties": {
                        "image": {
                            "anyOf": [{"type": "string", "pattern": "^(env:[0-9a-f]{32}|data:)"}, {"type": "null"}]
                        },
                        "builtin": {"anyOf": [{"type": "string", "enum": list(BUILTIN_NAMES)}, {"type": "null"}]},
                        "intensity": {"type": "number", "minimum": 0, "maximum": 1e6},
                        "rotation_deg": {"type": "number", "minimum": -360, "maximum": 360},
                        "background": {"type": "string", "enum": list(BACKGROUNDS)},
                    },
                },
            ]
        },
        "width": {"type": "integer", "minimum": 1},
        "height": {"type": "integer", "minimum": 1},
        "background": _VEC3,
        "exposure": {"type": "number"},
    },
}

FIT_REQUEST_SCHEMA = {
    "type": "object",
    "example": {"material": EXAMPLE_MATERIAL},
    "required": ["material"],
    "additionalProperties": False,
    "properties": {"material": MATERIAL_SCHEMA},
}

AUTO_REQUEST_SCHEMA = {
    "type": "object",
    "example": {
        "scene": {"width": 32, "height": 32, "mesh": {"builtin": "sphere", "subdivisions": 2}},
        "material": EXAMPLE_MATERIAL,
        "budget_db": 40,
    },
    "required": ["scene", "material"],
    "additionalProperties": False,
    "properties": {
        "scene": SCENE_SCHEMA,
        "material": MATERIAL_SCHEMA,
        "clamp_s": {"type": "boolean"},
        "budget_db": {
            "type": "number",
            "minimum": 0,
            "maximum": 1000,
            "description": "the PSNR (dB) against the reference to meet; default 40",
        },
    },
}

RENDER_REQUEST_SCHEMA = {
    "type": "object",
    "example": {
        "scene": {"width": 32, "height": 32, "mesh": {"builtin": "sphere", "subdivisions": 2}},
        "material": EXAMPLE_MATERIAL,
        "tier": "reference",
    },
    "required": ["scene", "material"],
    "additionalProperties": False,
    "properties": {
        "scene": SCENE_SCHEMA,
        "material": MATERIAL_SCHEMA,
        "tier": {"type": "string", "enum": [*TIERS, "auto"]},
        "clamp_s": {"type": "boolean"},
        "vertex_ndf_coords": {"type": "boolean"},
        "env_samples": {
            "type": "integer",
            "minimum": 1,
            "maximum": 1024,
            "description": "GL tiers: importance samples of the NDF for the environment's specular term; default 64",
        },
        "env_method": {
            "type": "string",
            "enum": ["sampled", "prefiltered"],
            "description": "GL tiers: the environment's specular term by N importance samples per pixel "
            "(sampled, the default) or a split sum of the painted lobe (prefiltered)",
        },
        "budget_db": {
            "type": "number",
            "minimum": 0,
            "maximum": 1000,
            "description": "tier auto only: the PSNR (dB) against the reference to meet; default 40",
        },
    },
}
