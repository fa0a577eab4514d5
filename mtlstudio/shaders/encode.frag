// Display encoding pass: un-premultiply, clamp to [0, 1], encode sRGB (IEC 61966-2-1), into an
// 8-bit target, so a PNG / JPEG thumbnail needs no per-pixel work on the CPU.
uniform sampler2D u_image;
uniform bool u_keep_alpha;  // false: the image over black (JPEG)
in vec2 v_uv;
out vec4 f_color;

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec4 p = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0);
    float a = clamp(p.a, 0.0, 1.0);
    vec3 rgb = u_keep_alpha ? (a > 0.0 ? p.rgb / a : vec3(0.0)) : p.rgb;
    f_color = vec4(linear_to_srgb(rgb), u_keep_alpha ? a : 1.0);
}
