// env_map.glsl - the environment map as a function of direction: radiance
// intensity * E(R^-1 d), E equirectangular (+Y up, u = 0.5 + atan(d.x, -d.z) / 2pi,
// v = acos(d.y) / pi, row 0 = +Y uploaded first, u repeats), R the turn by rotation_deg about
// +Y (counter-clockwise seen from above). Shared by env.glsl (the model's environment terms),
// env_background.frag (what is seen behind the mesh) and env_prefilter.frag (the `prefiltered`
// method's M). Chunk order: README.md.

uniform sampler2D u_env;          // linear RGB radiance, intensity not applied, with its mip chain;
                                  // level 0's alpha: the light-sample density per sr (prefilter.sampling_density)
uniform vec2 u_env_rotation;      // (cos, sin) of rotation_deg
uniform float u_env_intensity;

const float ENV_PI = 3.14159265358979;

// The environment's own direction of world direction d: the inverse turn about +Y.
vec3 envLocal(vec3 d) {
    vec2 r = u_env_rotation;  // (cos, sin) of rotation_deg
    return vec3(r.x * d.x - r.y * d.z, d.y, r.y * d.x + r.x * d.z);
}

// The world direction of environment-frame direction e: the turn about +Y.
vec3 envWorld(vec3 e) {
    vec2 r = u_env_rotation;
    return vec3(r.x * e.x + r.y * e.z, e.y, -r.y * e.x + r.x * e.z);
}

// ndfshade_core/environment/mapping.py direction_to_uv: GL texture coordinates of a direction.
vec2 envTexcoord(vec3 d) {
    return vec2(0.5 + atan(d.x, -d.z) / (2.0 * ENV_PI), acos(clamp(d.y, -1.0, 1.0)) / ENV_PI);
}

// mapping.uv_to_direction: the unit environment-frame direction at texture coordinates uv.
vec3 envDirection(vec2 uv) {
    float theta = ENV_PI * uv.y, phi = 2.0 * ENV_PI * (uv.x - 0.5);
    return vec3(sin(theta) * sin(phi), cos(theta), -sin(theta) * cos(phi));
}

// intensity * E in world direction d at mip level lod (0 = the map itself).
vec3 envRadiance(vec3 d, float lod) {
    return textureLod(u_env, envTexcoord(envLocal(d)), lod).rgb * u_env_intensity;
}
