// env_background.frag - what is seen behind the mesh in an environment: the map along each
// pixel's view ray, at mip level u_env_background_lod (0: the environment itself; higher:
// "blurred"). Drawn with display_pass.vert; the mesh is drawn over it. Chunk order: README.md.

uniform mat4 u_inverse_view_projection;  // clip -> world
uniform vec2 u_viewport;                 // width, height in pixels
uniform vec3 u_eye;
uniform float u_env_background_lod;

out vec4 fragColor;

void main() {
    vec2 ndc = gl_FragCoord.xy / u_viewport * 2.0 - 1.0;
    vec4 far = u_inverse_view_projection * vec4(ndc, 1.0, 1.0);
    vec3 direction = normalize(far.xyz / far.w - u_eye);
    fragColor = vec4(envRadiance(direction, u_env_background_lod), 0.0);
}
