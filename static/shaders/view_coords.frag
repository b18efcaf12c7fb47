// view_coords.frag - auxiliary fragment stage for painting on the lit view: per pixel, the
// NDF disk coordinates (x, y) = (h.t, h.b) of light u_coords_light's half vector in that
// pixel's tangent frame, computed by model.glsl exactly as ndf.frag looks p(h) up (per
// vertex with VERTEX_NDF_COORDS), and z = 1 where that light has a specular term (else 0).
// Output (x, y, z, 1) into a float target cleared to 0, so alpha is coverage. Compiled only
// with ANISOTROPIC: a stroke makes the NDF anisotropic, and then the tangent frame applies.

#ifndef ANISOTROPIC
#error view_coords.frag needs ANISOTROPIC
#endif

in vec3 v_position;
in vec3 v_normal;
#if defined(TANGENT_FROM_UV) && defined(NDF_COORDS_PER_PIXEL)
in vec3 v_tangent;
#endif
#ifdef NDF_COORDS_PER_VERTEX
in vec2 v_ndf_coords[NUM_LIGHTS];
#endif

uniform int u_coords_light;  // which light's half vector, 0 .. NUM_LIGHTS - 1

out vec4 fragColor;

void main() {
    vec3 n = safeNormalize(v_normal);
    vec3 v = safeNormalize(u_eye - v_position);
    vec4 lightVector = u_light_vector[0];
#ifdef NDF_COORDS_PER_VERTEX
    vec2 xy = v_ndf_coords[0];
#endif
    for (int i = 1; i < NUM_LIGHTS; ++i) {
        if (i == u_coords_light) {
            lightVector = u_light_vector[i];
#ifdef NDF_COORDS_PER_VERTEX
            xy = v_ndf_coords[i];
#endif
        }
    }
    vec3 l = lightDirection(lightVector, v_position);
    vec4 h = halfVector(l, v);
    bool lit = specularDefined(h, dot(n, l), dot(n, v), dot(n, h.xyz));
#ifdef NDF_COORDS_PER_PIXEL
#ifdef TANGENT_FROM_UV
    vec3 t = axisTangent(n, tangentOrAxis(n, v_tangent, u_tangent_axis));
#else
    vec3 t = axisTangent(n, u_tangent_axis);
#endif
    vec2 xy = ndfCoords(h.xyz, t, cross(n, t));
#endif
    fragColor = vec4(xy, lit ? 1.0 : 0.0, 1.0);
}
