"""Decode environment images into float32 H×W×3 linear RGB radiance (docs/environment.md, "Environment lighting").

Formats are sniffed from their magic bytes: Radiance `.hdr` (RGBE, flat or run-length encoded;
imagecodecs' RGBE codec), OpenEXR (half or float, scanline or tiled, one part; the OpenEXR
bindings, reading only the R, G, B or the Y, RY, BY channels, its chromaticities converted to
Rec. 709 and luminance/chroma to RGB by `exr_colour`, a cube map made equirectangular by
`cubemap`), `.npy` float arrays, and PNG/JPEG as sRGB-encoded LDR (decoded to linear). Cube
crosses and strips are refused (`cubemap.check_layout`); a decoder's failure is refused in words
(`DAMAGED`), never with its own text. Width and height (and an EXR's channel list) are read from
the header before a pixel is decoded, and refused above `max_pixels`, above `max_sample_bytes`
(all of an EXR's channels × pixels × bytes per sample: what its decoder works through) and, where
`pixels_per_byte` is given, above that many pixels per byte of the file (decode amplification,
past a free `AMPLIFICATION_FREE_PIXELS`).
NaN or ±Inf pixels and values above MAX_RADIANCE are refused; negative values (filtering
ringing in HDR files) are clamped to 0, radiance being non-negative. `intensity` is not applied
here: the renderers multiply by it.
"""

from __future__ import annotations

import base64
import binascii
import io
import re
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..colour import srgb_to_linear
from ..errors import InputError
from ..imageio import decode_jpeg
from ..ndf.io import decode_ndf_bytes
from .builtin import builtin_radiance
from .cubemap import check_layout, cube_to_equirect
from .exr_colour import luminance_chroma_to_rgb, to_rec709
from .spec import DATA_PREFIX, EnvironmentSpec

DEFAULT_MAX_PIXELS = 4096 * 2048
DEFAULT_MAX_BYTES = 64 * 1024 * 1024
AMPLIFICATION_FREE_PIXELS = 512 * 512
"""Pixels any file may decode to whatever its size (a small constant sky is a fair upload)."""
MAX_RADIANCE = 1e18
"""Above this a value times intensity (≤ 1e6) and the model's factors could overflow float32."""

FIELD = "environment.image"
HDR_MAGICS = (b"#?RADIANCE", b"#?RGBE")
EXR_MAGIC = b"\x76\x2f\x31\x01"
NPY_MAGIC = b"\x93NUMPY"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
JPEG_MAGIC = b"\xff\xd8\xff"
FORMAT_NAMES = ("hdr", "exr", "npy", "png", "jpeg")
DAMAGED = {
    "hdr": "Radiance .hdr image could not be decoded: its pixel data is damaged or truncated (the "
    "run-length encoded scanlines end early or do not decode)",
    "exr": "OpenEXR image could not be decoded: its pixel data is damaged or truncated (the line or tile "
    "offsets point outside the file, or a compressed block does not decompress)",
    "npy": ".npy array could not be decoded: its data is damaged or shorter than its header's shape says",
    "png": "PNG image could not be decoded: the file is damaged or truncated",
    "jpeg": "JPEG image could not be decoded: the file is damaged or truncated",
}
"""What a refusal says when a format's decoder fails on a file whose header was sound (no library text)."""
HDR_HEADER_MAX = 64 * 1024
EXR_HEADER_MAX = 1024 * 1024
EXR_SAMPLE_BYTES = {0: 4, 1: 2, 2: 4}
"""Bytes per sample of the OpenEXR pixel types UINT, HALF and FLOAT."""
EXR_USED_CHANNELS = (("R", "G", "B"), ("Y", "RY", "BY"), ("Y",))
EXR_CHROMA = ("RY", "BY")
"""Luminance/chroma channels, the only ones that may be subsampled (OpenEXR's YC mode halves them)."""
EXR_ENVMAP_CUBE = 1
RESOLUTION = re.compile(rb"-Y (\d{1,9}) \+X (\d{1,9})")


@dataclass(frozen=True)
class ExrChannel:
    """One entry of an OpenEXR header's channel list."""

    name: str
    pixel_type: int
    x_sampling: int
    y_sampling: int


@dataclass(frozen=True)
class ImageInfo:
    """What a header says, before decoding: format name, size and (OpenEXR) the channel list."""

    format: str
    width: int
    height: int
    channels: tuple[ExrChannel, ...] = ()
    chromaticities: tuple[float, ...] | None = None  # OpenEXR: primaries and white, CIE xy
    envmap: int | None = None  # OpenEXR: 0 lat-long, 1 cube map

    def sample_bytes(self) -> int:
        """Bytes of all the channels' samples (OpenEXR; 0 for the other formats, whose channels are few)."""
        return sum(
            EXR_SAMPLE_BYTES.get(c.pixel_type, 4)
            * (self.width // max(c.x_sampling, 1))
            * (self.height // max(c.y_sampling, 1))
            for c in self.channels
        )


def load_radiance(
    spec: EnvironmentSpec,
    base_dir: Path | None = None,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    max_bytes: int = DEFAULT_MAX_BYTES,
    decoding: dict | None = None,
) -> np.ndarray:
    """The environment's radiance E, float32 (H, W, 3) linear RGB, intensity not applied.

    A builtin is generated; an image path resolves against `base_dir` when relative; a `data:`
    URI is decoded. `decoding` (`decode_environment_bytes`' keyword bounds) replaces `max_pixels`.
    Uploaded environments (`env:<id>`) live in the server's store, which decodes them itself
    (`decode_environment_bytes`).
    """
    if spec.builtin is not None:
        return builtin_radiance(spec.builtin)
    image = spec.image or ""
    if spec.upload_id is not None:
        raise InputError("uploaded environments are resolved by the server's store", FIELD)
    if image.startswith(DATA_PREFIX):
        data = decode_data_uri(image, max_bytes)
    else:
        path = Path(image)
        if base_dir is not None and not path.is_absolute():
            path = base_dir / path
        data = _read_file(path, max_bytes)
    return decode_environment_bytes(data, **(decoding or {"max_pixels": max_pixels}))


def decode_data_uri(uri: str, max_bytes: int = DEFAULT_MAX_BYTES) -> bytes:
    """The bytes of a `data:[<type>];base64,<payload>` URI (the type is not trusted: magic decides)."""
    head, sep, payload = uri.partition(",")
    if not sep or not head.endswith(";base64"):
        raise InputError("a data: URI must be base64 (data:<type>;base64,...)", FIELD)
    if len(payload) > (max_bytes * 4) // 3 + 4:
        raise InputError(f"image is larger than the limit of {max_bytes} bytes", FIELD)
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise InputError("data: URI is not valid base64", FIELD) from None


def decode_environment_bytes(
    data: bytes,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    *,
    max_sample_bytes: int | None = None,
    pixels_per_byte: int | None = None,
) -> np.ndarray:
    """Decode any supported format's bytes into float32 (H, W, 3) radiance (module docstring)."""
    info = probe_environment(data, max_pixels, max_sample_bytes=max_sample_bytes, pixels_per_byte=pixels_per_byte)
    try:
        if info.format == "hdr":
            pixels = _decode_hdr(data)
        elif info.format == "exr":
            pixels = to_rec709(_decode_exr(data, info), info.chromaticities)
        elif info.format == "npy":
            pixels = np.load(io.BytesIO(data), allow_pickle=False)
        elif info.format == "png":
            pixels = decode_ndf_bytes(data, encoding="srgb", max_pixels=max_pixels, field=FIELD)
        else:
            pixels = srgb_to_linear(decode_jpeg(data, max_pixels, FIELD))
    except InputError:
        raise
    except Exception:  # the decoders raise several types for corrupt or truncated files
        raise InputError(DAMAGED[info.format], FIELD) from None
    radiance = _checked(pixels, info)
    if info.envmap == EXR_ENVMAP_CUBE:
        return np.ascontiguousarray(cube_to_equirect(radiance), dtype=np.float32)
    check_layout(radiance, info.format)
    return radiance


def probe_environment(
    data: bytes,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    *,
    max_sample_bytes: int | None = None,
    pixels_per_byte: int | None = None,
) -> ImageInfo:
    """Format and size from the header alone; refuses unknown formats and sizes above the limits."""
    if data.startswith(HDR_MAGICS):
        info = _probe_hdr(data)
    elif data.startswith(EXR_MAGIC):
        info = _probe_exr(data)
    elif data.startswith(NPY_MAGIC):
        info = _probe_npy(data)
    elif data.startswith(PNG_MAGIC):
        info = _probe_png(data)
    elif data.startswith(JPEG_MAGIC):
        info = _probe_jpeg(data)
    else:
        raise InputError(
            "unsupported environment image format (use Radiance .hdr, OpenEXR .exr, .npy, PNG or JPEG)", FIELD
        )
    if info.width < 1 or info.height < 1:
        raise InputError(f"{info.format.upper()} image is empty ({info.width}×{info.height})", FIELD)
    if info.width * info.height > max_pixels:
        raise InputError(
            f"{info.format.upper()} image is {info.width}×{info.height} = "
            f"{info.width * info.height} pixels, above the limit of {max_pixels}",
            FIELD,
        )
    if max_sample_bytes is not None and info.sample_bytes() > max_sample_bytes:
        raise InputError(
            f"OpenEXR image has {len(info.channels)} channels of {info.width}×{info.height} pixels: "
            f"{info.sample_bytes()} bytes of samples to decode, above the limit of {max_sample_bytes}",
            FIELD,
        )
    if pixels_per_byte is not None:
        allowed = max(AMPLIFICATION_FREE_PIXELS, pixels_per_byte * len(data))
        if info.width * info.height > allowed:
            raise InputError(
                f"{info.format.upper()} image of {len(data)} bytes claims {info.width}×{info.height} "
                f"pixels: more than {pixels_per_byte} pixels per byte of file (at most {allowed} "
                "pixels for a file of this size)",
                FIELD,
            )
    return info


def _read_file(path: Path, max_bytes: int) -> bytes:
    try:
        size = path.stat().st_size
        if size > max_bytes:
            raise InputError(f"{str(path)!r} is {size} bytes, above the limit of {max_bytes}", FIELD)
        return path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read environment image {str(path)!r}: {exc.strerror or exc}", FIELD) from None


def _probe_hdr(data: bytes) -> ImageInfo:
    end = data.find(b"\n\n", 0, HDR_HEADER_MAX)
    if end < 0:
        raise InputError("Radiance .hdr header has no end (blank line) in its first 64 KiB", FIELD)
    for line in data[:end].split(b"\n")[1:]:
        if line.startswith(b"FORMAT=") and line.strip() != b"FORMAT=32-bit_rle_rgbe":
            raise InputError(
                f"Radiance .hdr format {line[7:40].decode('latin-1')!r} is not supported (only 32-bit_rle_rgbe)", FIELD
            )
    line_end = data.find(b"\n", end + 2, end + 2 + 64)
    match = RESOLUTION.fullmatch(data[end + 2 : line_end]) if line_end > 0 else None
    if match is None:
        raise InputError(
            "Radiance .hdr resolution line must be '-Y <height> +X <width>' (other orientations are not supported)",
            FIELD,
        )
    return ImageInfo("hdr", width=int(match.group(2)), height=int(match.group(1)))


def _decode_hdr(data: bytes) -> np.ndarray:
    import imagecodecs

    return imagecodecs.rgbe_decode(data)


def _probe_exr(data: bytes) -> ImageInfo:
    """Walk the header's attributes (OpenEXR file layout: name\\0 type\\0 size value) to dataWindow."""
    if len(data) < 8:
        raise InputError("OpenEXR file is truncated in its header", FIELD)
    flags = struct.unpack_from("<I", data, 4)[0]
    if flags & 0x1800:
        raise InputError("OpenEXR deep or multi-part files are not supported", FIELD)
    offset, window, envmap = 8, None, None
    channels: tuple[ExrChannel, ...] = ()
    chromaticities: tuple[float, ...] | None = None
    while True:
        name_end = data.find(b"\0", offset, min(offset + 256, EXR_HEADER_MAX))
        if name_end < 0:
            raise InputError("OpenEXR header is truncated or malformed", FIELD)
        if name_end == offset:
            break
        type_end = data.find(b"\0", name_end + 1, name_end + 257)
        if type_end < 0 or type_end + 5 > len(data):
            raise InputError("OpenEXR header is truncated or malformed", FIELD)
        size = struct.unpack_from("<i", data, type_end + 1)[0]
        value = type_end + 5
        if size < 0 or value + size > len(data):
            raise InputError("OpenEXR header attribute runs past the end of the file", FIELD)
        if data[offset:name_end] == b"dataWindow":
            if data[name_end + 1 : type_end] != b"box2i" or size != 16:
                raise InputError("OpenEXR dataWindow is not a box2i", FIELD)
            window = struct.unpack_from("<4i", data, value)
        elif data[offset:name_end] == b"chromaticities" and data[name_end + 1 : type_end] == b"chromaticities":
            if size != 32:
                raise InputError("OpenEXR chromaticities attribute is not 8 floats", FIELD)
            chromaticities = struct.unpack_from("<8f", data, value)
        elif data[offset:name_end] == b"envmap" and data[name_end + 1 : type_end] == b"envmap" and size == 1:
            envmap = data[value]
        elif data[offset:name_end] == b"channels":
            if data[name_end + 1 : type_end] != b"chlist":
                raise InputError("OpenEXR channels attribute is not a chlist", FIELD)
            channels = _exr_channels(data[value : value + size])
        offset = value + size
    if window is None:
        raise InputError("OpenEXR header has no dataWindow", FIELD)
    x0, y0, x1, y1 = window
    if envmap is not None and envmap > EXR_ENVMAP_CUBE:
        raise InputError(f"OpenEXR envmap attribute {envmap} is neither lat-long (0) nor cube (1)", FIELD)
    return ImageInfo("exr", x1 - x0 + 1, y1 - y0 + 1, channels, chromaticities, envmap)


def _exr_channels(chlist: bytes) -> tuple[ExrChannel, ...]:
    """Parse a chlist value: per channel name\\0, int32 pixel type, uint8 pLinear, 3 reserved, int32 x/y sampling."""
    channels, offset = [], 0
    while offset < len(chlist) and chlist[offset] != 0:
        name_end = chlist.find(b"\0", offset, offset + 256)
        if name_end < 0 or name_end + 17 > len(chlist):
            raise InputError("OpenEXR channel list is truncated or malformed", FIELD)
        pixel_type, _, x_sampling, y_sampling = struct.unpack_from("<iI2i", chlist, name_end + 1)
        channels.append(ExrChannel(chlist[offset:name_end].decode("latin-1"), pixel_type, x_sampling, y_sampling))
        offset = name_end + 17
    return tuple(channels)


def _decode_exr(data: bytes, info: ImageInfo) -> np.ndarray:
    """RGB of the file's primaries from only the channels used (R, G, B; else Y, RY, BY; else Y).

    The binding's `File` decodes every channel; its `InputFile` (kept for compatibility) fills a
    frame buffer of the named channels alone, but only at full resolution, so a luminance/chroma
    file with subsampled chroma is read by `File` (its channel count was bounded from the header)."""
    import OpenEXR

    by_name = {channel.name: channel for channel in info.channels}
    names = next((group for group in EXR_USED_CHANNELS if all(name in by_name for name in group)), None)
    if names is None:
        listed = ", ".join(sorted(by_name))[:120]
        raise InputError(f"OpenEXR image has no R, G, B or Y channels (has {listed or 'none'})", FIELD)
    for name in names:
        channel = by_name[name]
        if channel.pixel_type not in (1, 2):
            raise InputError(f"OpenEXR channel {name} must be half or float, got UINT", FIELD)
        if (channel.x_sampling, channel.y_sampling) != (1, 1) and name not in EXR_CHROMA:
            raise InputError(
                f"OpenEXR channel {name} is subsampled ({channel.x_sampling}×{channel.y_sampling}); "
                "only chroma (RY, BY) may be",
                FIELD,
            )
    if any((by_name[name].x_sampling, by_name[name].y_sampling) != (1, 1) for name in names):
        with OpenEXR.File(io.BytesIO(data), separate_channels=True) as exr:
            found = exr.channels()
            planes = [np.asarray(found[name].pixels) for name in names]
    else:
        exr = OpenEXR.InputFile(io.BytesIO(data))
        try:
            raw = exr.channels(list(names))
        finally:
            exr.close()
        dtypes = [np.float16 if by_name[name].pixel_type == 1 else np.float32 for name in names]
        planes = [np.frombuffer(plane, dtype).reshape(info.height, info.width) for plane, dtype in zip(raw, dtypes)]
    if names == ("Y", "RY", "BY"):
        return luminance_chroma_to_rgb(planes[0], planes[1], planes[2], info.chromaticities)
    if names == ("Y",):
        return planes[0]
    return np.stack(planes, axis=-1)


def _probe_npy(data: bytes) -> ImageInfo:
    try:
        stream = io.BytesIO(data)
        major, _ = np.lib.format.read_magic(stream)
        read_header = np.lib.format.read_array_header_1_0 if major == 1 else np.lib.format.read_array_header_2_0
        shape, _, dtype = read_header(stream)
    except Exception as exc:
        raise InputError(f".npy header could not be read: {exc}", FIELD) from None
    if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3, 4)):
        raise InputError(f".npy environment must be H×W or H×W×{{1,3,4}}, got shape {shape}", FIELD)
    if dtype.kind != "f":
        raise InputError(f".npy environment must hold floats (linear radiance), got dtype {dtype}", FIELD)
    return ImageInfo("npy", width=int(shape[1]), height=int(shape[0]))


def _probe_png(data: bytes) -> ImageInfo:
    if len(data) < 24 or data[12:16] != b"IHDR":
        raise InputError("PNG image is truncated before its IHDR header", FIELD)
    width, height = struct.unpack_from(">II", data, 16)
    return ImageInfo("png", width=width, height=height)


def _probe_jpeg(data: bytes) -> ImageInfo:
    from PIL import Image

    try:
        with Image.open(io.BytesIO(data), formats=["JPEG"]) as image:
            width, height = image.size
    except Exception as exc:
        raise InputError(f"JPEG header could not be read: {str(exc)[:160] or type(exc).__name__}", FIELD) from None
    return ImageInfo("jpeg", width=width, height=height)


def _checked(pixels: np.ndarray, info: ImageInfo) -> np.ndarray:
    """(H, W, 3) float32 from any decoded shape; non-finite or huge refused, negatives clamped."""
    pixels = np.asarray(pixels)
    if pixels.ndim == 2:
        pixels = pixels[:, :, None]
    if pixels.shape[:2] != (info.height, info.width):
        raise InputError(
            f"{info.format.upper()} image decoded to {pixels.shape[1]}×{pixels.shape[0]}, "
            f"not the {info.width}×{info.height} its header says",
            FIELD,
        )
    if pixels.shape[2] == 1:
        pixels = np.repeat(pixels, 3, axis=2)
    pixels = pixels[:, :, :3].astype(np.float64)
    if not np.all(np.isfinite(pixels)):
        raise InputError("environment image contains NaN or Inf values", FIELD)
    if pixels.max(initial=0.0) > MAX_RADIANCE:
        raise InputError(f"environment image has a value above {MAX_RADIANCE:g}", FIELD)
    return np.ascontiguousarray(np.maximum(pixels, 0.0), dtype=np.float32)
