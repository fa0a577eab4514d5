// Test harness: runs usd_light and its parts (usdpreviewsurface.glsl) over a table of inputs, one
// vertex per row, returning the results through transform feedback (tests/test_usd_surface.py).

#include "lighting.glsl"
#include "usdpreviewsurface.glsl"

in vec3 in_N;
in vec3 in_L;
in vec3 in_E;
in vec3 in_diffuse;
in vec3 in_specular;
in vec4 in_params;   // metallic, roughness, clearcoat, clearcoat roughness
in vec3 in_more;     // ior, occlusion, specular workflow (0 / 1)

out vec3 out_light;
out float out_ggx;
out float out_vis;
out float out_schlick;

void main() {
    UsdSurface s = UsdSurface(in_diffuse, in_specular, in_params.x, in_params.y, in_params.z, in_params.w,
                              in_more.x, in_more.y, in_more.z > 0.5);
    out_light = usd_light(in_N, in_L, in_E, s);
    vec3 H = safe_normalize(in_L + in_E);
    out_ggx = usd_ggx(in_params.y, max(dot(in_N, H), 0.0));
    out_vis = usd_visibility(in_params.y, dot(in_N, in_L), dot(in_N, in_E));
    out_schlick = usd_schlick(max(dot(in_E, H), 0.0));
    gl_Position = vec4(0.0);
}
