// mtlstudio UsdPreviewSurface preview: fragment stage.  The inputs of one UsdPreviewSurface, each
// a value (u_<input>) or a UsdUVTexture (TEX_<INPUT>: texel * scale + bias, through st * scale +
// translation, one channel or rgb), lit by the scene's lights with the BRDF of
// usdpreviewsurface.glsl (references and light units there):
//   C = emissiveColor + Ia diffuseColor (1 - metallic) occlusion + sum_lights att [Id diffuse + Is specular]
// With an environment (HAS_ENV) the split sum of environment.glsl adds, for each pixel,
//   occlusion [ diffuse keep (1 - mix(F0, F90, C)) E/pi(N) + radiance(R, roughness) (F0 A + F90 B)
//               + clearcoat radiance(R, clearcoatRoughness) (0.04 A' + B') ]
// Output is premultiplied: (C * alpha, alpha); alpha = opacity, or with opacityThreshold > 0,
// 1 where opacity >= threshold and nothing drawn where it is below (a cut-out).

#if defined(PRECISION_MEDIUMP)
precision mediump float;  // honoured by GLES drivers; desktop GL (and llvmpipe) computes in float32 anyway
#endif

#include "lighting.glsl"
#include "usdpreviewsurface.glsl"
#include "environment.glsl"

in vec3 v_pos;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_tangent;

uniform vec3 u_camera;
uniform vec3 u_ambient;
uniform vec3 u_diffuseColor;
uniform vec3 u_emissiveColor;
uniform vec3 u_specularColor;
uniform float u_metallic;
uniform float u_roughness;
uniform float u_clearcoat;
uniform float u_clearcoatRoughness;
uniform float u_opacity;
uniform float u_opacityThreshold;
uniform float u_ior;
uniform float u_occlusion;
uniform int u_useSpecularWorkflow;

UsdSurface g_surface;  // the surface at this fragment, for add_light

#define CUSTOM_ADD_LIGHT
void add_light(vec3 N, vec3 L, vec3 V, float Ns, float att, vec3 Id, vec3 Is,
               inout vec3 diffuse, inout vec3 specular) {
    vec3 d;
    vec3 s;
    usd_light_parts(N, L, V, g_surface, d, s);
    diffuse += att * Id * d;
    specular += att * Is * s;
}
#include "lights.glsl"

// one sampler per textured input: u_tex_<input>, with u_st_<input> (UsdTransform2d's scale and
// rotation as a 2 x 2 matrix, column by column) and u_st_offset_<input> (its translation),
// u_scale_<input> and u_bias_<input> (UsdUVTexture's), u_ch_<input> (the channel a float input reads)
// st' = rotate(st * scale) + translation (UsdTransform2d's order)
#define ST(name) (mat2(u_st_##name.xy, u_st_##name.zw) * v_uv + u_st_offset_##name)
#if defined(TEX_WRAP)
// UsdUVTexture's wrapS / wrapT beyond GL's repeat and clamp (u_wrap_<input>: 0 as the texture does,
// 2 mirror, 3 black), over a texture that clamps that axis
vec2 wrapped_st(vec2 st, vec2 mode) {
    vec2 mirrored = 1.0 - abs(mod(st, 2.0) - 1.0);
    return vec2(mode.x == 2.0 ? mirrored.x : st.x, mode.y == 2.0 ? mirrored.y : st.y);
}
float inside_st(vec2 st, vec2 mode) {
    bool out_s = mode.x == 3.0 && (st.x < 0.0 || st.x > 1.0);
    bool out_t = mode.y == 3.0 && (st.y < 0.0 || st.y > 1.0);
    return (out_s || out_t) ? 0.0 : 1.0;
}
#define TEXTURED(name) uniform sampler2D u_tex_##name; uniform vec4 u_st_##name; uniform vec2 u_st_offset_##name; \
    uniform vec4 u_scale_##name; uniform vec4 u_bias_##name; uniform vec4 u_ch_##name; uniform vec2 u_wrap_##name;
#define TEXEL(name) (texture(u_tex_##name, wrapped_st(ST(name), u_wrap_##name)) * \
    inside_st(ST(name), u_wrap_##name) * u_scale_##name + u_bias_##name)
#else
#define TEXTURED(name) uniform sampler2D u_tex_##name; uniform vec4 u_st_##name; uniform vec2 u_st_offset_##name; \
    uniform vec4 u_scale_##name; uniform vec4 u_bias_##name; uniform vec4 u_ch_##name;
#define TEXEL(name) (texture(u_tex_##name, ST(name)) * u_scale_##name + u_bias_##name)
#endif
#define FLOAT_INPUT(name) dot(TEXEL(name), u_ch_##name)

#if defined(TEX_DIFFUSECOLOR)
TEXTURED(diffuseColor)
#endif
#if defined(TEX_EMISSIVECOLOR)
TEXTURED(emissiveColor)
#endif
#if defined(TEX_SPECULARCOLOR)
TEXTURED(specularColor)
#endif
#if defined(TEX_METALLIC)
TEXTURED(metallic)
#endif
#if defined(TEX_ROUGHNESS)
TEXTURED(roughness)
#endif
#if defined(TEX_CLEARCOAT)
TEXTURED(clearcoat)
#endif
#if defined(TEX_CLEARCOATROUGHNESS)
TEXTURED(clearcoatRoughness)
#endif
#if defined(TEX_OPACITY)
TEXTURED(opacity)
#endif
#if defined(TEX_OCCLUSION)
TEXTURED(occlusion)
#endif
#if defined(TEX_NORMAL)
TEXTURED(normal)
#endif

out vec4 f_color;

#if defined(HAS_ENV)
vec3 usd_environment(vec3 N, vec3 V, UsdSurface s) {
    float NdotV = clamp(dot(N, V), 0.0, 1.0);
    vec3 F0;
    vec3 F90;
    usd_fresnel_colors(s, F0, F90);
    vec3 dfg = env_dfg(NdotV, s.roughness);
    vec3 R = reflect(-V, N);
    vec3 spec = env_radiance(dominant_direction(N, R, s.roughness), s.roughness) * (F0 * dfg.x + F90 * dfg.y);
    vec3 keep = s.diffuse * (s.specular_workflow ? 1.0 : 1.0 - s.metallic);
    vec3 diff = keep * (vec3(1.0) - mix(F0, F90, dfg.z)) * env_irradiance(N);
    if (s.clearcoat > 0.0) {
        vec3 c = env_dfg(NdotV, s.clearcoat_roughness);
        spec += s.clearcoat * env_radiance(dominant_direction(N, R, s.clearcoat_roughness), s.clearcoat_roughness)
            * (CLEARCOAT_F0 * c.x + c.y);
    }
    return s.occlusion * (diff + spec);
}
#endif

// In the program that reads every input through a texture (ALL_INPUTS, which tests compare the
// variants with) the normal texture is switched by a uniform: a material without one keeps its
// exact interpolated normal (renormalising it would move it by an ulp, which a sharp highlight
// turns into a visible difference).
#if defined(ALL_INPUTS)
uniform bool u_use_normal;
#define USE_NORMAL u_use_normal
#else
#define USE_NORMAL true
#endif

vec3 shaded_normal() {
    vec3 N = safe_normalize(v_normal);
    if (!gl_FrontFacing) N = -N;
#if defined(TEX_NORMAL)
    if (!USE_NORMAL) return N;
    vec3 T = safe_normalize(v_tangent.xyz - N * dot(N, v_tangent.xyz));
    vec3 B = cross(N, T) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    vec3 tn = TEXEL(normal).xyz;  // (the tangent-space normal, after the texture's scale and bias)
    vec3 n2 = safe_normalize(T * tn.x + B * tn.y + N * tn.z);
    N = dot(n2, n2) > 0.0 ? n2 : N;
#endif
    return N;
}

void main() {
    vec3 diffuse = u_diffuseColor;
#if defined(TEX_DIFFUSECOLOR)
    diffuse = TEXEL(diffuseColor).rgb;
#endif
    float alpha = 1.0;
#if defined(HAS_ALPHA)
    alpha = u_opacity;
#if defined(TEX_OPACITY)
    alpha = FLOAT_INPUT(opacity);
#endif
#if defined(HAS_THRESHOLD)
    if (alpha < u_opacityThreshold) discard;
    alpha = 1.0;
#endif
    alpha = clamp(alpha, 0.0, 1.0);
#endif
    g_surface.diffuse = diffuse;
    g_surface.specular = u_specularColor;
#if defined(TEX_SPECULARCOLOR)
    g_surface.specular = TEXEL(specularColor).rgb;
#endif
    g_surface.metallic = u_metallic;
#if defined(TEX_METALLIC)
    g_surface.metallic = FLOAT_INPUT(metallic);
#endif
    g_surface.metallic = clamp(g_surface.metallic, 0.0, 1.0);
    g_surface.roughness = u_roughness;
#if defined(TEX_ROUGHNESS)
    g_surface.roughness = FLOAT_INPUT(roughness);
#endif
    g_surface.clearcoat = u_clearcoat;
#if defined(TEX_CLEARCOAT)
    g_surface.clearcoat = FLOAT_INPUT(clearcoat);
#endif
    g_surface.clearcoat_roughness = u_clearcoatRoughness;
#if defined(TEX_CLEARCOATROUGHNESS)
    g_surface.clearcoat_roughness = FLOAT_INPUT(clearcoatRoughness);
#endif
    g_surface.ior = u_ior;
    g_surface.occlusion = u_occlusion;
#if defined(TEX_OCCLUSION)
    g_surface.occlusion = FLOAT_INPUT(occlusion);
#endif
    g_surface.occlusion = clamp(g_surface.occlusion, 0.0, 1.0);
    g_surface.specular_workflow = u_useSpecularWorkflow == 1;
    vec3 emissive = u_emissiveColor;
#if defined(TEX_EMISSIVECOLOR)
    emissive = TEXEL(emissiveColor).rgb;
#endif
    vec3 N = shaded_normal();
    vec3 V = safe_normalize(u_camera - v_pos);
    vec3 d;
    vec3 s;
    accumulate_lights(v_pos, N, V, 0.0, d, s);
    float keep = g_surface.specular_workflow ? 1.0 : 1.0 - g_surface.metallic;
    vec3 color = emissive + u_ambient * diffuse * keep * g_surface.occlusion + d + s;
#if defined(HAS_ENV)
    color += usd_environment(N, V, g_surface);
#endif
    color = max(color, vec3(0.0));
    f_color = vec4(color * alpha, alpha);
}
