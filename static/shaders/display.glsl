// display.glsl - the display transform for an 8-bit sRGB screen or PNG: linear radiance
// x gain (2^exposure), then a tone map chosen by one define, then sRGB encoding. Not part of
// the model: measurements (trade panel, bench, parity tests) compare linear radiance.
// The editor's view (ndf.frag with DISPLAY_OUTPUT), the server's thumbnails and the CLI's PNG
// (display_pass.frag over any float image) all call displayEncode. See README.md.
//
//   TONE_MAP_NEUTRAL  Khronos PBR Neutral (2024): hue-preserving, identity up to a 0.04 toe
//                     offset below its knee at 0.76, then a smooth shoulder that never reaches 1
//   TONE_MAP_LINEAR   clip to [0, 1]: the plain transform, for exact comparisons
//   TONE_MAP_ACES     K. Narkowicz's 2015 fit of the ACES filmic curve (input pre-scaled by 0.6)
//   TONE_MAP_AGX      T. Sobotka's AgX base look, B. Wrensch's 2023 polynomial fit

#if defined(TONE_MAP_NEUTRAL)
#elif defined(TONE_MAP_LINEAR)
#elif defined(TONE_MAP_ACES)
#elif defined(TONE_MAP_AGX)
#else
#error define one of TONE_MAP_NEUTRAL TONE_MAP_LINEAR TONE_MAP_ACES TONE_MAP_AGX
#endif

// IEC 61966-2-1 encoding of values clipped to [0, 1] (ndfshade_core.colour.linear_to_srgb).
vec3 srgbEncode(vec3 linear) {
    vec3 c = clamp(linear, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

#if defined(TONE_MAP_NEUTRAL)
const float NEUTRAL_KNEE = 0.76;          // 0.8 - the 0.04 toe offset: start of the shoulder
const float NEUTRAL_DESATURATION = 0.15;

vec3 toneMap(vec3 c) {
    // Toe: subtract 0.04 (a quadratic blend below 0.08, so black stays black).
    float low = min(c.r, min(c.g, c.b));
    c -= low < 0.08 ? low - 6.25 * low * low : 0.04;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < NEUTRAL_KNEE) {
        return c;
    }
    // Shoulder: the peak channel is compressed towards 1 (never reaching it), the others scaled
    // with it so hue is kept, then blended towards white as the compression grows.
    float room = 1.0 - NEUTRAL_KNEE;
    float compressed = 1.0 - room * room / (peak + room - NEUTRAL_KNEE);
    c *= compressed / peak;
    float towardsWhite = 1.0 - 1.0 / (NEUTRAL_DESATURATION * (peak - compressed) + 1.0);
    return mix(c, vec3(compressed), towardsWhite);
}
#elif defined(TONE_MAP_LINEAR)
vec3 toneMap(vec3 c) {
    return clamp(c, 0.0, 1.0);
}
#elif defined(TONE_MAP_ACES)
vec3 toneMap(vec3 c) {
    c *= 0.6;
    return clamp(c * (2.51 * c + 0.03) / (c * (2.43 * c + 0.59) + 0.14), 0.0, 1.0);
}
#elif defined(TONE_MAP_AGX)
// Log2 range of the AgX encoding, in stops around middle grey 0.18.
const float AGX_MIN_EV = -12.47393;
const float AGX_MAX_EV = 4.026069;

vec3 toneMap(vec3 c) {
    // Inset into the AgX working space (columns as published), then a log2 encoding of the range.
    const mat3 inset = mat3(0.842479062253094, 0.0423282422610123, 0.0423756549057051,
                            0.0784335999999992, 0.878468636469772, 0.0784336,
                            0.0792237451477643, 0.0791661274605434, 0.879142973793104);
    const mat3 outset = mat3(1.19687900512017, -0.0528968517574562, -0.0529716355144438,
                             -0.0980208811401368, 1.15190312990417, -0.0980434501171241,
                             -0.0990297440797205, -0.0989611768448433, 1.15107367264116);
    vec3 e = clamp(log2(max(inset * c, vec3(1e-10))), AGX_MIN_EV, AGX_MAX_EV);
    e = (e - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
    // The sigmoid, as a degree-6 polynomial of the encoded value; its output is display-encoded
    // with a 2.2 gamma, which is undone so every operator here returns linear display light.
    vec3 e2 = e * e;
    vec3 e4 = e2 * e2;
    vec3 s = 15.5 * e4 * e2 - 40.14 * e4 * e + 31.96 * e4 - 6.868 * e2 * e + 0.4298 * e2 + 0.1191 * e - 0.00232;
    return pow(clamp(outset * s, 0.0, 1.0), vec3(2.2));
}
#endif

// Display value in [0, 1] of linear radiance: x gain, tone map, sRGB encode.
vec3 displayEncode(vec3 linear, float gain) {
    return srgbEncode(toneMap(max(linear * gain, vec3(0.0))));
}
