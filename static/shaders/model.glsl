// model.glsl - the NDF-shading model of seed eq. 2-5 and Fig. 1 (docs/model.md, "The model") in GLSL ES 3.00.
//
// The GLSL twin of ndfshade_core/shading.py and ndfshade_core/mesh/frame.py and the ONLY GLSL
// home of the model's math; each function names the Python function it mirrors. Guards
// are the Python ones: the denominators n.l, n.v and h.v are floored at EPSILON; where
// n.l, n.v or n.h <= 0, or l = -v, the specular term is 0. So no input gives NaN, Inf or a
// negative value. Terms a variant does not use are compiled out, so its source lacks them.

const float PI = 3.14159265358979;
const float EPSILON = 1e-4;                  // shading.EPSILON
const float HALF_VECTOR_MIN_LENGTH = 1e-12;  // shading.HALF_VECTOR_MIN_LENGTH

// shading.normalize: the unit vector; a zero vector stays zero instead of becoming NaN.
vec3 safeNormalize(vec3 a) {
    float squared = dot(a, a);
    return squared > 0.0 ? a * inversesqrt(squared) : vec3(0.0);
}

// scene.Light.directions: unit vector from `position` towards the light, where
// lightVector is (unit direction to the light, 0) or (light position, 1).
vec3 lightDirection(vec4 lightVector, vec3 position) {
    if (lightVector.w == 0.0) {
        return lightVector.xyz;  // directional: normalized once, on the CPU
    }
    return safeNormalize(lightVector.xyz - position);
}

// shading.half_vector: h = normalize(l + v) in xyz; w = 1 where it is defined
// (l != -v), else 0.
vec4 halfVector(vec3 l, vec3 v) {
    vec3 s = l + v;
    float squared = dot(s, s);
    return squared > HALF_VECTOR_MIN_LENGTH * HALF_VECTOR_MIN_LENGTH ? vec4(s * inversesqrt(squared), 1.0) : vec4(0.0);
}

// shading.specular_factor's domain: the specular term exists only where h is defined and
// n.l, n.v, n.h are all positive.
bool specularDefined(vec4 h, float nl, float nv, float nh) {
    return h.w > 0.0 && nl > 0.0 && nv > 0.0 && nh > 0.0;
}

#ifdef MASKING_BY_AZIMUTH
// shading.masking_azimuth: the azimuth of k in the tangent frame, atan2(k.b, k.t) in degrees in
// [0, 360); 0 along n (where atan is undefined and every column of the table is the same).
float maskingAzimuth(vec3 k, vec3 t, vec3 b) {
    float x = dot(k, t);
    float y = dot(k, b);
    if (x == 0.0 && y == 0.0) {
        return 0.0;
    }
    float phi = degrees(atan(y, x));
    return phi < 0.0 ? phi + 360.0 : phi;
}

// One value of the G1 table by azimuth, clamped to [0, 1] as read (shading.ndf_masking): a table
// from elsewhere above 1 would make G1(l) G1(v) Li overflow to Inf, and Inf * p = NaN.
float g1Texel(int column, int row) {
    return clamp(texelFetch(u_g1_table, ivec2(column, row), 0).r, 0.0, 1.0);
}

// shading.ndf_masking for a table by azimuth (an anisotropic NDF): G1 at the polar angle acos(c)
// and azimuth phi, bilinear between whole degrees of theta (rows) and the columns (360 / width
// degrees apart, the last wrapping to the first), by texelFetch so the rule is exact.
float ndfMaskingByAzimuth(float c, float phi) {
    float theta = degrees(acos(clamp(c, 0.0, 1.0)));
    int index = min(int(floor(theta)), 89);
    int count = textureSize(u_g1_table, 0).x;
    float step = phi * (float(count) / 360.0);
    float column = floor(step);
    int left = int(column) % count;
    int right = (int(column) + 1) % count;
    float fraction = step - column;
    float g0 = g1Texel(left, index);
    float g1 = g1Texel(left, index + 1);
    g0 += fraction * (g1Texel(right, index) - g0);
    g1 += fraction * (g1Texel(right, index + 1) - g1);
    return g0 + (theta - float(index)) * (g1 - g0);
}
#elif defined(SHADOWING_NDF)
// shading.ndf_masking: G1 at the polar angle acos(c), linear in theta between whole degrees of
// the material's table (masking derived from the painted NDF, "shadowing": "ndf"), its values
// clamped to [0, 1] as read.
float ndfMasking(float c) {
    float theta = degrees(acos(clamp(c, 0.0, 1.0)));
    int index = min(int(floor(theta)), 89);
    float g0 = clamp(u_g1[index], 0.0, 1.0);
    return g0 + (theta - float(index)) * (clamp(u_g1[index + 1], 0.0, 1.0) - g0);
}
#endif

#ifdef SHADOWING
// shading.vgroove_shadowing, seed eq. 2 with the original Torrance-Sparrow 2s:
// G = min(1, 2 (n.h)(n.v) / (h.v), 2 (n.h)(n.l) / (h.v)), h.v floored at EPSILON.
float vgrooveShadowing(float nh, float nv, float nl, float hv) {
    hv = max(hv, EPSILON);
    return min(1.0, min(2.0 * nh * nv / hv, 2.0 * nh * nl / hv));
}
#endif

#ifdef FRESNEL
// shading.schlick_fresnel, seed eq. 3 per RGB channel: F = f0 + (1 - f0)(1 - h.v)^5.
vec3 schlickFresnel(vec3 f0, float hv) {
    float m = clamp(1.0 - hv, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}
#endif

#ifndef TIER_NDF
// shading.SPECULAR_CONVENTIONS: S's constant c, the seed's pi or the microfacet 4 (Walter et al. 2007).
#ifdef SPECULAR_MICROFACET
const float SPECULAR_CONSTANT = 4.0;
#else
const float SPECULAR_CONSTANT = PI;
#endif

// shading.s_factor, seed eq. 5: S = Li G F / (c (n.l)(n.v)), both cosines floored at
// EPSILON; G = 1 without SHADOWING, F = 1 without FRESNEL; clamped to [0, 1] with CLAMP_S
// (fixed-function hardware, seed 4.2 and 5.1). azimuths (of l, v) are read with MASKING_BY_AZIMUTH only.
vec3 sFactor(float nl, float nv, float nh, float hv, vec2 azimuths, vec3 li, vec3 f0) {
#if defined(MASKING_BY_AZIMUTH)
    float g = ndfMaskingByAzimuth(nl, azimuths.x) * ndfMaskingByAzimuth(nv, azimuths.y);
#elif defined(SHADOWING_NDF)
    float g = ndfMasking(nl) * ndfMasking(nv);
#elif defined(SHADOWING)
    float g = vgrooveShadowing(nh, nv, nl, hv);
#else
    float g = 1.0;
#endif
    vec3 s = li * (g / (SPECULAR_CONSTANT * max(nl, EPSILON) * max(nv, EPSILON)));
#ifdef FRESNEL
    s *= schlickFresnel(f0, hv);
#endif
#ifdef CLAMP_S
    s = clamp(s, 0.0, 1.0);
#endif
    return s;
}
#endif

// shading.specular_factor: everything of seed eq. 4's specular term but ks and p(h):
// S (n.l), or Li (n.l) with S dropped (TIER_NDF, seed 4.2); 0 where the term is undefined.
// This is what TIER_VERTEX computes per vertex and interpolates. The tangent frame (t, b) is
// read only by MASKING_BY_AZIMUTH (callers without one pass zeros).
vec3 specularFactor(vec3 n, vec3 t, vec3 b, vec3 l, vec3 v, vec3 li, vec3 f0) {
    vec4 h = halfVector(l, v);
    float nl = dot(n, l);
    float nv = dot(n, v);
    float nh = dot(n, h.xyz);
    if (!specularDefined(h, nl, nv, nh)) {
        return vec3(0.0);
    }
#ifdef TIER_NDF
    return li * nl;
#else
#ifdef MASKING_BY_AZIMUTH
    vec2 azimuths = vec2(maskingAzimuth(l, t, b), maskingAzimuth(v, t, b));
#else
    vec2 azimuths = vec2(0.0);
#endif
    return sFactor(nl, nv, nh, dot(h.xyz, v), azimuths, li, f0) * nl;
#endif
}

// shading.diffuse, seed eq. 4's diffuse term: (kd / pi) Li max(n.l, 0).
vec3 diffuseTerm(vec3 n, vec3 l, vec3 li, vec3 kd) {
    return kd / PI * li * max(dot(n, l), 0.0);
}

#ifdef ANISOTROPIC
const float DEGENERATE_SQUARED_LENGTH = 1e-6;  // frame.DEGENERATE_SQUARED_LENGTH

// frame.axis_tangents: t = normalize(a - (a.n) n); where a is parallel to n,
// the world basis vector least aligned with n (first of x, y, z on ties) replaces a.
vec3 axisTangent(vec3 n, vec3 a) {
    vec3 p = a - dot(a, n) * n;
    if (dot(p, p) < DEGENERATE_SQUARED_LENGTH * dot(a, a)) {
        vec3 m = abs(n);
        vec3 e = (m.x <= m.y && m.x <= m.z) ? vec3(1.0, 0.0, 0.0)
               : (m.y <= m.z ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0));
        p = e - dot(e, n) * n;
    }
    return safeNormalize(p);
}

#ifdef TANGENT_FROM_UV
// frame.t_or_axis: the (interpolated) UV tangent t where it is usable against n, else a.
vec3 tangentOrAxis(vec3 n, vec3 t, vec3 a) {
    vec3 p = t - dot(t, n) * n;
    float tt = dot(t, t);
    return (tt > 0.0 && dot(p, p) >= DEGENERATE_SQUARED_LENGTH * tt) ? t : a;
}
#endif

// shading.local_half_vector_xy (seed Fig. 1): NDF disk coordinates x = h.t, y = h.b, with
// b = n x t (frame.bitangents).
vec2 ndfCoords(vec3 h, vec3 t, vec3 b) {
    return vec2(dot(h, t), dot(h, b));
}
#else
// The isotropic shortcut (ndf/symmetry.py): p depends on n.h only and is looked up at
// (r, 0), r = |n x h| = sin of the angle between n and h. The cross product keeps r exact
// near h = n, where sqrt(1 - (n.h)^2) loses its digits to cancellation (Filament's
// D_GGX uses the same form). Chosen only where ndf.symmetry.is_isotropic holds.
vec2 ndfCoordsIsotropic(vec3 n, vec3 h) {
    return vec2(length(cross(n, h)), 0.0);
}
#endif

// ndf.projection.texture_coords: GL (s, t) = ((x + 1) / 2, (1 - y) / 2) for an
// image uploaded row 0 (y = +1) first.
vec2 ndfTexcoord(vec2 xy) {
    return vec2(xy.x + 1.0, 1.0 - xy.y) * 0.5;
}

// ndf.sample_bilinear: p at disk coordinates xy from the peak-scaled texture.
vec3 ndfLookup(sampler2D ndf, float peak, vec2 xy) {
    return textureLod(ndf, ndfTexcoord(xy), 0.0).rgb * peak;
}
