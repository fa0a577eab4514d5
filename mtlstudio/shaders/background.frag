// Environment background pass: the scene's environment seen along each view ray, at the
// prefiltered level u_bg_lod (a little blurred, so that it does not compete with the object),
// opaque.  Needs the HAS_ENV uniforms of environment.glsl.
#include "lighting.glsl"
#include "environment.glsl"

in vec3 v_ray_far;
in vec3 v_ray_near;
uniform float u_bg_lod;
out vec4 f_color;

void main() {
    vec3 d = safe_normalize(v_ray_far - v_ray_near);
    f_color = vec4(latlong_radiance(u_env_radiance, u_env_rot, d, u_bg_lod) * u_env_intensity, 1.0);
}
