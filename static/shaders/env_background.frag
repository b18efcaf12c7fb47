// env_background.frag - what is seen behind the mesh in an environment: the map along each
// pixel's view ray, at mip level u_env_background_lod (0: the environment itself; higher:
// "blurred"). Drawn with display_pass.vert; the mesh is drawn over it. Alpha 0: no coverage.
// With DISPLAY_OUTPUT (the editor's view) it writes display values (display.glsl) instead of
// linear radiance. Chunk order: README.md.

uniform mat4 u_inverse_view_projection;  // clip -> world
uniform vec2 u_viewport;                 // width, height in pixels
uniform vec3 u_eye;
uniform float u_env_background_lod;
#ifdef DISPLAY_OUTPUT
uniform float u_display_gain;            // 2^exposure
#endif

out vec4 fragColor;

void main() {
    vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
    vec4 far = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
    vec3 direction = normalize(far.xyz / far.w - u_eye);
#ifdef DISPLAY_OUTPUT
    fragColor = vec4(displayEncode(envRadiance(direction, u_env_background_lod), u_display_gain), 1.0);
#else
    fragColor = vec4(envRadiance(direction, u_env_background_lod), 0.0);
#endif
}
