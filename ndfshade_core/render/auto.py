"""The `auto` tier: the cheapest GL tier whose error against the reference meets a PSNR budget.

Predicted first from cheap statistics — the model (`shading.radiance`, float64) evaluated at
points on the visible parts of the front-facing triangles (`screen_samples`: clipped to the view,
split where large, centroid and edge midpoints), once per pixel-tier rule and once as each cheaper
tier computes it: the ndf tier without S, the vertex tier with S·(n·l) interpolated from the
triangle's corners, the pixel tier with the isotropic lookup where it takes it. Each sample's
squared display-value error is weighted by the screen area it stands for, so the predicted MSE is
that of the image (uncovered pixels add 0). A tier predicted within `CONFIRM_DB` of the budget, or
not predicted at all (nothing on screen to sample), is confirmed with a small reference render
(`CONFIRM_SIDE` px) of the same view, lit by the scene's lights alone. Tiers in cost order: ndf,
vertex, pixel (bench: docs/measurements.md "Measured: speed against accuracy").

With an environment that the specular term samples, auto also picks the smallest sample count N
of `ENV_SAMPLE_CHOICES`; the sampling error of N is estimated by self-convergence (the GL tier at N
against N = `ENV_REFERENCE_SAMPLES`, `ENV_CHECK_SIDE` px) and added, as an MSE, to the lights'
part (predicted, or confirmed as above). Self-convergence cannot see a difference between GL and
the reference that does not shrink with N, so an estimate within `TIGHT_DB` of the budget is
measured against the float64 reference at `REFERENCE_SIDE` px (its quadrature costs pixels × NDF
blocks, seconds there) before it is accepted. Before any N it tries the `prefiltered` method
(`env_method`, a few fetches a pixel whatever N): its error is a bias that N = 1024 does not share,
so it is estimated the same way and, near the budget, measured against the reference too; auto
chooses it wherever it meets the budget, and samples where it does not (a sharp glint, say).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..colour import display_values
from ..environment.lighting import Environment, resolve_environment
from ..environment.sampling import check_env_samples
from ..errors import InputError
from ..material import Material
from ..mesh.build import build_mesh
from ..mesh.data import MeshData
from ..mesh.frame import axis_tangents, bitangents
from ..metrics import psnr
from ..ndf import sample_bilinear
from ..options import RenderOptions
from ..scene import Scene
from ..shading import NdfLookup, Terms, diffuse, half_vector, local_half_vector_xy, normalize, radiance, specular_factor
from . import render
from .reference import Checkpoint
from .screen_samples import screen_samples
from .shaders import GL_TIERS, select_variant

CONFIRM_DB = 6.0  # predictions this close to the budget are checked by a small render
CONFIRM_SIDE = 64  # longest side of the confirming renders
FLOAT32_DB = 130.0  # no GL tier is predicted above float32's floor (the bench measures 134-137 dB)
ENV_SAMPLE_CHOICES = (4, 16, 64, 256)  # environment sample counts auto picks from, cheapest first
PREFILTERED = "prefiltered"  # the env_method auto tries before any N (and its `choices` entry)
ENV_REFERENCE_SAMPLES = 1024  # the self-convergence reference (environment.sampling.MAX_ENV_SAMPLES)
ENV_CHECK_SIDE = 48  # longest side of the self-convergence renders
TIGHT_DB = 3.0  # an environment estimate this close above the budget is measured against the reference
REFERENCE_SIDE = 16  # longest side of that measurement (the reference under an environment: 2-4 s here)


@dataclass(frozen=True)
class AutoChoice:
    """The tier auto picked, every tier's predicted PSNR (dB; empty when nothing could be sampled), the
    measured PSNR where confirmed ("vertex": the lights' part at `CONFIRM_SIDE`, "vertex@16": the whole
    image with N = 16 against the reference at `REFERENCE_SIDE`), and why."""

    tier: str
    budget_db: float
    predicted_db: dict[str, float]
    measured_db: dict[str, float]
    reason: str
    env_samples: int | None = None  # the environment's sample count N; None: none sampled (or prefiltered)
    env_db: dict[str, float] = field(default_factory=dict)  # "tier@N", "tier@prefiltered": lights and environment
    env_method: str = "sampled"  # how the environment's specular term is lit: "sampled" or "prefiltered"

    def to_json(self) -> dict:
        """Plain JSON (infinities as null); `env_db` only where an environment's specular term was traded."""
        clean = lambda d: {k: (None if math.isinf(v) else round(v, 2)) for k, v in d.items()}  # noqa: E731
        out = {
            "tier": self.tier,
            "budget_db": self.budget_db,
            "predicted_db": clean(self.predicted_db),
            "measured_db": clean(self.measured_db),
            "reason": self.reason,
            "env_samples": self.env_samples,
            "env_method": self.env_method,
        }
        return out | ({"env_db": clean(self.env_db)} if self.env_db else {})

    def applied(self, options: RenderOptions) -> RenderOptions:
        """`options` rendering what auto chose: its tier, its environment method and N (where it chose one)."""
        return replace(
            options, tier=self.tier, env_samples=self.env_samples or options.env_samples, env_method=self.env_method
        )


def choose_tier(
    scene: Scene,
    material: Material,
    budget_db: float,
    mesh: MeshData | None = None,
    options: RenderOptions = RenderOptions(),
    environment: Environment | None = None,
    env_samples: int | None = None,
    checkpoint: Checkpoint | None = None,
) -> AutoChoice:
    """The cheapest of ndf / vertex / pixel (and, with a sampled environment, the smallest N) meeting
    `budget_db` PSNR against the reference for this scene; `environment` is `scene.environment`
    resolved, where the caller has it (uploads); `env_samples` fixes N (only the tier is chosen); the
    confirming reference renders call `checkpoint` (it raises to stop the decision, `reference`)."""
    if not (isinstance(budget_db, (int, float)) and math.isfinite(budget_db) and budget_db >= 0):
        raise InputError("must be a finite number of dB, at least 0", "budget_db")
    mesh = build_mesh(scene.mesh) if mesh is None else mesh
    try:
        material.normalized_ndf()
    except InputError as exc:
        return AutoChoice(
            "ndf", budget_db, {}, {}, f"ndf: the NDF cannot be used ({exc}); no tier has a specular term to trade"
        )
    predicted = predict_psnr(scene, material, mesh, options)
    checks = _Checks(scene, material, mesh, options, environment, checkpoint)
    if select_variant(scene, material, replace(options, tier="pixel"), mesh).variant.env_samples:
        # N fixed by the caller: sampled at that N; else prefiltered first, then N from the cheapest
        choices = (PREFILTERED, *ENV_SAMPLE_CHOICES) if env_samples is None else (check_env_samples(env_samples),)
        return _choose_with_environment(scene, material, budget_db, predicted, checks, choices)
    # no environment, one of intensity 0 (it adds nothing), or one with nothing to sample (ks = 0: every
    # tier renders it alike): the lights' part decides
    measured: dict[str, float] = {}
    for tier in GL_TIERS:
        estimate = predicted.get(tier)
        if _confirm(estimate, budget_db):
            measured[tier] = checks.lights(tier)
            if measured[tier] >= budget_db:
                return AutoChoice(
                    tier,
                    budget_db,
                    predicted,
                    measured,
                    f"{tier}: {_predicted(estimate)}, measured {_db(measured[tier])} ≥ budget {budget_db:g} dB",
                )
        elif estimate is not None and estimate >= budget_db:
            return AutoChoice(
                tier,
                budget_db,
                predicted,
                measured,
                f"{tier}: predicted {_db(estimate)} ≥ budget {budget_db:g} dB + {CONFIRM_DB:g}",
            )
    best = max(GL_TIERS, key=lambda t: measured.get(t, predicted.get(t, -math.inf)))
    return AutoChoice(
        "pixel",
        budget_db,
        predicted,
        measured,
        f"pixel: no tier meets {budget_db:g} dB "
        f"(best {best}, {_db(measured.get(best, predicted.get(best, -math.inf)))}); "
        "pixel is the most accurate GL tier",
    )


def _confirm(estimate: float | None, budget_db: float) -> bool:
    """Whether a predicted PSNR is too close to the budget to trust (or missing: nothing was sampled)."""
    return estimate is None or budget_db - CONFIRM_DB <= estimate < budget_db + CONFIRM_DB


def _predicted(estimate: float | None) -> str:
    return "not predicted (no triangle on screen to sample)" if estimate is None else f"predicted {_db(estimate)}"


class _Checks:
    """The confirming renders of one decision; each reference is rendered once and shared by the tiers."""

    def __init__(
        self,
        scene: Scene,
        material: Material,
        mesh: MeshData,
        options: RenderOptions,
        environment: Environment | None,
        checkpoint: Checkpoint | None,
    ) -> None:
        self.scene, self.material, self.mesh, self.options = scene, material, mesh, options
        self.environment, self.checkpoint = environment, checkpoint
        self.references: dict[str, np.ndarray] = {}

    def lights(self, tier: str) -> float:
        """PSNR of `tier` against the reference on the scene lit by its lights alone (the environment
        left out), at longest side `CONFIRM_SIDE`: what `predict_psnr` predicts."""
        small = replace(_small_scene(self.scene, CONFIRM_SIDE), environment=None)
        return self._psnr("lights", small, replace(self.options, tier=tier), None)

    def whole(self, tier: str, n: int | str) -> float:
        """PSNR of `tier` with N = `n` environment samples (or `PREFILTERED`) against the reference, the
        whole image (lights and environment), at longest side `REFERENCE_SIDE`."""
        small = _small_scene(self.scene, REFERENCE_SIDE)
        return self._psnr("whole", small, _environment_options(self.options, tier, n), self.environment_map())

    def environment_map(self) -> Environment:
        """The scene's environment, decoded once."""
        if self.environment is None:
            if self.scene.environment is None:
                raise ValueError("the scene has no environment to check against")
            self.environment = resolve_environment(self.scene.environment)
        return self.environment

    def _psnr(self, key: str, small: Scene, options: RenderOptions, environment: Environment | None) -> float:
        display = lambda image: display_values(image[..., :3], self.scene.exposure)  # noqa: E731
        if key not in self.references:
            self.references[key] = display(
                render(
                    small, self.material, replace(options, tier="reference"), self.mesh, environment, self.checkpoint
                )
            )
        return psnr(display(render(small, self.material, options, self.mesh, environment)), self.references[key])


def _choose_with_environment(
    scene: Scene,
    material: Material,
    budget_db: float,
    predicted: dict[str, float],
    checks: _Checks,
    choices: tuple[int | str, ...],
) -> AutoChoice:
    """The first of `choices` (`PREFILTERED`, then N from the smallest), then the cheapest tier, whose
    lights' MSE plus the environment's estimated MSE meets the budget. The lights' part is predicted,
    or rendered (`_Checks.lights`) where `_confirm` says; the environment's error is the tier at N
    (or prefiltered) against N = `ENV_REFERENCE_SAMPLES` (self-convergence); the ndf tier adds its
    dropped S (ndf against pixel at that N). vertex shares pixel's sampling error: the environment's S
    is per pixel in both. An estimate less than `TIGHT_DB` above the budget is accepted only if the
    reference measurement (`_Checks.whole`) meets it too."""
    environment = checks.environment_map()
    small = _small_scene(scene, ENV_CHECK_SIDE)
    shots: dict[tuple[str, int | str], np.ndarray] = {}

    def shot(tier: str, n: int | str) -> np.ndarray:
        if (tier, n) not in shots:
            image = render(small, material, _environment_options(checks.options, tier, n), checks.mesh, environment)
            shots[tier, n] = display_values(image[..., :3], scene.exposure)
        return shots[tier, n]

    def mse(a: np.ndarray, b: np.ndarray) -> float:
        return float(np.mean((a - b) ** 2))

    top = ENV_REFERENCE_SAMPLES
    budget_mse = 10.0 ** (-budget_db / 10.0)
    measured: dict[str, float] = {}
    lights_db: dict[str, float] = {}
    for tier in GL_TIERS:
        if _confirm(predicted.get(tier), budget_db):
            measured[tier] = checks.lights(tier)
        lights_db[tier] = measured[tier] if tier in measured else predicted[tier]
    floor = {tier: 10.0 ** (-lights_db[tier] / 10.0) for tier in GL_TIERS}  # the lights' MSE
    if lights_db["ndf"] >= budget_db:
        floor["ndf"] += mse(shot("ndf", top), shot("pixel", top))  # the environment's S, dropped
    candidates = [tier for tier in GL_TIERS if floor[tier] <= budget_mse]
    estimated: dict[str, float] = {}
    for n in choices:
        for tier in candidates:
            sampler = "ndf" if tier == "ndf" else "pixel"
            key = f"{tier}@{n}"
            estimated[key] = _psnr_of(floor[tier] + mse(shot(sampler, n), shot(sampler, top)))
            if estimated[key] < budget_db:
                continue
            method = "prefiltered" if n == PREFILTERED else f"N = {n}"
            why = (
                f"{tier}, {method}: estimated {_db(estimated[key])} "
                f"(lights {_db(lights_db[tier])}, environment against N = {top})"
            )
            if estimated[key] < budget_db + TIGHT_DB:
                measured[key] = checks.whole(tier, n)
                if measured[key] < budget_db:
                    continue
                why += f", measured {_db(measured[key])} against the reference at {REFERENCE_SIDE} px"
            if isinstance(n, str):  # PREFILTERED: no N
                return AutoChoice(
                    tier,
                    budget_db,
                    predicted,
                    measured,
                    f"{why} ≥ budget {budget_db:g} dB",
                    None,
                    estimated,
                    PREFILTERED,
                )
            return AutoChoice(tier, budget_db, predicted, measured, f"{why} ≥ budget {budget_db:g} dB", n, estimated)
    n = choices[-1]
    assert isinstance(n, int), "the last choice is a sample count"
    return AutoChoice(
        "pixel",
        budget_db,
        predicted,
        measured,
        f"pixel, N = {n}: no tier and N up to {n} meets {budget_db:g} dB "
        f"(estimated {_db(estimated.get(f'pixel@{n}', lights_db['pixel']))}); the most accurate choice",
        n,
        estimated,
    )


def _environment_options(options: RenderOptions, tier: str, n: int | str) -> RenderOptions:
    """`options` at `tier` with the environment sampled N = `n` times, or prefiltered (`n` = `PREFILTERED`)."""
    if isinstance(n, str):
        return replace(options, tier=tier, env_method=n)
    return replace(options, tier=tier, env_samples=n, env_method="sampled")


def _psnr_of(mse: float) -> float:
    return FLOAT32_DB if mse <= 0 else min(FLOAT32_DB, 10.0 * math.log10(1.0 / mse))


def _small_scene(scene: Scene, side: int) -> Scene:
    """The same view at longest side `side` px (never enlarged)."""
    k = min(1.0, side / max(scene.width, scene.height))
    return replace(scene, width=max(8, round(scene.width * k)), height=max(8, round(scene.height * k)))


def _db(value: float) -> str:
    return "exact" if math.isinf(value) else f"{value:.1f} dB"


def predict_psnr(
    scene: Scene, material: Material, mesh: MeshData, options: RenderOptions = RenderOptions()
) -> dict[str, float]:
    """Predicted display PSNR of each GL tier against the reference (the scene's lights; an environment is
    estimated apart), from samples on the visible triangles; empty when there is nothing to sample."""
    samples = screen_samples(scene, mesh)
    if samples is None:
        return {}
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
    isotropic = material.uses_isotropic_shortcut()
    pixel_lookup = isotropic_lookup if isotropic else lookup
    tiers = {
        "pixel": radiance(n, t, b, v, lights, ka, kd, ks, f0, pixel_lookup, terms),
        "ndf": radiance(n, t, b, v, lights, ka, kd, ks, f0, pixel_lookup, replace(terms, drop_s=True)),
        "vertex": _vertex_tier(
            mesh, corners, bary, v_normals, eye, n, t, b, v, scene, ka, kd, ks, f0, pixel_lookup, terms, axis
        ),
    }
    reference_display = display_values(reference, scene.exposure)
    total = scene.width * scene.height
    out = {}
    for tier, image in tiers.items():
        squared = np.sum((display_values(image, scene.exposure) - reference_display) ** 2, axis=-1) / 3.0
        mse = float(np.sum(weights * squared) / total)
        out[tier] = FLOAT32_DB if mse == 0 else min(FLOAT32_DB, 10.0 * math.log10(1.0 / mse))
    return out


def _vertex_tier(
    mesh: MeshData,
    corners: np.ndarray,
    bary: np.ndarray,
    v_normals: np.ndarray,
    eye: np.ndarray,
    n: np.ndarray,
    t: np.ndarray,
    b: np.ndarray,
    v: np.ndarray,
    scene: Scene,
    ka: np.ndarray,
    kd: np.ndarray,
    ks: np.ndarray,
    f0: np.ndarray,
    lookup: NdfLookup,
    terms: Terms,
    axis: np.ndarray,
) -> np.ndarray:
    """The vertex tier at the samples: ka + per-pixel diffuse + ks · (S·(n·l) interpolated from the corners) · p(h)."""
    corner_positions = mesh.vertices[corners].astype(np.float64)  # (T, 3, 3)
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
