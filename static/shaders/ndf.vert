// ndf.vert - vertex stage of every tier. Passes world position and normal (and the UV
// tangent / texture coordinates where the variant reads them) to ndf.frag; in TIER_VERTEX
// it evaluates the seed's per-vertex part: S (n.l) for each light (seed 4.2), and with
// VERTEX_NDF_COORDS the NDF coordinates of h too. The mesh is in world space, unless
// MODEL_MATRIX (a host's scene graph: three.js) brings it there. Chunk order: README.md.

#if !defined(POSITION_LOC) || !defined(NORMAL_LOC)
#error POSITION_LOC and NORMAL_LOC must be defined
#endif
#if defined(TANGENT_FROM_UV) && !defined(TANGENT_LOC)
#error TANGENT_FROM_UV needs TANGENT_LOC
#endif
#if defined(DIFFUSE_TEXTURE) && !defined(TEXCOORD_0_LOC)
#error DIFFUSE_TEXTURE needs TEXCOORD_0_LOC
#endif

layout(location = POSITION_LOC) in vec3 position;
layout(location = NORMAL_LOC) in vec3 normal;
#ifdef TANGENT_FROM_UV
layout(location = TANGENT_LOC) in vec3 tangent;
#endif
#ifdef DIFFUSE_TEXTURE
layout(location = TEXCOORD_0_LOC) in vec2 uv;
#endif

out vec3 v_position;
out vec3 v_normal;
#if defined(TANGENT_FROM_UV) && (defined(NDF_COORDS_PER_PIXEL) || defined(ENV))
out vec3 v_tangent;
#endif
#ifdef DIFFUSE_TEXTURE
out vec2 v_uv;
#endif
#if defined(TIER_VERTEX) && !defined(NO_SPECULAR)
out vec3 v_specular[NUM_LIGHTS];
#ifdef NDF_COORDS_PER_VERTEX
out vec2 v_ndf_coords[NUM_LIGHTS];
#endif
#endif

void main() {
#ifdef MODEL_MATRIX
    // A scene graph's mesh in its object space (three.js): to world space first.
    vec3 world = (u_model * vec4(position, 1.0)).xyz;
    vec3 worldNormal = u_model_normal * normal;
#ifdef TANGENT_FROM_UV
    vec3 worldTangent = mat3(u_model) * tangent;
#endif
#else
    vec3 world = position;
    vec3 worldNormal = normal;
#ifdef TANGENT_FROM_UV
    vec3 worldTangent = tangent;
#endif
#endif
    v_position = world;
    v_normal = worldNormal;
#if defined(TANGENT_FROM_UV) && (defined(NDF_COORDS_PER_PIXEL) || defined(ENV))
    v_tangent = worldTangent;
#endif
#ifdef DIFFUSE_TEXTURE
    v_uv = uv;
#endif
#if defined(TIER_VERTEX) && !defined(NO_SPECULAR)
    vec3 n = safeNormalize(worldNormal);
    vec3 v = safeNormalize(u_eye - world);
#if defined(NDF_COORDS_PER_VERTEX) || defined(MASKING_BY_AZIMUTH)
#ifdef TANGENT_FROM_UV
    vec3 t = axisTangent(n, tangentOrAxis(n, worldTangent, u_tangent_axis));
#else
    vec3 t = axisTangent(n, u_tangent_axis);
#endif
    vec3 b = cross(n, t);
#else
    vec3 t = vec3(0.0), b = vec3(0.0);  // no tangent frame: nothing here reads one
#endif
    for (int i = 0; i < NUM_LIGHTS; ++i) {
        vec3 l = lightDirection(u_light_vector[i], world);
        v_specular[i] = specularFactor(n, t, b, l, v, u_light_radiance[i], MATERIAL_F0);
#ifdef NDF_COORDS_PER_VERTEX
        v_ndf_coords[i] = ndfCoords(halfVector(l, v).xyz, t, b);  // the seed's (h.t, h.b)
#endif
    }
#endif
    gl_Position = u_view_projection * vec4(world, 1.0);
}
