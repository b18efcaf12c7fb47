// interface.glsl - the uniforms of every program (both stages include it; a stage that
// does not read one leaves it inactive). Units and formats: README.md.

uniform mat4 u_view_projection;             // world -> clip (the mesh is in world space)
#ifdef MODEL_MATRIX
uniform mat4 u_model;                       // object -> world, for hosts whose meshes are not in world space
uniform mat3 u_model_normal;                // its inverse transpose, for normals
#endif
uniform vec3 u_eye;                         // camera position, world space
uniform vec4 u_light_vector[NUM_LIGHTS];    // (direction to light, 0) or (position, 1)
uniform vec3 u_light_radiance[NUM_LIGHTS];  // Li = color * intensity, linear RGB
#ifndef NO_AMBIENT
uniform vec3 u_ka;
#endif
#ifndef NO_DIFFUSE
uniform vec3 u_kd;
#endif
#ifndef NO_SPECULAR
uniform vec3 u_ks;
#endif
#ifdef FRESNEL
uniform vec3 u_f0;
#define MATERIAL_F0 u_f0
#else
#define MATERIAL_F0 vec3(1.0)  // not read: F = 1 without FRESNEL
#endif
#ifndef NO_SPECULAR
uniform sampler2D u_ndf;                    // p / peak, linear RGB, bilinear, clamp to edge
uniform float u_ndf_peak;                   // the NDF's largest texel value
#endif
#ifdef MASKING_BY_AZIMUTH
uniform highp sampler2D u_g1_table;         // R32F, G1 of the NDF at azimuth 360 j / width degrees (column j), theta = i degrees (row i); texelFetch
#elif defined(SHADOWING_NDF)
uniform float u_g1[91];                     // G1 of the NDF at theta = 0..90 degrees (shading.MASKING_ANGLES_DEG)
#endif
#ifdef ANISOTROPIC
uniform vec3 u_tangent_axis;                // the material's tangent axis (unit length)
#endif
#ifdef DIFFUSE_TEXTURE
uniform sampler2D u_diffuse_texture;        // linear RGB kd multiplier, bilinear, repeat
#endif
#ifdef DISPLAY_OUTPUT
uniform float u_display_gain;               // 2^exposure, for output straight to an 8-bit screen
#endif
