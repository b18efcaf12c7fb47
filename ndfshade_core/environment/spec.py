"""The scene's optional `"environment"` field (docs/environment.md, "Environment lighting"), validated.

    {"image": PATH | "data:..." | "env:<id>" | null, "builtin": NAME | null,
     "intensity": 1.0, "rotation_deg": 0, "background": "environment" | "blurred" | "colour"}

Exactly one of `image` and `builtin`. Radiance arriving from world direction l is
intensity × E(l) in linear RGB, added to the scene's lights. A relative image path resolves
against the scene file's folder; without one (`base_dir=None`, the server) paths are refused and
only `data:` URIs and uploaded environments (`env:<32 hex digits>`, `POST /api/environments`) work.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import InputError
from ..fields import read_number, read_str, require_object

BACKGROUNDS = ("environment", "blurred", "colour")
BUILTIN_NAMES = ("studio", "overcast", "sunset")
MAX_INTENSITY = 1e6
UPLOAD_PREFIX = "env:"
DATA_PREFIX = "data:"
MAX_IMAGE_STRING = 64 * 1024 * 1024
FIELD = "environment"


@dataclass(frozen=True)
class EnvironmentSpec:
    """Where the environment's radiance comes from and how it is placed and shown."""

    image: str | None = None
    builtin: str | None = None
    intensity: float = 1.0
    rotation_deg: float = 0.0
    background: str = "environment"

    @property
    def upload_id(self) -> str | None:
        """The content id of an uploaded environment (`env:<id>`), else None."""
        if self.image is not None and self.image.startswith(UPLOAD_PREFIX):
            return self.image[len(UPLOAD_PREFIX) :]
        return None


def parse_environment(value: Any, base_dir: Path | None = None) -> EnvironmentSpec | None:
    """Validate the `environment` field (None/null: no environment); errors name the field."""
    if value is None:
        return None
    require_object(value, FIELD, {"image", "builtin", "intensity", "rotation_deg", "background"})
    image, builtin = value.get("image"), value.get("builtin")
    if (image is None) == (builtin is None):
        raise InputError("give exactly one of `image` and `builtin`", FIELD)
    if builtin is not None:
        builtin = read_str(builtin, f"{FIELD}.builtin", 40, BUILTIN_NAMES)
    else:
        image = _image(read_str(image, f"{FIELD}.image", MAX_IMAGE_STRING), base_dir)
    return EnvironmentSpec(
        image=image,
        builtin=builtin,
        intensity=read_number(value.get("intensity", 1.0), f"{FIELD}.intensity", 0.0, MAX_INTENSITY),
        rotation_deg=read_number(value.get("rotation_deg", 0.0), f"{FIELD}.rotation_deg", -360.0, 360.0),
        background=read_str(value.get("background", "environment"), f"{FIELD}.background", 20, BACKGROUNDS),
    )


def environment_to_json(spec: EnvironmentSpec) -> dict[str, Any]:
    """Canonical JSON of the field: every key written, the unused source as null."""
    return {
        "image": spec.image,
        "builtin": spec.builtin,
        "intensity": spec.intensity,
        "rotation_deg": spec.rotation_deg,
        "background": spec.background,
    }


def _image(image: str, base_dir: Path | None) -> str:
    field = f"{FIELD}.image"
    if image.startswith(UPLOAD_PREFIX):
        digits = image[len(UPLOAD_PREFIX) :]
        if len(digits) != 32 or any(c not in "0123456789abcdef" for c in digits):
            raise InputError("must be env: and a 32-digit lowercase hex environment id", field)
        return image
    if image.startswith(DATA_PREFIX):
        return image
    if not image:
        raise InputError("must not be empty", field)
    if base_dir is None:
        raise InputError(
            "environment files must be uploaded (POST /api/environments) and named as "
            "env:<id>, or sent as a data: URI, not referenced by path",
            field,
        )
    return str(base_dir / image)
