// ndf.frag - pixel stage of every tier: ka + sum over lights of the diffuse term and
// ks * (specular factor) * p(h) (seed eq. 4). The specular factor S (n.l) is computed here
// in TIER_PIXEL, comes interpolated from ndf.vert in TIER_VERTEX, and is Li (n.l) in
// TIER_NDF; with ENV the environment's terms (env.glsl) follow the lights; terms the variant leaves out (NO_AMBIENT, NO_DIFFUSE, NO_SPECULAR) are exactly 0
// for its scene. Output: linear RGB radiance, alpha 1 (coverage), or with DISPLAY_OUTPUT its
// display values for an 8-bit screen (display.glsl, tone mapped). Chunk order: README.md.

in vec3 v_position;
in vec3 v_normal;
#if defined(TANGENT_FROM_UV) && (defined(NDF_COORDS_PER_PIXEL) || defined(ENV))
in vec3 v_tangent;
#endif
#ifdef DIFFUSE_TEXTURE
in vec2 v_uv;
#endif
#if defined(TIER_VERTEX) && !defined(NO_SPECULAR)
in vec3 v_specular[NUM_LIGHTS];
#ifdef NDF_COORDS_PER_VERTEX
in vec2 v_ndf_coords[NUM_LIGHTS];
#endif
#endif

out vec4 fragColor;

void main() {
    vec3 n = safeNormalize(v_normal);
#ifndef NO_SPECULAR
    vec3 v = safeNormalize(u_eye - v_position);
#endif
#ifndef NO_DIFFUSE
    vec3 kd = u_kd;
#ifdef DIFFUSE_TEXTURE
    // Texture row 0 is uploaded first and is the top of the image: v = 0 is the bottom.
    kd *= textureLod(u_diffuse_texture, vec2(v_uv.x, 1.0 - v_uv.y), 0.0).rgb;
#endif
#endif
#if defined(ANISOTROPIC) && (defined(NDF_COORDS_PER_PIXEL) || defined(ENV))
#ifdef TANGENT_FROM_UV
    vec3 t = axisTangent(n, tangentOrAxis(n, v_tangent, u_tangent_axis));
#else
    vec3 t = axisTangent(n, u_tangent_axis);
#endif
    vec3 b = cross(n, t);
#endif
#ifdef NO_AMBIENT
    vec3 colour = vec3(0.0);  // ka = 0: the ambient term is exactly 0
#else
    vec3 colour = u_ka;
#endif
#if !defined(NO_DIFFUSE) || !defined(NO_SPECULAR)
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 l = lightDirection(u_light_vector[i], v_position);
        vec3 li = u_light_radiance[i];
#ifndef NO_DIFFUSE
        colour += diffuseTerm(n, l, li, kd);
#endif
#ifndef NO_SPECULAR
#ifdef NDF_COORDS_PER_VERTEX
        // Seed-faithful: interpolated factor times the texture at interpolated coordinates.
        vec3 factor = v_specular[i];
        vec2 xy = v_ndf_coords[i];
#else
        vec4 h = halfVector(l, v);
        float nh = dot(n, h.xyz);
#ifdef TIER_VERTEX
        // The interpolated factor, masked where this pixel has no specular term.
        vec3 factor = specularDefined(h, dot(n, l), dot(n, v), nh) ? v_specular[i] : vec3(0.0);
#else
#ifdef ANISOTROPIC
        vec3 factor = specularFactor(n, t, b, l, v, li, MATERIAL_F0);
#else
        vec3 factor = specularFactor(n, vec3(0.0), vec3(0.0), l, v, li, MATERIAL_F0);  // no tangent frame
#endif
#endif
#ifdef ANISOTROPIC
        vec2 xy = ndfCoords(h.xyz, t, b);
#else
        vec2 xy = ndfCoordsIsotropic(n, h.xyz);
#endif
#endif
        if (any(greaterThan(factor, vec3(0.0)))) {
            colour += u_ks * factor * ndfLookup(u_ndf, u_ndf_peak, xy);
        }
#endif
    }
#endif
#ifdef ENV
    // The environment (env.glsl): the same terms, its sparse texels as lights, the smooth rest
    // prefiltered (diffuse) and importance sampled (specular). Absent terms pass zeros, unread.
#ifndef ANISOTROPIC
    vec3 t = vec3(0.0), b = vec3(0.0);
#ifdef ENV_SAMPLES
    envFrame(n, t, b);
#endif
#endif
#ifdef NO_DIFFUSE
    vec3 kd = vec3(0.0);
#endif
#ifdef NO_SPECULAR
    colour += envShade(n, t, b, vec3(0.0), kd, vec3(0.0));
#else
    colour += envShade(n, t, b, v, kd, u_ks);
#endif
#endif
#ifdef DISPLAY_OUTPUT
    fragColor = vec4(displayEncode(colour, u_display_gain), 1.0);  // display.glsl
#else
    fragColor = vec4(colour, 1.0);
#endif
}
