// Environment background pass: a full-screen triangle; each pixel's view ray in world space.
uniform mat4 u_inv_view_proj;
out vec3 v_ray_far;
out vec3 v_ray_near;

void main() {
    vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2) * 2.0 - 1.0;
    vec4 f = u_inv_view_proj * vec4(p, 1.0, 1.0);
    vec4 n = u_inv_view_proj * vec4(p, -1.0, 1.0);
    v_ray_far = f.xyz / f.w;
    v_ray_near = n.xyz / n.w;
    gl_Position = vec4(p, 0.0, 1.0);
}
