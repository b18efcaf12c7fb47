// env_prefilter.frag - one level of M, the painted lobe's mean of E around each direction
// (ndfshade_core/render/env_prefiltered.py prefiltered_map, its float64 definition): drawn with
// display_pass.vert into one layer of M's 3D texture, one fragment per texel of the W x W/2
// equirectangular level, environment frame, intensity not applied. At the texel's direction n with
// the frame's tangent t (u_prefilter_tangents: the isotropic frame, or the tangent axis projected),
// the level's lobe samples (u_prefilter_lobe rows 2k and 2k + 1: (l in the frame (t, b = n x t, n),
// the shorter side of the sample's footprint), (its weight p / density, 0)) are read from the smooth
// map at the mip level where one texel spans that side, as env.glsl reads a `sampled` sample at v = n.
// M = sum E w / sum w per channel. Chunk order: README.md.

uniform sampler2D u_prefilter_lobe;      // lobe samples x (2 x levels), nearest
uniform sampler2D u_prefilter_tangents;  // W x W/2: the frame's t at each texel of M, nearest
uniform int u_prefilter_level;           // which level of M (its lobe narrowed by MAP_SCALES[level])
uniform float u_env_texel_solid_angle;   // 4 pi / (W H) of the smooth map's level 0

out vec4 fragColor;

void main() {
    ivec2 texel = ivec2(gl_FragCoord.xy);  // row 0 = +Y, as M is stored
    vec2 size = vec2(textureSize(u_prefilter_tangents, 0));
    vec3 n = envDirection(gl_FragCoord.xy / size);
    vec3 t = texelFetch(u_prefilter_tangents, texel, 0).xyz;
    vec3 b = cross(n, t);
    vec3 total = vec3(0.0), weights = vec3(0.0);
    int count = textureSize(u_prefilter_lobe, 0).x;
    for (int i = 0; i < count; ++i) {
        vec4 weight = texelFetch(u_prefilter_lobe, ivec2(i, 2 * u_prefilter_level + 1), 0);
        if (weight.a <= 0.0) {
            continue;  // outside the disk or below the horizon
        }
        vec4 s = texelFetch(u_prefilter_lobe, ivec2(i, 2 * u_prefilter_level), 0);  // (l, shorter side)
        vec3 d = s.x * t + s.y * b + s.z * n;
        float lod = max(log2(s.w * inversesqrt(u_env_texel_solid_angle)), 0.0);
        total += textureLod(u_env, envTexcoord(d), lod).rgb * weight.rgb;
        weights += weight.rgb;
    }
    fragColor = vec4(total / weights, 1.0);
}
