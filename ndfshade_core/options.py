"""What a render evaluates beyond scene and material: the tier and the term overrides.

Its own module so that shader selection (`shaders`) and the renderers (`render`) both read it
without importing each other.
"""

from __future__ import annotations

from dataclasses import dataclass

from .environment.sampling import check_env_samples
from .errors import InputError
from .material import Material
from .shading import TIERS, Terms

DEFAULT_ENV_SAMPLES = 64
ENV_METHODS = ("sampled", "prefiltered")


@dataclass(frozen=True)
class RenderOptions:
    """What to render beyond scene and material: tier, term overrides, seed-faithful options.

    shadowing/fresnel None keep the material's switches. clamp_s clamps S to [0, 1];
    vertex_ndf_coords computes the NDF lookup coordinates per vertex (vertex tier only).
    env_samples is the GL tiers' number of importance samples of the NDF for the environment's
    specular term (docs/environment.md, "Environment lighting"; the default is measured there);
    env_method picks how the GL tiers light that term: "sampled" (those N samples per pixel)
    or "prefiltered" (a split sum built once per NDF and environment, docs/environment.md).
    """

    tier: str = "pixel"
    shadowing: bool | None = None
    fresnel: bool | None = None
    clamp_s: bool = False
    vertex_ndf_coords: bool = False
    env_samples: int = DEFAULT_ENV_SAMPLES
    env_method: str = "sampled"

    def __post_init__(self) -> None:
        check_env_samples(self.env_samples)
        if self.env_method not in ENV_METHODS:
            raise InputError(
                f"unknown environment method {self.env_method!r} (use one of {', '.join(ENV_METHODS)})", "env_method"
            )
        if self.tier not in TIERS:
            raise InputError(f"unknown tier {self.tier!r} (use one of {', '.join(TIERS)})", "tier")

    def terms(self, material: Material) -> Terms:
        """The model terms this render evaluates."""
        return Terms(
            shadowing=material.shadowing if self.shadowing is None else self.shadowing,
            fresnel=material.fresnel if self.fresnel is None else self.fresnel,
            drop_s=self.tier == "ndf",
            clamp_s=self.clamp_s,
            specular_convention=material.specular_convention,
            masking=material.masking_table() if material.masking == "ndf" else None,
        )
