// mtlstudio lighting functions, shared by preview.vert (Gouraud) and preview.frag (flat, Phong),
// and run over tables of inputs by tests/test_glsl_lighting.py against the float64 twins in
// mtlstudio/render/lighting64.py.  All vectors are in world space.
//
// References
//  [1] B. T. Phong, "Illumination for computer generated pictures", CACM 18(6), 1975:
//      C = Ke + Ka Ia + sum_lights att [ Kd Id max(N.L, 0) + Ks Is max(R.V, 0)^Ns ],  R = reflect(-L, N).
//  [2] J. F. Blinn, "Models of light reflection for computer synthesized pictures", SIGGRAPH 1977:
//      the half vector H = normalize(L + V) and max(N.H, 0)^Ns instead of (R.V)^Ns.
//  [3] Lambert's cosine law: diffuse ~ max(N.L, 0).
//  [4] F. Giesen, "The Blinn-Phong normalization zoo", 2009: (Ns + 8) / (8 pi) makes the
//      Blinn-Phong lobe roughly energy-conserving (ENERGY_NORM).
//  [5] M. Mikkelsen, "Bump mapping unparametrized surfaces on the GPU", 2010 (bump via derivatives).
//  [6] Wavefront MTL spec: illum 0 = colour only, 1 = ambient + diffuse, 2 = + specular.
//
// Guards (each one is tested on the GPU and in the float64 reference):
//  * safe_normalize(0) = 0, never NaN: a zero normal gets no diffuse or specular light; a zero
//    half vector (L = -V) gets no highlight.
//  * spec_pow(x, Ns): x^0 = 1 (pow(0, 0) is undefined in GLSL), x <= 0 gives 0, and Ns up to 1e5
//    or more underflows to 0 instead of misbehaving.
//  * The highlight is gated on N.L > 0: a light behind the surface leaks no specular.
//  * attenuation: the denominator kc + kl d + kq d^2 is at least ATT_MIN_DENOM (1e-4), so a point
//    light on the surface (d = 0) with kc = 0 gives a finite factor (at most 1e4).
//  * The spot falloff uses smoothstep only when the cone has a width (smoothstep(a, a, x) is undefined).

#define PI 3.14159265358979323846
#define ATT_MIN_DENOM 1e-4

vec3 safe_normalize(vec3 v) {
    float l2 = dot(v, v);
    return l2 > 1e-30 ? v * inversesqrt(l2) : vec3(0.0);
}

float spec_pow(float x, float n) {
    if (n <= 0.0) return 1.0;
    if (x <= 0.0) return 0.0;
    return exp2(n * log2(min(x, 1.0)));
}

float lambert(vec3 N, vec3 L) {
    return max(dot(N, L), 0.0);
}

float blinn_phong_spec(vec3 N, vec3 L, vec3 V, float Ns) {
    if (dot(N, L) <= 0.0) return 0.0;
    vec3 H = safe_normalize(L + V);
    return spec_pow(dot(N, H), Ns);
}

float phong_spec(vec3 N, vec3 L, vec3 V, float Ns) {
    if (dot(N, L) <= 0.0) return 0.0;
    vec3 R = reflect(-L, N);
    return spec_pow(dot(R, V), Ns);
}

float energy_factor(float Ns) {
    return (Ns + 8.0) / (8.0 * PI);
}

float attenuation(vec3 k, float d) {
    return 1.0 / max(k.x + k.y * d + k.z * d * d, ATT_MIN_DENOM);
}

// L: direction toward the light; D: the direction the spot shines; cos_cone = (cos inner, cos outer)
float spot_factor(vec3 L, vec3 D, vec2 cos_cone) {
    float c = dot(-L, D);
    if (cos_cone.x - cos_cone.y <= 1e-6) return c >= cos_cone.y ? 1.0 : 0.0;
    return smoothstep(cos_cone.y, cos_cone.x, c);
}

float specular_term(vec3 N, vec3 L, vec3 V, float Ns) {
#if defined(MODEL_PHONG)
    float s = phong_spec(N, L, V, Ns);
#else
    float s = blinn_phong_spec(N, L, V, Ns);
#endif
#if defined(ENERGY_NORM)
    s *= energy_factor(Ns);
#endif
    return s;
}
