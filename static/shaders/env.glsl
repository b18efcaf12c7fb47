// env.glsl - environment lighting (docs/environment.md, "Environment lighting"), only in variants with ENV.
//
// Uses env_map.glsl (the map as a function of direction). The map is split as the reference
// tier splits it (ndfshade_core/environment/prefilter.py split_environment): its sparse texels
// (a sun, a hot texel) are directional lights of radiance E Omega from their centres, shaded
// like the scene's lights; the smooth rest lights the diffuse term through its prefiltered
// irradiance and the specular term through filtered importance sampling of the painted NDF
// (Krivanek & Colbert, GPU Gems 3 ch. 20) with one sample set for every pixel: (x, y, density)
// drawn from p dx dy (ndfshade_core/environment/sampling.py), h = x t + y b + sqrt(1 - x^2 - y^2) n,
// l = reflect(-v, h). The estimator of integral E(l) ks S p(h) (n.l) dw_l divides by the density
// of l, density(x, y) (n.h) / (4 (h.v)), and reads the map at the mip level where one texel spans
// the shorter side of the sample's share of the sphere (its disk cell mapped through dl/dx, dl/dy;
// their level spans its area, which blurs a stretched footprint across: docs/environment.md, "Environment
// lighting", says what each measured against the reference). In every tier S
// is evaluated per pixel here (TIER_NDF drops it). The model's terms are model.glsl's
// (specularFactor, ndfLookup, diffuseTerm): nothing of the model is repeated here.
//
// With ENV_PREFILTERED instead of ENV_SAMPLES the smooth part's specular term is the split sum
// of ndfshade_core/render/env_prefiltered.py: ks M(C) (f0 A + (1 - f0) B), M the painted lobe's
// mean of E around a direction (an equirectangular map in the environment's frame, bilinear), read
// at the lobe's centroid C (R = reflect(-v, n) at normal view, nearer n at grazing ones); A, B and C
// from the directional table over the view angle (and the view's azimuth from t when ANISOTROPIC), two
// bilinear fetches. An isotropic lobe is read at the table's level (as narrow as the view's lobe across
// the plane of incidence) at C and at C +- the table's tap along the plane (its length there): a third
// table fetch and three of M (one trilinear fetch per read mixes two levels). A few fetches, independent of N.

#ifdef ENV
const int ENV_SPARSE_MAX = 64;             // environment/lighting.py SPARSE_MAX

uniform sampler2D u_env_irradiance;        // irradiance of the smooth part (intensity not applied), bilinear
uniform sampler2D u_env_sparse;            // ENV_SPARSE_MAX x 2: row 0 direction (environment frame), row 1 E Omega
uniform int u_env_sparse_count;            // how many sparse texels there are, 0 ... ENV_SPARSE_MAX
#ifdef ENV_SAMPLES
uniform sampler2D u_env_samples;           // ENV_SAMPLES x 1: (x, y, density per dx dy, 0), nearest
uniform float u_env_texel_solid_angle;     // 4 pi / (W H) of the map's level 0
uniform float u_env_max_lod;               // its last mip level
#endif
#ifdef ENV_PREFILTERED
uniform highp sampler3D u_env_prefiltered; // M: W x W/2 x its levels, environment frame, intensity not applied, trilinear (u repeats)
uniform sampler2D u_env_directional;       // view angles x 3 (azimuths + 1): (A, centroid t), (B, centroid b), (level, tap, 0, 0), bilinear
const float ENV_PREFILTERED_LEVELS = 4.0;  // M's levels, rows stacked (prefiltered.py MAP_SCALES)

// Where u_env_directional is read at n.v = c and view azimuth phi (radians, from t): the texture
// coordinates in its first block (block k lies k thirds of the width to the right), between rows at
// theta_v = (i + 1/2) / rows * 90 deg (clamped) and columns at phi = 2 pi j / azimuths, each block's
// first column repeated after its last, so phi wraps inside it. Computed once for every block.
vec2 envDirectionalCoords(float c, float phi) {
    vec2 size = vec2(textureSize(u_env_directional, 0));
    float columns = size.x / 3.0;  // azimuths + 1
    float row = clamp(acos(clamp(c, 0.0, 1.0)) * (2.0 / ENV_PI) * size.y, 0.5, size.y - 0.5);
    float column = phi * ((columns - 1.0) / (2.0 * ENV_PI)) + 0.5;
    return vec2(column / size.x, row / size.y);
}

// M along direction l (world frame) at fractional level (0 ... ENV_PREFILTERED_LEVELS - 1): one
// trilinear fetch mixes the two levels around it (the level clamps, so none bleeds into another).
vec3 envPrefilteredMean(vec3 l, float level) {
    return textureLod(u_env_prefiltered, vec3(envTexcoord(envLocal(l)), (level + 0.5) / ENV_PREFILTERED_LEVELS), 0.0).rgb;
}
#endif

#if defined(ENV_SAMPLES) && !defined(ANISOTROPIC)
// Any orthonormal frame around n (Duff et al. 2017, "Building an orthonormal basis,
// revisited"): an isotropic NDF is the same in every one.
void envFrame(vec3 n, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}
#endif

// The environment's diffuse and specular terms at a pixel with normal n, frame (t, b = n x t)
// (read only with a specular term) and view direction v.
vec3 envShade(vec3 n, vec3 t, vec3 b, vec3 v, vec3 kd, vec3 ks) {
    vec3 colour = vec3(0.0);
#ifndef NO_DIFFUSE
    // (kd / pi) * irradiance(n): diffuseTerm with the irradiance as Li along l = n
    vec3 irradiance = textureLod(u_env_irradiance, envTexcoord(envLocal(n)), 0.0).rgb * u_env_intensity;
    colour += diffuseTerm(n, n, irradiance, kd);
#endif
    for (int i = 0; i < ENV_SPARSE_MAX; ++i) {
        if (i >= u_env_sparse_count) {
            break;
        }
        vec3 l = envWorld(texelFetch(u_env_sparse, ivec2(i, 0), 0).xyz);
        vec3 li = texelFetch(u_env_sparse, ivec2(i, 1), 0).rgb * u_env_intensity;
#ifndef NO_DIFFUSE
        colour += diffuseTerm(n, l, li, kd);
#endif
#ifndef NO_SPECULAR
        vec3 factor = specularFactor(n, t, b, l, v, li, MATERIAL_F0);
        if (any(greaterThan(factor, vec3(0.0)))) {
#ifdef ANISOTROPIC
            vec2 xy = ndfCoords(halfVector(l, v).xyz, t, b);
#else
            vec2 xy = ndfCoordsIsotropic(n, halfVector(l, v).xyz);
#endif
            colour += ks * factor * ndfLookup(u_ndf, u_ndf_peak, xy);
        }
#endif
    }
#ifdef ENV_SAMPLES
    vec3 sum = vec3(0.0);
    float count = float(ENV_SAMPLES);
    for (int i = 0; i < ENV_SAMPLES; ++i) {
        vec4 s = texelFetch(u_env_samples, ivec2(i, 0), 0);  // (x, y, density per dx dy, 0)
        if (s.z <= 0.0) {
            continue;  // outside the disk: no half vector
        }
        float nh = sqrt(max(1.0 - s.x * s.x - s.y * s.y, 0.0));
        vec3 h = s.x * t + s.y * b + nh * n;
        float hv = dot(h, v);
        vec3 l = 2.0 * hv * h - v;
        vec3 factor = specularFactor(n, t, b, l, v, vec3(1.0), MATERIAL_F0);  // S (n.l), or n.l in TIER_NDF
        if (!any(greaterThan(factor, vec3(0.0)))) {
            continue;  // also where h.v <= 0, so the density below is positive
        }
#ifdef ANISOTROPIC
        vec3 p = ndfLookup(u_ndf, u_ndf_peak, s.xy);
#else
        vec3 p = ndfLookup(u_ndf, u_ndf_peak, ndfCoordsIsotropic(n, h));
#endif
        float density = s.z * nh / (4.0 * hv);            // of l, per steradian
        // The sample's share of the disk, a square of side 1 / sqrt(N density) at (x, y), seen from l:
        // its sides are dl/dx and dl/dy times that side, dl = 2 ((dh.v) h + (h.v) dh). The level is
        // the shorter side's, so the lobe's narrow direction is not blurred past the samples' spacing.
        vec3 dhx = t - (s.x / nh) * n, dhy = b - (s.y / nh) * n;
        float shorter = 2.0 * min(length(dot(dhx, v) * h + hv * dhx), length(dot(dhy, v) * h + hv * dhy));
        float lod = clamp(log2(shorter * inversesqrt(count * s.z * u_env_texel_solid_angle)), 0.0, u_env_max_lod);
        sum += envRadiance(l, lod) * factor * p / density;
    }
    colour += ks * sum / count;
#endif
#ifdef ENV_PREFILTERED
    float nv = dot(n, v);
    if (nv > 0.0) {
        vec3 r = 2.0 * nv * n - v;
#ifdef ANISOTROPIC
        float phi = atan(dot(v, b), dot(v, t));
        phi = phi < 0.0 ? phi + 2.0 * ENV_PI : phi;
        vec3 along = t, across = b;
#else
        float phi = 0.0;  // the table's one azimuth: v in the plane of t = along, b = across
        vec3 tangential = v - nv * n;
        float length2 = dot(tangential, tangential);
        vec3 along = length2 > 0.0 ? tangential * inversesqrt(length2) : vec3(0.0), across = vec3(0.0);
#endif
        vec2 coords = envDirectionalCoords(nv, phi);
        vec4 albedo = textureLod(u_env_directional, coords, 0.0);  // A, the centroid's t
#if defined(FRESNEL) || defined(ANISOTROPIC)
        vec4 bias = textureLod(u_env_directional, coords + vec2(1.0 / 3.0, 0.0), 0.0);  // B, the centroid's b
#else
        vec4 bias = vec4(0.0);  // an isotropic lobe's centroid lies in the plane of v and n
#endif
        // the lobe's centroid ("centroid" is reserved), its n component >= 0 (S (n.l) weighs it)
        float mean_n = sqrt(max(1.0 - albedo.a * albedo.a - bias.a * bias.a, 0.0));
        vec3 l = safeNormalize(albedo.a * along + bias.a * across + mean_n * n);
        l = dot(l, l) > 0.0 ? l : r;
#ifdef FRESNEL
        vec3 directional = MATERIAL_F0 * albedo.rgb + (1.0 - MATERIAL_F0) * bias.rgb;
#else
        vec3 directional = albedo.rgb;
#endif
#ifdef ANISOTROPIC
        // the lobe narrowed by s in both directions, s^2 = n.v: level -log2(n.v)
        vec3 mean = envPrefilteredMean(l, clamp(-log2(max(nv, 1e-4)), 0.0, ENV_PREFILTERED_LEVELS - 1.0));
#else
        // the table's level narrows M's lobe as the view's S-weighted lobe narrows across the plane of
        // incidence; three reads along the plane (at the centroid and +- tap, weighted 2/3, 1/6, 1/6)
        // give it back its length there (prefiltered.py lobe_spread)
        vec2 spread = textureLod(u_env_directional, coords + vec2(2.0 / 3.0, 0.0), 0.0).rg;  // (level, tap)
        vec3 in_plane = along - dot(along, l) * l;
        in_plane = dot(in_plane, in_plane) > 0.0 ? normalize(in_plane) * spread.y : vec3(0.0);
        vec3 mean = (2.0 / 3.0) * envPrefilteredMean(l, spread.x)
                  + (1.0 / 6.0) * (envPrefilteredMean(normalize(l + in_plane), spread.x)
                                   + envPrefilteredMean(normalize(l - in_plane), spread.x));
#endif
        mean *= u_env_intensity;
        colour += ks * mean * directional;
    }
#endif
    return colour;
}
#endif
