// mtlstudio preview: fragment stage.
//   C = Ke + Ka Ia + sum_lights att [ Kd Id max(N.L, 0) + (N.L > 0 ? Ks Is spec : 0) ]
// with the maps multiplying their factors (map_Kd x Kd, map_Ks x Ks, map_Ns x Ns, map_d x d);
// see lighting.glsl for the equations, their references and their guards.
// Reflection (HAS_REFLECTION: illum 3-9 with Ks, the MTL spec's "Ks x Ir"): + Ks' Ir(R), R = reflect(-V, N),
// Ir from the material's refl map or the scene's environment, blurred by sharpness (a mip level);
// Ks' = Ks, or with Fresnel (REFL_FRESNEL: illum 5, 7) Ks + (1 - Ks)(1 - N.V)^5.  With --ambient env
// (AMBIENT_ENV) Ia is the environment's irradiance E/pi(N) instead of the constant u_ambient.
// Output is premultiplied: (C * alpha, alpha), alpha = d x map_d (1 without HAS_ALPHA).

#if defined(PRECISION_MEDIUMP)
precision mediump float;  // honoured by GLES drivers; desktop GL (and llvmpipe) computes in float32 anyway
#endif

#include "lighting.glsl"
#include "lights.glsl"
#include "environment.glsl"

#define BUMP_SCALE 0.05   // world units per unit of height map value, times -bm

in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_tangent;
#if defined(SHADING_GOURAUD)
in vec3 v_diffuse;
in vec3 v_specular;
#endif

uniform vec3 u_camera;
uniform vec3 u_ambient;
uniform vec3 u_Ka;
uniform vec3 u_Kd;
uniform vec3 u_Ks;
uniform vec3 u_Ke;
uniform float u_Ns;
uniform float u_opacity;

// one sampler and one (scale.xy, offset.xy) transform per map; scalar maps pick a channel
#if defined(HAS_MAP_KA)
uniform sampler2D u_map_Ka; uniform vec4 u_xf_Ka;
#endif
#if defined(HAS_MAP_KD)
uniform sampler2D u_map_Kd; uniform vec4 u_xf_Kd;
#endif
#if defined(HAS_MAP_KS)
uniform sampler2D u_map_Ks; uniform vec4 u_xf_Ks;
#endif
#if defined(HAS_MAP_KE)
uniform sampler2D u_map_Ke; uniform vec4 u_xf_Ke;
#endif
#if defined(HAS_MAP_NS)
uniform sampler2D u_map_Ns; uniform vec4 u_xf_Ns; uniform vec4 u_ch_Ns;
#endif
#if defined(HAS_MAP_D)
uniform sampler2D u_map_d; uniform vec4 u_xf_d; uniform vec4 u_ch_d;
#endif
#if defined(HAS_NORM)
uniform sampler2D u_map_norm; uniform vec4 u_xf_norm; uniform float u_bm_norm;
#endif
#if defined(HAS_BUMP)
uniform sampler2D u_map_bump; uniform vec4 u_xf_bump; uniform vec4 u_ch_bump; uniform float u_bm_bump;
#endif

out vec4 f_color;

// In the all-features program the normal-perturbing maps are switched by uniforms, so that a
// material without them keeps its exact interpolated normal (renormalising it again would move
// it by an ulp, which a high Ns turns into a visible difference).
#if defined(ALL_FEATURES)
uniform bool u_use_norm;
uniform bool u_use_bump;
#define USE_NORM u_use_norm
#define USE_BUMP u_use_bump
#else
#define USE_NORM true
#define USE_BUMP true
#endif

vec2 map_uv(vec4 xf) {
    return v_uv * xf.xy + xf.zw;
}

vec3 shaded_normal() {
    vec3 N = safe_normalize(v_normal);
    if (!gl_FrontFacing) N = -N;  // two-sided: the side the camera sees
#if defined(HAS_NORM)
    if (USE_NORM) {
        vec3 T = safe_normalize(v_tangent.xyz - N * dot(N, v_tangent.xyz));
        vec3 B = cross(N, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
        vec3 tn = texture(u_map_norm, map_uv(u_xf_norm)).xyz * 2.0 - 1.0;
        tn.xy *= u_bm_norm;
        vec3 n2 = safe_normalize(T * tn.x + B * tn.y + N * tn.z);
        N = dot(n2, n2) > 0.0 ? n2 : N;
    }
#endif
#if defined(HAS_BUMP)
    if (USE_BUMP) {
        float h = dot(texture(u_map_bump, map_uv(u_xf_bump)), u_ch_bump) * u_bm_bump * BUMP_SCALE;
        vec3 dpdx = dFdx(v_pos);
        vec3 dpdy = dFdy(v_pos);
        float dhdx = dFdx(h);
        float dhdy = dFdy(h);
        vec3 r1 = cross(dpdy, N);
        vec3 r2 = cross(N, dpdx);
        float det = dot(dpdx, r1);
        vec3 grad = (det < 0.0 ? -1.0 : 1.0) * (dhdx * r1 + dhdy * r2);
        vec3 nb = safe_normalize(abs(det) * N - grad);
        N = dot(nb, nb) > 0.0 ? nb : N;
    }
#endif
    return N;
}

vec3 specular_color() {
    vec3 Ks = u_Ks;
#if defined(HAS_MAP_KS)
    Ks *= texture(u_map_Ks, map_uv(u_xf_Ks)).rgb;
#endif
    return Ks;
}

vec3 lit_color(vec3 Kd) {
    vec3 color = vec3(0.0);
#if defined(HAS_EMISSIVE)
    vec3 Ke = u_Ke;
#if defined(HAS_MAP_KE)
    Ke *= texture(u_map_Ke, map_uv(u_xf_Ke)).rgb;
#endif
    color += Ke;
#endif
#if defined(HAS_AMBIENT)
    vec3 Ka = u_Ka;
#if defined(HAS_MAP_KA)
    Ka *= texture(u_map_Ka, map_uv(u_xf_Ka)).rgb;
#endif
#if defined(AMBIENT_ENV)
    color += Ka * env_irradiance(shaded_normal());
#else
    color += Ka * u_ambient;
#endif
#endif
#if defined(SHADING_GOURAUD)
    vec3 diffuse = v_diffuse;
    vec3 specular = v_specular;
#else
    vec3 N = shaded_normal();
    vec3 V = safe_normalize(u_camera - v_pos);
    float Ns = u_Ns;
#if defined(HAS_MAP_NS)
    Ns *= max(dot(texture(u_map_Ns, map_uv(u_xf_Ns)), u_ch_Ns), 0.0);
#endif
    vec3 diffuse;
    vec3 specular;
    accumulate_lights(v_pos, N, V, Ns, diffuse, specular);
#endif
    color += Kd * diffuse;
#if defined(HAS_SPECULAR)
    color += specular_color() * specular;
#endif
#if defined(HAS_REFLECTION)
    vec3 Nr = shaded_normal();
    vec3 Vr = safe_normalize(u_camera - v_pos);
    vec3 Kr = specular_color();
#if defined(REFL_FRESNEL)
    float m = clamp(1.0 - dot(Nr, Vr), 0.0, 1.0);
    Kr = Kr + (vec3(1.0) - Kr) * (m * m * m * m * m);
#endif
    color += Kr * refl_radiance(reflect(-Vr, Nr));
#endif
    return color;
}

void main() {
    vec3 Kd = u_Kd;
#if defined(HAS_MAP_KD)
    Kd *= texture(u_map_Kd, map_uv(u_xf_Kd)).rgb;
#endif
    float alpha = 1.0;
#if defined(HAS_ALPHA)
    alpha = u_opacity;
#if defined(HAS_MAP_D)
    alpha *= dot(texture(u_map_d, map_uv(u_xf_d)), u_ch_d);
#endif
    alpha = clamp(alpha, 0.0, 1.0);
#endif
#if defined(ALL_FEATURES)
    vec3 color = u_lighting == 0 ? Kd : lit_color(Kd);
#elif defined(UNLIT)
    vec3 color = Kd;
#else
    vec3 color = lit_color(Kd);
#endif
    color = max(color, vec3(0.0));
    f_color = vec4(color * alpha, alpha);
}
