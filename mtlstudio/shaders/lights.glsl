// Light uniforms and the sum over lights.  NUM_DIR, NUM_POINT and NUM_SPOT are compile-time
// counts in a feature variant, and uniforms in the all-features program (ALL_FEATURES).

// MAX_LIGHTS (lights of each type) is defined by programs.py from scene.MAX_LIGHTS_PER_TYPE

#if defined(ALL_FEATURES)
uniform int u_num_dir;
uniform int u_num_point;
uniform int u_num_spot;
#define USE_DIR
#define USE_POINT
#define USE_SPOT
#define DIR_COUNT u_num_dir
#define POINT_COUNT u_num_point
#define SPOT_COUNT u_num_spot
#else
#if NUM_DIR > 0
#define USE_DIR
#define DIR_COUNT NUM_DIR
#endif
#if NUM_POINT > 0
#define USE_POINT
#define POINT_COUNT NUM_POINT
#endif
#if NUM_SPOT > 0
#define USE_SPOT
#define SPOT_COUNT NUM_SPOT
#endif
#endif

#ifdef USE_DIR
uniform vec3 u_dir_L[MAX_LIGHTS];   // normalised direction toward the light
uniform vec3 u_dir_Id[MAX_LIGHTS];
uniform vec3 u_dir_Is[MAX_LIGHTS];
#endif
#ifdef USE_POINT
uniform vec3 u_point_P[MAX_LIGHTS];
uniform vec3 u_point_Id[MAX_LIGHTS];
uniform vec3 u_point_Is[MAX_LIGHTS];
uniform vec3 u_point_att[MAX_LIGHTS];
#endif
#ifdef USE_SPOT
uniform vec3 u_spot_P[MAX_LIGHTS];
uniform vec3 u_spot_D[MAX_LIGHTS];  // normalised direction the spot shines
uniform vec3 u_spot_Id[MAX_LIGHTS];
uniform vec3 u_spot_Is[MAX_LIGHTS];
uniform vec3 u_spot_att[MAX_LIGHTS];
uniform vec2 u_spot_cos[MAX_LIGHTS]; // cos(inner), cos(outer)
#endif

#if defined(ALL_FEATURES)
uniform int u_lighting;  // 0: unlit (illum 0), 1: no specular (illum 1), 2: full
#endif
#if defined(HAS_SPECULAR) && defined(ALL_FEATURES)
#define SPECULAR_ON (u_lighting >= 2)
#elif defined(HAS_SPECULAR)
#define SPECULAR_ON true
#endif

// One light's share: att * Id * max(N.L, 0) into diffuse, att * Is * spec into specular.
// (A shader with a BRDF of its own defines CUSTOM_ADD_LIGHT and its add_light before including this.)
#if !defined(CUSTOM_ADD_LIGHT)
void add_light(vec3 N, vec3 L, vec3 V, float Ns, float att, vec3 Id, vec3 Is,
               inout vec3 diffuse, inout vec3 specular) {
    diffuse += att * Id * lambert(N, L);
#if defined(HAS_SPECULAR)
    if (SPECULAR_ON) specular += att * Is * specular_term(N, L, V, Ns);
#endif
}
#endif

// 1 / (kc + kl d + kq d^2), or exactly 1 when no light in the scene attenuates.
float light_attenuation(vec3 k, float d) {
#if defined(HAS_ATTENUATION)
    return attenuation(k, d);
#else
    return 1.0;
#endif
}

// Sum of att * Id * max(N.L, 0) and att * Is * spec over all lights.
void accumulate_lights(vec3 P, vec3 N, vec3 V, float Ns, out vec3 diffuse, out vec3 specular) {
    diffuse = vec3(0.0);
    specular = vec3(0.0);
#ifdef USE_DIR
    for (int i = 0; i < DIR_COUNT; ++i) {
        add_light(N, u_dir_L[i], V, Ns, 1.0, u_dir_Id[i], u_dir_Is[i], diffuse, specular);
    }
#endif
#ifdef USE_POINT
    for (int i = 0; i < POINT_COUNT; ++i) {
        vec3 to_light = u_point_P[i] - P;
        float att = light_attenuation(u_point_att[i], length(to_light));
        add_light(N, safe_normalize(to_light), V, Ns, att, u_point_Id[i], u_point_Is[i], diffuse, specular);
    }
#endif
#ifdef USE_SPOT
    for (int i = 0; i < SPOT_COUNT; ++i) {
        vec3 to_light = u_spot_P[i] - P;
        vec3 L = safe_normalize(to_light);
        float att = light_attenuation(u_spot_att[i], length(to_light)) * spot_factor(L, u_spot_D[i], u_spot_cos[i]);
        add_light(N, L, V, Ns, att, u_spot_Id[i], u_spot_Is[i], diffuse, specular);
    }
#endif
}
