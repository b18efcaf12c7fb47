// display_pass.frag - the display transform (display.glsl) of a float image: texel (i, j)
// of u_image becomes pixel (i, j) of the 8-bit target, so an image uploaded row 0 first is
// read back row 0 first. Used for the server's PNGs (any tier, the reference's numpy output
// too) and by the browser's test hook; with COVERED_ONLY only the mesh's texels (alpha > 0), over
// the backdrop already drawn (the editor's progressive refinement). Chunk order: README.md.

uniform sampler2D u_image;      // linear RGB radiance, float (alpha: coverage, read with COVERED_ONLY)
uniform float u_display_gain;   // 2^exposure

out vec4 fragColor;

void main() {
    vec4 texel = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0);
#ifdef COVERED_ONLY
    if (texel.a <= 0.0) {
        discard;  // not the mesh: what is drawn behind it stays (the browser's progressive refinement)
    }
#endif
    fragColor = vec4(displayEncode(texel.rgb, u_display_gain), 1.0);
}
