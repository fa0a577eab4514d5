// mtlstudio preview: vertex stage.  World-space positions, normals (through the cofactor normal
// matrix, see transforms.normal_matrix) and tangents; in Gouraud mode, the lighting too.
// Feature defines are injected after #version by mtlstudio/render/programs.py.

#include "lighting.glsl"
#include "lights.glsl"

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_tangent;

uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
uniform vec3 u_camera;
uniform float u_Ns;

out vec3 v_pos;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_tangent;
#if defined(SHADING_GOURAUD)
out vec3 v_diffuse;
out vec3 v_specular;
#endif

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_pos = world.xyz;
    v_normal = u_normal_matrix * in_normal;
    v_tangent = vec4(mat3(u_model) * in_tangent.xyz, in_tangent.w);
    v_uv = in_uv;
    gl_Position = u_view_proj * world;
#if defined(SHADING_GOURAUD)
    vec3 N = safe_normalize(v_normal);
    vec3 V = safe_normalize(u_camera - v_pos);
    accumulate_lights(v_pos, N, V, u_Ns, v_diffuse, v_specular);
#endif
}
