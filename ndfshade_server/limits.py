"""Every bound the server puts on outside input, in one place, configurable by environment.

Defaults (override any of them with an environment variable ``NDFSHADE_<NAME>``, for
example ``NDFSHADE_MESH_BYTES=1048576``; the server refuses to start on a malformed value):

| name | default | what it bounds |
|---|---|---|
| ``mesh_bytes`` | 64 MiB | a mesh upload (``POST /api/meshes``), counted while the body streams in |
| ``image_bytes`` | 16 MiB | one image embedded in material JSON (decoded size, checked before decoding) |
| ``json_bytes`` | 8 MiB | a JSON request body (``POST /api/materials``, ``POST /api/render``, ``POST /api/fit``), streamed |
| ``json_depth`` | 32 | nesting depth of a JSON body |
| ``json_items`` | 10000 | entries in any one JSON array or object |
| ``name_length`` | 200 | characters in a material name |
| ``image_pixels`` | 4096² | pixels of an NDF or diffuse texture, checked from the header before decoding |
| ``triangles`` | 2000000 | triangles in an uploaded mesh (after triangulation and instancing) |
| ``environment_bytes`` | 64 MiB | an environment upload (``POST /api/environments``), counted while the body streams in |
| ``environment_pixels`` | 4096 × 2048 | pixels of an environment image, checked from the header before decoding |
| ``environment_sample_bytes`` | 256 MiB | all of an OpenEXR environment's channels × pixels × bytes per sample, from its header before decoding (only R, G, B or Y are then decoded) |
| ``environment_pixels_per_byte`` | 64 | pixels an environment may decode to per byte of its file, past a free 512² (decode amplification: a 3 KB 1-bit PNG may not claim 4096 × 2048) |
| ``environment_render_pixels`` | 256² | width × height of a reference-tier render with an environment (its quadrature costs pixels × NDF samples) |
| ``mesh_parts`` | 2000 | glTF nodes / primitive instances or OBJ ``usemtl`` switches in a mesh |
| ``thumbnail_min`` / ``thumbnail_max`` | 16 / 1024 | thumbnail side in pixels |
| ``render_pixels`` | 1024² | width × height of a ``POST /api/render`` image |
| ``infer_pixels`` | 256² | width × height of a ``POST /api/infer`` target (the solve's rows) |
| ``infer_ndf_size`` | 128 | side of the NDF ``POST /api/infer`` solves for (its unknowns grow as its square) |
| ``pathtraced_size`` | 512 | side of a ``POST /api/jobs/pathtraced`` image (``size``) |
| ``pathtraced_spp`` | 1024 | samples per pixel of a path-traced job (``spp``) |
| ``pathtraced_depth`` | 16 | path vertices of a path-traced job (``max_depth``) |
| ``pathtraced_chunk_rays`` | 262144 | paths per chunk of a path-traced job: progress is reported and a cancel is seen between chunks (part of the result's cache key: it changes the noise) |
| ``long_job_timeout_s`` | 900 | seconds a long job (``/api/jobs/...``) may run before its worker is killed and replaced (it fails) |
| ``jobs_in_flight`` | 1 | long jobs of each kind (path-traced renders, solves: ``/api/jobs/...``) queued or running at once, each taking a render worker for its whole length; more get 429 + Retry-After |
| ``cancel_grace_s`` | 10 | seconds a cancelled job has to stop at a chunk boundary before its worker is killed and replaced |
| ``workers`` | 2 | render worker processes (``ndfshade serve --workers N``) |
| ``ingest_workers`` | 1 | worker processes that decode uploads (material images, meshes) and pack meshes |
| ``queue`` | 64 | jobs waiting in each pool before the server answers 503 + Retry-After |
| ``render_timeout_s`` | 60 | seconds a render may run before its worker is killed and replaced (504) |
| ``ingest_timeout_s`` | 60 | the same for decoding or packing one upload |
| ``cache_bytes`` | 1 GiB | disk used by cached thumbnails and packed meshes (least recently used go first) |
| ``disk_reserve_bytes`` | 64 MiB | free disk the cache leaves for the store (it evicts, or skips caching, first) |
| ``uploads`` | 8 | mesh and environment upload bodies received at once; more get 503 + Retry-After |
| ``json_bodies`` | 8 | JSON request bodies received at once, in slots of their own (slow uploads cannot starve material writes) |
| ``body_timeout_s`` | 20 | seconds a request body may go without a byte arriving (then 408) |
| ``body_min_rate`` | 16384 | bytes per second a request body must average once it has taken ``body_timeout_s`` (then 408) |
| ``body_deadline_s`` | 600 | seconds a request body may take in all (then 408) |
| ``header_timeout_s`` | 10 | seconds a connection has to send a complete request head (then it is closed) |
| ``send_timeout_s`` | 30 | seconds a client may take to accept the next chunk of a streamed answer (environment radiance, packed meshes; then the connection is closed) |
| ``answer_chunk_bytes`` | 256 KiB | bytes of a streamed answer read from the cache at a time: about what one connection holds in memory |
| ``answer_bytes_in_flight`` | 64 MiB | streamed-answer bytes read but not yet handed to the network, all connections together |
| ``connections`` | 4096 | open connections (at most the file descriptor limit less a reserve); past it the one idle longest of those never served is closed, else the one idle longest |
| ``warm_spares`` | 1 | warm worker processes each pool keeps in reserve: one takes a killed or replaced worker's place at once (a render worker's start takes 2–9 s); 0 starts a fresh one and waits |
| ``worker_memory_bytes`` | 1536 MiB | resident memory past which a worker process is replaced after its job |
| ``worker_heartbeat_s`` | 5 | with the job queue (PostgreSQL): seconds between a queue worker's heartbeats, and between sweeps |
| ``worker_stalled_s`` | 20 | seconds without a heartbeat after which a queue worker counts as dead and its job is retried |

Bodies over a byte limit get 413 before any parsing; everything else over a limit gets 400
naming the field.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from typing import Any, Mapping

MIB = 1024 * 1024
ENV_PREFIX = "NDFSHADE_"
MAY_BE_ZERO = frozenset({"warm_spares"})


@dataclass(frozen=True)
class Limits:
    """The server's input bounds; see the module docstring for meanings and defaults."""

    mesh_bytes: int = 64 * MIB
    image_bytes: int = 16 * MIB
    json_bytes: int = 8 * MIB
    json_depth: int = 32
    json_items: int = 10000
    name_length: int = 200
    image_pixels: int = 4096 * 4096
    triangles: int = 2_000_000
    mesh_parts: int = 2000
    environment_bytes: int = 64 * MIB
    environment_pixels: int = 4096 * 2048
    environment_sample_bytes: int = 256 * MIB
    environment_pixels_per_byte: int = 64
    environment_render_pixels: int = 256 * 256
    thumbnail_min: int = 16
    thumbnail_max: int = 1024
    render_pixels: int = 1024 * 1024
    infer_pixels: int = 256 * 256
    infer_ndf_size: int = 128
    pathtraced_size: int = 512
    pathtraced_spp: int = 1024
    pathtraced_depth: int = 16
    pathtraced_chunk_rays: int = 1 << 18
    long_job_timeout_s: float = 900.0
    jobs_in_flight: int = 1
    cancel_grace_s: float = 10.0
    workers: int = 2
    ingest_workers: int = 1
    queue: int = 64
    render_timeout_s: float = 60.0
    ingest_timeout_s: float = 60.0
    cache_bytes: int = 1024 * MIB
    disk_reserve_bytes: int = 64 * MIB
    uploads: int = 8
    json_bodies: int = 8
    body_timeout_s: float = 20.0
    body_min_rate: int = 16 * 1024
    body_deadline_s: float = 600.0
    header_timeout_s: float = 10.0
    send_timeout_s: float = 30.0
    answer_chunk_bytes: int = 256 * 1024
    answer_bytes_in_flight: int = 64 * MIB
    connections: int = 4096
    warm_spares: int = 1
    worker_memory_bytes: int = 1536 * MIB
    worker_heartbeat_s: float = 5.0
    worker_stalled_s: float = 20.0

    def environment_decoding(self) -> dict[str, int]:
        """The bounds `ndfshade_core.environment.load.decode_environment_bytes` takes, as its keyword arguments."""
        return {
            "max_pixels": self.environment_pixels,
            "max_sample_bytes": self.environment_sample_bytes,
            "pixels_per_byte": self.environment_pixels_per_byte,
        }

    def job_timeout_s(self, role: str) -> float:
        """How long one job of `role` ("render" or "ingest") may run: `render_timeout_s` or `ingest_timeout_s`."""
        return self.render_timeout_s if role == "render" else self.ingest_timeout_s

    @classmethod
    def from_env(cls, environ: Mapping[str, str] | None = None, **overrides: object) -> "Limits":
        """Defaults, replaced by ``NDFSHADE_<NAME>`` variables, replaced by `overrides` (None = keep)."""
        environ = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        for spec in dataclasses.fields(cls):
            text = environ.get(ENV_PREFIX + spec.name.upper())
            if text is not None:
                values[spec.name] = _parse(spec.name, text, float if spec.type == "float" else int)
        values.update({k: v for k, v in overrides.items() if v is not None})
        limits = cls(**values)
        limits.check()
        return limits

    def check(self) -> None:
        """Refuse nonsensical settings (negative bounds, zero ones outside MAY_BE_ZERO, inverted thumbnail range)."""
        for spec in dataclasses.fields(self):
            value = getattr(self, spec.name)
            if value < 0 or (value == 0 and spec.name not in MAY_BE_ZERO):
                raise ValueError(f"limit {spec.name} must be positive, got {value}")
        if self.thumbnail_min > self.thumbnail_max:
            raise ValueError("limit thumbnail_min must not exceed thumbnail_max")

    def to_json(self) -> dict[str, float]:
        """The limits as a JSON object (served at ``GET /api/limits`` for the editor)."""
        return dataclasses.asdict(self)


def _parse(name: str, text: str, kind: type) -> float:
    try:
        return kind(text)
    except ValueError:
        raise ValueError(f"{ENV_PREFIX}{name.upper()} must be a {kind.__name__}, got {text!r}") from None
