"""Material JSON (docs/formats.md, "Formats"): validation naming the field, canonical form, content id.

A material file references its images by a path relative to the file or embeds them as
`data:image/png;base64,` URIs; the diffuse texture may also be a JPEG (`data:image/jpeg;base64,`
or a .jpg path), kept as it came. Once parsed, a `Material` holds the image *bytes*, so it can
be serialized embedded (for the server and share links) and hashed by content.
"""

from __future__ import annotations

import base64
import binascii
import functools
import hashlib
import json
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from .colour import srgb_to_linear
from .errors import InputError
from .fields import read_bool, read_str, read_vec3, require_object
from .imageio import JPEG_MAGIC, decode_jpeg, encode_png16
from .ndf import NORMALIZE_MODES, NormalizedNDF, decode_ndf_bytes, normalize_ndf
from .ndf.io import DEFAULT_MAX_PIXELS, ENCODINGS, PNG_MAGIC
from .ndf.masking import g1_table, g1_table_by_azimuth
from .ndf.resample import for_analysis
from .ndf.symmetry import ISOTROPY_MODES, is_isotropic
from .shading import SPECULAR_CONVENTIONS

MATERIAL_FORMAT = "ndfshade.material/1"
MAX_NAME_LENGTH = 200
MAX_COEFFICIENT = 1e6
DATA_URI_PREFIX = "data:image/png;base64,"
JPEG_URI_PREFIX = "data:image/jpeg;base64,"
TANGENT_SOURCES = ("axis", "uv")

_TOP_FIELDS = {
    "format",
    "name",
    "ka",
    "kd",
    "ks",
    "f0",
    "shadowing",
    "fresnel",
    "ndf",
    "diffuse_texture",
    "tangent",
    "specular_convention",
    "derived",
}
# `derived` is output only: what analysis found (the analytic fit), written by downloads for other
# tools to read, ignored when a material is read back and never part of its content id.
_DERIVED_FIELDS = {"fit"}
_NDF_FIELDS = {"image", "normalize", "encoding", "isotropy"}
_TANGENT_FIELDS = {"source", "axis"}


@dataclass(frozen=True)
class Material:
    """A validated material; images are held as the bytes of their files."""

    ndf_image: bytes
    name: str = "untitled"
    ka: tuple[float, float, float] = (0.0, 0.0, 0.0)
    kd: tuple[float, float, float] = (0.2, 0.2, 0.2)
    ks: tuple[float, float, float] = (1.0, 1.0, 1.0)
    f0: tuple[float, float, float] = (0.04, 0.04, 0.04)
    shadowing: bool = True
    masking: str = "vgroove"  # with shadowing: "vgroove" (seed eq. 2) or "ndf" (derived from the NDF)
    fresnel: bool = True
    specular_convention: str = "seed"
    ndf_normalize: str = "luminance"
    ndf_encoding: str = "linear"
    ndf_isotropy: str = "auto"
    diffuse_texture: bytes | None = None
    tangent_source: str = "axis"
    # t = -x gives b = n x t = -y on a view-facing point of the default camera: a point right of
    # the NDF's centre (or above it) then lights the mesh right of (above) the centre's highlight
    tangent_axis: tuple[float, float, float] = (-1.0, 0.0, 0.0)
    max_pixels: int = field(default=DEFAULT_MAX_PIXELS, compare=False)

    def to_json(self) -> dict[str, Any]:
        """The material as JSON with every image embedded as a data URI.

        `ndf.isotropy` and `specular_convention` appear only when they are not their defaults
        ("auto", "seed"), so materials that never set them keep the content ids they had before
        the fields existed.
        """
        ndf = {"image": self._embedded_ndf(), "normalize": self.ndf_normalize, "encoding": self.ndf_encoding}
        if self.ndf_isotropy != "auto":
            ndf["isotropy"] = self.ndf_isotropy
        optional = {} if self.specular_convention == "seed" else {"specular_convention": self.specular_convention}
        return optional | {
            "format": MATERIAL_FORMAT,
            "name": self.name,
            "ka": list(self.ka),
            "kd": list(self.kd),
            "ks": list(self.ks),
            "f0": list(self.f0),
            "shadowing": "ndf" if self.shadowing and self.masking == "ndf" else self.shadowing,
            "fresnel": self.fresnel,
            "ndf": ndf,
            "diffuse_texture": None if self.diffuse_texture is None else encode_image_uri(self.diffuse_texture),
            "tangent": {"source": self.tangent_source, "axis": list(self.tangent_axis)},
        }

    def _embedded_ndf(self) -> str:
        """The NDF as a PNG data URI; float sources become 16-bit PNG scaled to peak 1.

        That rescaling cancels in luminance/per-channel normalization but would change a
        `none` material's brightness, so such a material is refused rather than altered.
        """
        if (
            not self.ndf_image.startswith(PNG_MAGIC)
            and self.ndf_normalize == "none"
            and decode_ndf_bytes(self.ndf_image, max_pixels=self.max_pixels).max() > 1.0
        ):
            raise InputError(
                "a float NDF with values above 1 cannot be embedded as PNG with "
                "normalize: none; use luminance or per-channel",
                "ndf.image",
            )
        return encode_image_uri(self.ndf_image)

    def content_id(self) -> str:
        """SHA-256 of the canonical JSON in which images stand as hashes of their pixels."""
        return content_id(self)

    def normalized_ndf(self) -> NormalizedNDF:
        """The NDF decoded and normalized as the material asks (cached per material)."""
        return _normalized(self.ndf_image, self.ndf_encoding, self.ndf_normalize, self.max_pixels)

    def uses_isotropic_shortcut(self) -> bool:
        """Whether the renderers skip the tangent frame (cached per NDF): `ndf.isotropy` is "auto"
        and the normalized NDF passes `ndf.symmetry.is_isotropic`."""
        return self.ndf_isotropy == "auto" and _isotropic(
            self.ndf_image, self.ndf_encoding, self.ndf_normalize, self.max_pixels
        )

    def masking_table(self) -> tuple[float, ...] | tuple[tuple[float, ...], ...]:
        """G1 of this material's NDF (cached per NDF): by polar angle (`ndf.masking.g1_table`)
        where the renderers take the NDF as isotropic, else by polar angle and azimuth in the
        tangent frame (`g1_table_by_azimuth`; the same choice as the shaders' tangent frame);
        from the NDF at `ndf.resample.for_analysis`' size."""
        by_azimuth = not self.uses_isotropic_shortcut()
        return _masking_table(self.ndf_image, self.ndf_encoding, self.ndf_normalize, self.max_pixels, by_azimuth)

    def diffuse_texture_linear(self) -> np.ndarray | None:
        """The diffuse texture decoded from sRGB to linear H×W×3, or None."""
        if self.diffuse_texture is None:
            return None
        if self.diffuse_texture.startswith(JPEG_MAGIC):
            return srgb_to_linear(decode_jpeg(self.diffuse_texture, self.max_pixels, "diffuse_texture"))
        return decode_ndf_bytes(
            self.diffuse_texture, encoding="srgb", max_pixels=self.max_pixels, field="diffuse_texture"
        )

    def with_terms(self, shadowing: bool | None = None, fresnel: bool | None = None) -> "Material":
        """A copy with the term switches overridden where given."""
        return replace(
            self,
            shadowing=self.shadowing if shadowing is None else shadowing,
            fresnel=self.fresnel if fresnel is None else fresnel,
        )


@functools.lru_cache(maxsize=32)
def _normalized(image: bytes, encoding: str, mode: str, max_pixels: int) -> NormalizedNDF:
    raw = decode_ndf_bytes(image, encoding=encoding, max_pixels=max_pixels)
    return normalize_ndf(raw, mode)


@functools.lru_cache(maxsize=64)
def _isotropic(image: bytes, encoding: str, mode: str, max_pixels: int) -> bool:
    return is_isotropic(_normalized(image, encoding, mode, max_pixels).data)


@functools.lru_cache(maxsize=32)
def _masking_table(
    image: bytes, encoding: str, mode: str, max_pixels: int, by_azimuth: bool
) -> tuple[float, ...] | tuple[tuple[float, ...], ...]:
    ndf = for_analysis(_normalized(image, encoding, mode, max_pixels).data)
    if by_azimuth:
        return tuple(tuple(float(g) for g in row) for row in g1_table_by_azimuth(ndf))
    return tuple(float(g) for g in g1_table(ndf))


SHADOWING_MODES = {"vgroove": (True, "vgroove"), "ndf": (True, "ndf"), "none": (False, "vgroove")}


def _shadowing(value: Any) -> tuple[bool, str]:
    """`shadowing`: true / "vgroove" (seed eq. 2), "ndf" (derived from the NDF), false / "none"."""
    if isinstance(value, bool):
        return value, "vgroove"
    if isinstance(value, str) and value in SHADOWING_MODES:
        return SHADOWING_MODES[value]
    raise InputError(f"must be true, false or one of {', '.join(SHADOWING_MODES)}", "shadowing")


def parse_material(obj: Any, base_dir: Path | None = None, max_pixels: int = DEFAULT_MAX_PIXELS) -> Material:
    """Validate material JSON; `base_dir=None` refuses image paths (only data URIs).

    The NDF is decoded and normalized here too, so an empty or corrupt NDF is rejected at
    the door rather than at render time.
    """
    require_object(obj, "", _TOP_FIELDS, required={"format", "ndf"})
    if obj["format"] != MATERIAL_FORMAT:
        raise InputError(f"unsupported format {obj['format']!r} (this is {MATERIAL_FORMAT})", "format")
    ndf = require_object(obj["ndf"], "ndf", _NDF_FIELDS, required={"image"})
    tangent = require_object(obj.get("tangent", {}), "tangent", _TANGENT_FIELDS)
    require_object(obj.get("derived", {}), "derived", _DERIVED_FIELDS)
    defaults = Material(ndf_image=b"")
    material = Material(
        ndf_image=read_image(ndf["image"], "ndf.image", base_dir),
        name=read_str(obj.get("name", defaults.name), "name", MAX_NAME_LENGTH),
        ka=_coefficient(obj, "ka", defaults.ka),
        kd=_coefficient(obj, "kd", defaults.kd),
        ks=_coefficient(obj, "ks", defaults.ks),
        f0=read_vec3(obj.get("f0", list(defaults.f0)), "f0", 0.0, 1.0),
        shadowing=_shadowing(obj.get("shadowing", defaults.shadowing))[0],
        masking=_shadowing(obj.get("shadowing", defaults.shadowing))[1],
        fresnel=read_bool(obj.get("fresnel", defaults.fresnel), "fresnel"),
        specular_convention=read_str(
            obj.get("specular_convention", defaults.specular_convention),
            "specular_convention",
            20,
            tuple(SPECULAR_CONVENTIONS),
        ),
        ndf_normalize=read_str(ndf.get("normalize", defaults.ndf_normalize), "ndf.normalize", 20, NORMALIZE_MODES),
        ndf_encoding=read_str(ndf.get("encoding", defaults.ndf_encoding), "ndf.encoding", 20, ENCODINGS),
        ndf_isotropy=read_str(ndf.get("isotropy", defaults.ndf_isotropy), "ndf.isotropy", 20, ISOTROPY_MODES),
        diffuse_texture=None
        if obj.get("diffuse_texture") is None
        else read_image(obj["diffuse_texture"], "diffuse_texture", base_dir, jpeg=True),
        tangent_source=read_str(tangent.get("source", defaults.tangent_source), "tangent.source", 10, TANGENT_SOURCES),
        tangent_axis=_axis(tangent.get("axis", list(defaults.tangent_axis))),
        max_pixels=max_pixels,
    )
    material.normalized_ndf()
    if material.diffuse_texture is not None:
        material.diffuse_texture_linear()
    return material


def load_material(path: str | Path, max_pixels: int = DEFAULT_MAX_PIXELS) -> Material:
    """Read and validate a material file; image paths resolve against its folder."""
    path = Path(path)
    return parse_material(read_json_file(path, "material"), base_dir=path.parent, max_pixels=max_pixels)


def read_json_file(path: Path, what: str) -> Any:
    """Parse a JSON file with a one-line error naming the file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read {what} file {str(path)!r}: {exc.strerror or exc}") from None
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"{what} file {str(path)!r} is not valid JSON: {exc.msg} at line {exc.lineno}") from None


def _reject_constant(name: str) -> None:
    raise InputError(f"{name} is not a valid JSON number")


def read_image(value: Any, field: str, base_dir: Path | None, jpeg: bool = False) -> bytes:
    """Image bytes from a PNG (or, with `jpeg`, JPEG) data URI or, when `base_dir` is given, a relative path."""
    kinds = "data:image/png;base64" + (" or data:image/jpeg;base64" if jpeg else "")
    if not isinstance(value, str) or not value:
        raise InputError(f"must be a {kinds} URI or a file path", field)
    if value.startswith("data:"):
        prefix = next((p for p in (DATA_URI_PREFIX, JPEG_URI_PREFIX)[: 1 + jpeg] if value.startswith(p)), None)
        if prefix is None:
            raise InputError(f"only {kinds.replace(' or ', ', or ')}, URIs are accepted", field)
        try:
            data = base64.b64decode(value[len(prefix) :], validate=True)
        except (binascii.Error, ValueError):
            raise InputError("data URI is not valid base64", field) from None
        magic = PNG_MAGIC if prefix == DATA_URI_PREFIX else JPEG_MAGIC
        if not data.startswith(magic):
            raise InputError(f"data URI does not hold a {'PNG' if magic is PNG_MAGIC else 'JPEG'} image", field)
        return data
    if base_dir is None or "://" in value or value.startswith(("file:", "http:", "https:")):
        raise InputError(f"image references must be embedded {kinds} URIs here", field)
    path = base_dir / value
    try:
        return path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read image {value!r}: {exc.strerror or exc}", field) from None


def data_uri_bytes(uri: str) -> bytes:
    """The bytes of a base64 data URI this module wrote (PNG or JPEG)."""
    return base64.b64decode(uri[uri.index(",") + 1 :])


def encode_image_uri(data: bytes) -> str:
    """Embed image bytes as a data URI (JPEG kept; .npy/TIFF are re-encoded as 16-bit PNG, peak 1)."""
    if data.startswith(JPEG_MAGIC):
        return JPEG_URI_PREFIX + base64.b64encode(data).decode("ascii")
    if not data.startswith(PNG_MAGIC):
        data = encode_png16(decode_ndf_bytes(data))
    return DATA_URI_PREFIX + base64.b64encode(data).decode("ascii")


def canonical_json(value: Any) -> bytes:
    """Deterministic JSON bytes: sorted keys, no spaces, UTF-8, floats in repr form."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")


def image_content_hash(data: bytes) -> str:
    """SHA-256 of an image's decoded pixels, so re-compressed PNGs hash the same; of a JPEG's
    bytes (its pixels depend on the decoder's version)."""
    if data.startswith(JPEG_MAGIC):
        return hashlib.sha256(b"jpeg\0" + data).hexdigest()
    pixels = decode_ndf_bytes(data, max_pixels=2**62)
    digest = hashlib.sha256(f"{pixels.shape}".encode())
    digest.update(np.ascontiguousarray(pixels, dtype="<f8").tobytes())
    return digest.hexdigest()


def content_id(material: Material) -> str:
    """The material's id: first 32 hex digits of SHA-256 over its canonical JSON."""
    document = material.to_json()
    document["ndf"]["image"] = {"sha256": image_content_hash(material.ndf_image)}
    if material.diffuse_texture is not None:
        document["diffuse_texture"] = {"sha256": image_content_hash(material.diffuse_texture)}
    return hashlib.sha256(canonical_json(document)).hexdigest()[:32]


def _coefficient(obj: dict, key: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
    return read_vec3(obj.get(key, list(default)), key, 0.0, MAX_COEFFICIENT)


def _axis(value: Any) -> tuple[float, float, float]:
    axis = read_vec3(value, "tangent.axis", -1e6, 1e6)
    if sum(c * c for c in axis) < 1e-12:
        raise InputError("must not be the zero vector", "tangent.axis")
    return axis
