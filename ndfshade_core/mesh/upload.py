"""What one mesh upload is: the mesh file, the files its glTF names, and the upload options.

`MeshOptions` are read from form fields (each refusal names its field). A plain upload (one
file, default options) is stored as the file itself and keeps the content id of its bytes
(`cache.mesh_id`); any other is stored as one *bundle* (`BUNDLE_TYPE` in the store's type
column): uint32 LE N, N bytes of canonical JSON naming the type, options and resources,
then the mesh file and each resource in name order. Its id hashes the bundle, so the same
bytes with other options are another mesh.
"""

from __future__ import annotations

import hashlib
import json
import math
import struct
from dataclasses import asdict, dataclass, field, replace
from pathlib import PurePosixPath
from typing import Iterable, Mapping

from ..errors import InputError
from .cache import mesh_id
from .limits import ARCHIVE_TYPES, FIELD, FORMATS, normalize_type

BUNDLE_TYPE = "ndfshade.mesh-upload/1"
UP_AXES = ("y", "z")
BOOLEANS = {"true": True, "false": False}
MAX_FILES = 64
MAX_NAME_LENGTH = 255
LENGTH = struct.Struct("<I")


@dataclass(frozen=True)
class MeshOptions:
    """How an upload is adjusted after parsing (see `adjust.apply_options`)."""

    up_axis: str = "y"  # "z": the file is Z-up; rotate it to the Y-up of scenes
    recenter: bool = False  # move the bounding-box centre to the origin, radius 1
    smooth_angle_deg: float | None = None  # recompute normals, smoothing edges bending less than this
    flip_normals: bool = False  # reverse the winding and the normals (inside-out files)

    @property
    def is_default(self) -> bool:
        return self == MeshOptions()


def parse_options(fields: Mapping[str, str | None]) -> MeshOptions:
    """Options from form-field strings (absent or empty fields keep their defaults)."""

    def text(name: str) -> str | None:
        value = fields.get(name)
        return None if value is None or str(value).strip() == "" else str(value).strip().lower()

    def boolean(name: str) -> bool:
        value = text(name)
        if value is None:
            return False
        if value not in BOOLEANS:
            raise InputError("must be true or false", name)
        return BOOLEANS[value]

    up_axis = text("up_axis") or "y"
    if up_axis not in UP_AXES:
        raise InputError("must be y or z (the file's up axis)", "up_axis")
    angle_text = text("smooth_angle_deg")
    angle: float | None = None
    if angle_text is not None:
        try:
            angle = float(angle_text)
        except ValueError:
            raise InputError("must be a number of degrees from 0 to 180", "smooth_angle_deg") from None
        if not (math.isfinite(angle) and 0.0 <= angle <= 180.0):
            raise InputError("must be a number of degrees from 0 to 180", "smooth_angle_deg")
    return MeshOptions(up_axis, boolean("recenter"), angle, boolean("flip_normals"))


@dataclass(frozen=True)
class MeshUpload:
    """A mesh file with the resources its references may name and the options it is loaded with."""

    file_type: str
    data: bytes
    options: MeshOptions = MeshOptions()
    resources: tuple[tuple[str, bytes], ...] = ()  # (name relative to the mesh file's folder, bytes), sorted
    name: str = field(default="", compare=False)  # the mesh file's upload name (not part of the content)

    @property
    def plain(self) -> bool:
        return self.options.is_default and not self.resources

    def keeping(self, names: Iterable[str]) -> MeshUpload:
        """The same upload with only the named resources (those the mesh file really uses)."""
        wanted = set(names)
        return replace(self, resources=tuple(item for item in self.resources if item[0] in wanted))

    def ignored(self, names: Iterable[str]) -> list[str]:
        """Those of the uploaded `names` that are neither the mesh file nor one of its resources."""
        folder = PurePosixPath(self.name).parent
        used = {self.name, *(str(folder / name) for name, _ in self.resources)}
        return [name for name in names if name not in used]

    def stored(self) -> tuple[str, bytes]:
        """(type, bytes) as the store keeps them: the file itself when plain, else a bundle."""
        if self.plain:
            return normalize_type(self.file_type), self.data
        header = json.dumps(
            {
                "type": normalize_type(self.file_type),
                "options": asdict(self.options),
                "resources": [[name, len(data)] for name, data in self.resources],
            },
            sort_keys=True,
            separators=(",", ":"),
        ).encode("utf-8")
        return BUNDLE_TYPE, b"".join(
            [LENGTH.pack(len(header)), header, self.data, *(data for _, data in self.resources)]
        )

    def content_id(self) -> str:
        """The mesh id: `mesh_id` of the file when plain, else SHA-256 over the bundle."""
        if self.plain:
            return mesh_id(self.data, self.file_type)
        kind, bundle = self.stored()
        digest = hashlib.sha256(kind.encode("ascii") + b"\0")
        digest.update(bundle)
        return digest.hexdigest()[:32]

    @property
    def total_bytes(self) -> int:
        return len(self.data) + sum(len(data) for _, data in self.resources)


def from_stored(file_type: str, data: bytes) -> MeshUpload:
    """The upload a store row holds (the inverse of `MeshUpload.stored`)."""
    if file_type != BUNDLE_TYPE:
        return MeshUpload(file_type, data)
    (length,) = LENGTH.unpack_from(data)
    header = json.loads(data[LENGTH.size : LENGTH.size + length])
    offset = LENGTH.size + length
    sizes = [size for _, size in header["resources"]]
    main_size = len(data) - offset - sum(sizes)
    resources, position = [], offset + main_size
    for name, size in header["resources"]:
        resources.append((name, data[position : position + size]))
        position += size
    options = header["options"]
    return MeshUpload(header["type"], data[offset : offset + main_size], MeshOptions(**options), tuple(resources))


def from_parts(parts: list[tuple[str | None, bytes]], options: MeshOptions) -> MeshUpload:
    """The upload from the `file` parts of a form: exactly one mesh file, the rest its resources.

    Names are the parts' file names, checked as relative paths (no `..`, no absolute or drive
    paths, no schemes); a resource is named relative to the mesh file's folder, and one outside
    that folder can never be referenced, so it is left out.
    """
    if not parts:
        raise InputError("no file uploaded", FIELD)
    if len(parts) > MAX_FILES:
        raise InputError(f"{len(parts)} files uploaded; the limit is {MAX_FILES}", FIELD)
    names = [_checked_name(name, len(parts)) for name, _ in parts]
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise InputError(f"two uploaded files are named {repeated[0][:80]!r}", FIELD)
    meshes = [i for i, name in enumerate(names) if _is_mesh(name)]
    if len(parts) == 1:
        meshes = [0]
    if not meshes:
        raise InputError(f"none of the uploaded files is a mesh (supported: {', '.join(FORMATS)})", FIELD)
    if len(meshes) > 1:
        shown = ", ".join(repr(names[i][:60]) for i in meshes[:4])
        raise InputError(
            f"several mesh files uploaded together ({shown}); upload one mesh with the files it names", FIELD
        )
    main = meshes[0]
    file_type = normalize_type(PurePosixPath(names[main]).suffix)
    if not parts[main][1]:
        raise InputError(f"mesh file {names[main][:80]!r} is empty", FIELD)
    folder = PurePosixPath(names[main]).parent
    resources = []
    for index, (name, (_, data)) in enumerate(zip(names, parts)):
        path = PurePosixPath(name)
        if index != main and path.is_relative_to(folder):
            resources.append((str(path.relative_to(folder)), data))
    return MeshUpload(file_type, parts[main][1], options, tuple(sorted(resources)), names[main])


def _is_mesh(name: str) -> bool:
    suffix = PurePosixPath(name).suffix.lower().lstrip(".")
    if suffix in ARCHIVE_TYPES:
        normalize_type(suffix)  # archives are refused with their own message
    return suffix in FORMATS


def _checked_name(name: str | None, count: int) -> str:
    """A part's file name as a safe relative path; a lone file may be unnamed or oddly named."""
    text = "" if name is None else str(name)
    segments = text.split("/")
    unsafe = (
        not text
        or len(text) > MAX_NAME_LENGTH
        or any(ord(c) < 32 or c in "\\:" for c in text)
        or any(segment in ("", ".", "..") for segment in segments)
    )
    if unsafe and count == 1:
        return PurePosixPath(text.replace("\\", "/")).name or "upload"
    if unsafe:
        raise InputError(
            f"uploaded file name {text[:80]!r} is not a plain relative name (no '..', no "
            "absolute or drive paths, no backslashes)",
            FIELD,
        )
    return text
