// variant.glsl - first chunk of every program: checks the injected #define block and
// derives the helper switches the other chunks use. See README.md for every define.

#if !defined(TIER_NDF) && !defined(TIER_VERTEX) && !defined(TIER_PIXEL)
#error define one of TIER_NDF TIER_VERTEX TIER_PIXEL
#endif
#if defined(TIER_NDF) && (defined(TIER_VERTEX) || defined(TIER_PIXEL)) || defined(TIER_VERTEX) && defined(TIER_PIXEL)
#error define only one tier
#endif
#ifndef NUM_LIGHTS
#error NUM_LIGHTS must be defined
#endif
#if NUM_LIGHTS < 1 || NUM_LIGHTS > 4
#error NUM_LIGHTS must be 1 to 4
#endif
#if defined(ANISOTROPIC) == defined(ISOTROPIC)
#error define exactly one of ANISOTROPIC ISOTROPIC
#endif
#if defined(TANGENT_FROM_UV) && !defined(ANISOTROPIC)
#error TANGENT_FROM_UV needs ANISOTROPIC
#endif
#if defined(VERTEX_NDF_COORDS) && !defined(TIER_VERTEX)
#error VERTEX_NDF_COORDS needs TIER_VERTEX
#endif
#if defined(VERTEX_NDF_COORDS) && !defined(ANISOTROPIC)
#error VERTEX_NDF_COORDS needs ANISOTROPIC (the seed's per-vertex coordinates are h.t, h.b)
#endif
#if defined(TIER_NDF) && (defined(SHADOWING) || defined(SHADOWING_NDF) || defined(FRESNEL) || defined(CLAMP_S))
#error TIER_NDF drops S, so SHADOWING FRESNEL CLAMP_S do not apply
#endif
#if defined(NO_SPECULAR) && (defined(SHADOWING) || defined(SHADOWING_NDF) || defined(FRESNEL) || defined(CLAMP_S) || defined(VERTEX_NDF_COORDS) || defined(ANISOTROPIC))
#error NO_SPECULAR evaluates no S or p(h), so SHADOWING FRESNEL CLAMP_S VERTEX_NDF_COORDS ANISOTROPIC do not apply
#endif
#if defined(MASKING_BY_AZIMUTH) && (!defined(SHADOWING_NDF) || !defined(ANISOTROPIC))
#error MASKING_BY_AZIMUTH is the G1 table of SHADOWING_NDF by azimuth in the tangent frame: it needs both
#endif
#if defined(NO_DIFFUSE) && defined(DIFFUSE_TEXTURE)
#error NO_DIFFUSE reads no diffuse texture
#endif
#if defined(ENV_SAMPLES) && (!defined(ENV) || defined(NO_SPECULAR))
#error ENV_SAMPLES samples the specular term of the environment: it needs ENV and no NO_SPECULAR
#endif
#if defined(ENV_PREFILTERED) && (!defined(ENV) || defined(NO_SPECULAR) || defined(ENV_SAMPLES))
#error ENV_PREFILTERED is the specular term of the environment in place of ENV_SAMPLES: it needs ENV, no NO_SPECULAR, no ENV_SAMPLES
#endif
#if defined(ENV_SAMPLES) && (ENV_SAMPLES < 1 || ENV_SAMPLES > 1024)
#error ENV_SAMPLES must be 1 to 1024
#endif

// Where the NDF lookup coordinates come from: interpolated from the vertices (the seed's
// per-vertex texture coordinates) or computed from h per pixel.
#if defined(TIER_VERTEX) && defined(VERTEX_NDF_COORDS)
#define NDF_COORDS_PER_VERTEX 1
#else
#define NDF_COORDS_PER_PIXEL 1
#endif
