// Test harness: runs the functions of lighting.glsl over a table of inputs (one vertex per row)
// and returns their results through transform feedback (tests/test_glsl_lighting.py).

#include "lighting.glsl"

in vec3 in_N;
in vec3 in_L;
in vec3 in_V;
in float in_Ns;
in vec3 in_att;     // kc, kl, kq
in float in_d;      // distance
in vec3 in_D;       // spot direction
in vec2 in_cone;    // cos inner, cos outer
in float in_x;      // argument of spec_pow

out vec3 out_normalized;   // safe_normalize(in_N)
out float out_lambert;
out float out_blinn;
out float out_phong;
out float out_pow;
out float out_att;
out float out_spot;
out float out_energy;

void main() {
    out_normalized = safe_normalize(in_N);
    out_lambert = lambert(in_N, in_L);
    out_blinn = blinn_phong_spec(in_N, in_L, in_V, in_Ns);
    out_phong = phong_spec(in_N, in_L, in_V, in_Ns);
    out_pow = spec_pow(in_x, in_Ns);
    out_att = attenuation(in_att, in_d);
    out_spot = spot_factor(in_L, in_D, in_cone);
    out_energy = energy_factor(in_Ns);
    gl_Position = vec4(0.0);
}
