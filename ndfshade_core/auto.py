"""The `auto` tier: the cheapest GL tier whose error against the reference meets a PSNR budget.

Predicted first from cheap statistics — the model (`shading.radiance`, float64) evaluated at a
sample of points on the visible triangles (centroid and edge midpoints), once per pixel-tier
rule and once as each cheaper tier computes it: the ndf tier without S, the vertex tier with
S·(n·l) interpolated from the triangle's corners, the pixel tier with the isotropic lookup
where it takes it. Each sample's squared display-value error is weighted by its triangle's
projected area, so the predicted MSE is that of the image (uncovered pixels add 0). A tier
predicted within `CONFIRM_DB` of the budget is confirmed with a small reference render
(`CONFIRM_SIDE` px) of the same view. Tiers in cost order: ndf, vertex, pixel (bench: README
"Measured: speed against accuracy").

With an environment that the specular term samples, auto also picks the smallest sample count N
of `ENV_SAMPLE_CHOICES`; the float64 reference is then far too slow to confirm with, so the
sampling error of N is estimated by self-convergence (the GL tier at N against N =
`ENV_REFERENCE_SAMPLES`, `ENV_CHECK_SIDE` px) and added, as an MSE, to the lights' prediction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .colour import display_values
from .environment.lighting import Environment, resolve_environment
from .environment.sampling import check_env_samples
from .errors import InputError
from .material import Material
from .mesh.data import MeshData
from .mesh.frame import axis_tangents, bitangents
from .metrics import psnr
from .options import RenderOptions
from .scene import Scene
from .ndf import sample_bilinear
from .shading import Terms, diffuse, half_vector, local_half_vector_xy, normalize, radiance, specular_factor
from .shaders import GL_TIERS, ndf_is_isotropic, select_variant

CONFIRM_DB = 6.0          # predictions this close to the budget are checked by a small render
CONFIRM_SIDE = 64         # longest side of the confirming renders
MAX_TRIANGLES = 6000      # sampled triangles (a fixed-seed subset of larger meshes)
FLOAT32_DB = 130.0        # no GL tier is predicted above float32's floor (the bench measures 134-137 dB)
ENV_SAMPLE_CHOICES = (4, 16, 64, 256)   # environment sample counts auto picks from, cheapest first
ENV_REFERENCE_SAMPLES = 1024            # the self-convergence reference (environment.sampling.MAX_ENV_SAMPLES)
ENV_CHECK_SIDE = 48                     # longest side of the self-convergence renders


@dataclass(frozen=True)
class AutoChoice:
    """The tier auto picked, every tier's predicted PSNR (dB), the measured PSNR where confirmed, and why."""

    tier: str
    budget_db: float
    predicted_db: dict[str, float]
    measured_db: dict[str, float]
    reason: str
    env_samples: int | None = None          # the environment's sample count N; None: no sampled environment
    env_db: dict[str, float] = field(default_factory=dict)  # "tier@N": lights and sampling error combined

    def to_json(self) -> dict:
        """Plain JSON (infinities as null); `env_db` only with a sampled environment."""
        clean = lambda d: {k: (None if math.isinf(v) else round(v, 2)) for k, v in d.items()}  # noqa: E731
        out = {"tier": self.tier, "budget_db": self.budget_db, "predicted_db": clean(self.predicted_db),
               "measured_db": clean(self.measured_db), "reason": self.reason, "env_samples": self.env_samples}
        return out | ({"env_db": clean(self.env_db)} if self.env_samples is not None else {})


def choose_tier(scene: Scene, material: Material, budget_db: float, mesh: MeshData | None = None,
                options: RenderOptions = RenderOptions(), confirm: bool = True,
                environment: Environment | None = None, env_samples: int | None = None) -> AutoChoice:
    """The cheapest of ndf / vertex / pixel (and, with a sampled environment, the smallest N) meeting
    `budget_db` PSNR against the reference for this scene; `environment` is `scene.environment`
    resolved, where the caller has it (uploads); `env_samples` fixes N (only the tier is chosen)."""
    if not (isinstance(budget_db, (int, float)) and math.isfinite(budget_db) and budget_db >= 0):
        raise InputError("must be a finite number of dB, at least 0", "budget_db")
    mesh = scene.mesh.build() if mesh is None else mesh
    try:
        material.normalized_ndf()
    except InputError as exc:
        return AutoChoice("ndf", budget_db, {}, {}, f"ndf: the NDF cannot be used ({exc}); no tier has a specular term to trade")
    predicted = predict_psnr(scene, material, mesh, options)
    if scene.environment is not None:
        if select_variant(scene, material, replace(options, tier="pixel"), mesh).variant.env_samples:
            choices = ENV_SAMPLE_CHOICES if env_samples is None else (check_env_samples(env_samples),)
            return _choose_with_environment(scene, material, budget_db, mesh, options, predicted, environment, choices)
        confirm = False  # the environment lights without samples here, and its reference takes minutes
    measured: dict[str, float] = {}
    for tier in GL_TIERS:
        estimate = predicted[tier]
        if estimate >= budget_db + CONFIRM_DB:
            return AutoChoice(tier, budget_db, predicted, measured,
                              f"{tier}: predicted {_db(estimate)} ≥ budget {budget_db:g} dB + {CONFIRM_DB:g}")
        if confirm and estimate >= budget_db - CONFIRM_DB:
            measured[tier] = measure_psnr(scene, material, mesh, options, tier)
            if measured[tier] >= budget_db:
                return AutoChoice(tier, budget_db, predicted, measured,
                                  f"{tier}: predicted {_db(estimate)}, measured {_db(measured[tier])} ≥ budget {budget_db:g} dB")
    best = max(GL_TIERS, key=lambda t: measured.get(t, predicted[t]))
    return AutoChoice("pixel", budget_db, predicted, measured,
                      f"pixel: no tier meets {budget_db:g} dB (best {best}, {_db(measured.get(best, predicted[best]))}); "
                      "pixel is the most accurate GL tier")


def _choose_with_environment(scene: Scene, material: Material, budget_db: float, mesh: MeshData,
                             options: RenderOptions, predicted: dict[str, float],
                             environment: Environment | None, choices: tuple[int, ...]) -> AutoChoice:
    """The smallest N of `choices`, then the cheapest tier, whose lights' predicted MSE plus the environment's
    estimated MSE meets the budget: the sampling error is the tier at N against N =
    `ENV_REFERENCE_SAMPLES` (self-convergence); the ndf tier adds its dropped S (ndf against pixel
    at that N). vertex shares pixel's sampling error: the environment's S is per pixel in both."""
    from .render import render

    environment = resolve_environment(scene.environment) if environment is None else environment
    small = _small_scene(scene, ENV_CHECK_SIDE)
    shots: dict[tuple[str, int], np.ndarray] = {}

    def shot(tier: str, n: int) -> np.ndarray:
        if (tier, n) not in shots:
            image = render(small, material, replace(options, tier=tier, env_samples=n), mesh, environment)
            shots[tier, n] = display_values(image[..., :3], scene.exposure)
        return shots[tier, n]

    def mse(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.mean((a - b) ** 2))

    top = ENV_REFERENCE_SAMPLES
    budget_mse = 10.0 ** (-budget_db / 10.0)
    floor = {tier: 10.0 ** (-predicted[tier] / 10.0) for tier in GL_TIERS}  # the lights' MSE
    if predicted["ndf"] >= budget_db:
        floor["ndf"] += mse(shot("ndf", top), shot("pixel", top))  # the environment's S, dropped
    candidates = [tier for tier in GL_TIERS if floor[tier] <= budget_mse]
    estimated: dict[str, float] = {}
    for n in choices:
        for tier in candidates:
            sampler = "ndf" if tier == "ndf" else "pixel"
            error = floor[tier] + mse(shot(sampler, n), shot(sampler, top))
            estimated[f"{tier}@{n}"] = _psnr_of(error)
            if error <= budget_mse:
                return AutoChoice(tier, budget_db, predicted, {}, f"{tier}, N = {n}: estimated {_db(estimated[f'{tier}@{n}'])} "
                                  f"(lights {_db(predicted[tier])}, sampling against N = {top}) ≥ budget {budget_db:g} dB",
                                  n, estimated)
    n = choices[-1]
    return AutoChoice("pixel", budget_db, predicted, {}, f"pixel, N = {n}: no tier and N up to {n} meets {budget_db:g} dB "
                      f"(estimated {_db(estimated.get(f'pixel@{n}', predicted['pixel']))}); the most accurate choice",
                      n, estimated)


def _psnr_of(mse: float) -> float:
    return FLOAT32_DB if mse <= 0 else min(FLOAT32_DB, 10.0 * math.log10(1.0 / mse))


def _small_scene(scene: Scene, side: int) -> Scene:
    """The same view at longest side `side` px (never enlarged)."""
    k = min(1.0, side / max(scene.width, scene.height))
    return replace(scene, width=max(8, round(scene.width * k)), height=max(8, round(scene.height * k)))


def _db(value: float) -> str:
    return "exact" if math.isinf(value) else f"{value:.1f} dB"


def predict_psnr(scene: Scene, material: Material, mesh: MeshData, options: RenderOptions = RenderOptions()) -> dict[str, float]:
    """Predicted display PSNR of each GL tier against the reference, from samples on the visible triangles."""
    samples = _samples(scene, mesh)
    if samples is None:
        return {tier: FLOAT32_DB for tier in GL_TIERS}
    weights, corners, bary = samples
    v_normals = normalize(mesh.normals.astype(np.float64))
    positions = np.einsum("tk,tkc->tc", bary, mesh.vertices[corners].astype(np.float64))
    n = normalize(np.einsum("tk,tkc->tc", bary, v_normals[corners]))
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    v = normalize(eye - positions)
    axis = np.asarray(material.tangent_axis, dtype=np.float64)
    t = axis_tangents(n, axis)
    b = bitangents(n, t)
    ndf = material.normalized_ndf()
    lookup = lambda x, y: sample_bilinear(ndf.data, x, y)  # noqa: E731
    isotropic_lookup = lambda x, y: sample_bilinear(ndf.data, np.hypot(x, y), np.zeros_like(x))  # noqa: E731
    terms = replace(options, tier="pixel").terms(material)
    ka, kd, ks, f0 = (np.asarray(c, dtype=np.float64) for c in (material.ka, material.kd, material.ks, material.f0))
    lights = [(light.directions(positions), light.radiance) for light in scene.lights]
    reference = radiance(n, t, b, v, lights, ka, kd, ks, f0, lookup, terms)
    isotropic = material.ndf_isotropy == "auto" and ndf_is_isotropic(material)
    pixel_lookup = isotropic_lookup if isotropic else lookup
    tiers = {"pixel": radiance(n, t, b, v, lights, ka, kd, ks, f0, pixel_lookup, terms),
             "ndf": radiance(n, t, b, v, lights, ka, kd, ks, f0, pixel_lookup, replace(terms, drop_s=True)),
             "vertex": _vertex_tier(mesh, corners, bary, v_normals, eye, n, t, b, v, scene, ka, kd, ks, f0,
                                    pixel_lookup, terms, axis)}
    reference_display = display_values(reference, scene.exposure)
    total = scene.width * scene.height
    out = {}
    for tier, image in tiers.items():
        squared = np.sum((display_values(image, scene.exposure) - reference_display) ** 2, axis=-1) / 3.0
        mse = float(np.sum(weights * squared) / total)
        out[tier] = FLOAT32_DB if mse == 0 else min(FLOAT32_DB, 10.0 * math.log10(1.0 / mse))
    return out


def _vertex_tier(mesh, corners, bary, v_normals, eye, n, t, b, v, scene, ka, kd, ks, f0, lookup, terms,
                 axis) -> np.ndarray:
    """The vertex tier at the samples: ka + per-pixel diffuse + ks · (S·(n·l) interpolated from the corners) · p(h)."""
    corner_positions = mesh.vertices[corners].astype(np.float64)          # (T, 3, 3)
    corner_normals = v_normals[corners]
    corner_v = normalize(eye - corner_positions)
    corner_t = axis_tangents(corner_normals, axis)
    corner_b = bitangents(corner_normals, corner_t)
    positions = np.einsum("tk,tkc->tc", bary, corner_positions)
    out = np.broadcast_to(ka, n.shape).copy()
    for light in scene.lights:
        l = light.directions(positions)
        li = light.radiance
        out += diffuse(n, l, li, kd)
        corner_l = light.directions(corner_positions.reshape(-1, 3)).reshape(corner_positions.shape)
        corner_factor = specular_factor(corner_normals, corner_l, corner_v, li, f0, terms, corner_t, corner_b)
        factor = np.einsum("tk,tkc->tc", bary, corner_factor)
        defined = np.any(specular_factor(n, l, v, np.ones(3), np.ones(3), Terms(drop_s=True)) > 0, axis=-1)
        lit = defined & np.any(factor > 0, axis=-1)
        if np.any(lit):
            h, _ = half_vector(l[lit], v[lit])
            x, y = local_half_vector_xy(h, t[lit], b[lit])
            out[lit] += ks * factor[lit] * lookup(x, y)
    return out


def _samples(scene: Scene, mesh: MeshData):
    """(projected pixel area per sample, triangle corner indices per sample, barycentrics) over the
    front-facing, on-screen triangles: 4 samples each (centroid, edge midpoints), a fixed-seed subset."""
    camera = scene.camera
    centre, radius = mesh.bounding_sphere
    near, far = camera.clip_planes(centre, radius)
    matrix = camera.projection_matrix(scene.width / scene.height, near, far) @ camera.view_matrix()
    vertices = mesh.vertices.astype(np.float64)
    clip = np.c_[vertices, np.ones(len(vertices))] @ matrix.T
    w = clip[:, 3]
    ok = w > 1e-9
    screen = np.zeros((len(vertices), 2))
    screen[ok] = clip[ok, :2] / w[ok, None] * 0.5 * np.array([scene.width, scene.height])
    faces = mesh.faces
    if len(faces) > MAX_TRIANGLES:
        faces = faces[np.random.default_rng(0).choice(len(faces), MAX_TRIANGLES, replace=False)]
        scale = len(mesh.faces) / MAX_TRIANGLES
    else:
        scale = 1.0
    a, bb, c = (screen[faces[:, k]] for k in range(3))
    area = 0.5 * ((bb[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (bb[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    visible = ok[faces].all(axis=1) & (np.abs(area) > 0)
    centroid = vertices[faces].mean(axis=1)
    face_normal = np.mean(normalize(mesh.normals.astype(np.float64))[faces], axis=1)
    visible &= np.einsum("tc,tc->t", face_normal, np.asarray(camera.eye) - centroid) > 0
    inside = np.all(np.abs(np.stack([a, bb, c], 1)) <= np.array([scene.width, scene.height]) * 0.5, axis=(1, 2))
    visible &= inside
    faces, area = faces[visible], np.abs(area[visible]) * scale
    if len(faces) == 0:
        return None
    pattern = np.array([[1 / 3, 1 / 3, 1 / 3], [0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5]])
    corners = np.repeat(faces, len(pattern), axis=0)
    bary = np.tile(pattern, (len(faces), 1))
    weights = np.repeat(area / len(pattern), len(pattern))
    return weights, corners, bary


def measure_psnr(scene: Scene, material: Material, mesh: MeshData, options: RenderOptions, tier: str) -> float:
    """PSNR of `tier` against the reference in a small render (longest side `CONFIRM_SIDE`) of the same view."""
    from .render import render

    small = _small_scene(scene, CONFIRM_SIDE)
    reference = render(small, material, replace(options, tier="reference"), mesh)
    image = render(small, material, replace(options, tier=tier), mesh)
    return psnr(display_values(image[..., :3], scene.exposure), display_values(reference[..., :3], scene.exposure))
