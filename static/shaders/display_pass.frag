// display_pass.frag - the display transform (display.glsl) of a float image: texel (i, j)
// of u_image becomes pixel (i, j) of the 8-bit target, so an image uploaded row 0 first is
// read back row 0 first. Used for the server's PNGs (any tier, the reference's numpy output
// too) and by the browser's test hook. Chunk order: README.md.

uniform sampler2D u_image;      // linear RGB radiance (alpha ignored), float
uniform float u_display_gain;   // 2^exposure

out vec4 fragColor;

void main() {
    vec3 linear = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0).rgb;
    fragColor = vec4(displayEncode(linear, u_display_gain), 1.0);
}
