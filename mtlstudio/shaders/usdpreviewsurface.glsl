// UsdPreviewSurface lighting: the BRDF of one light, shared by usdsurface.frag and run over tables
// of inputs by tests/test_usd_surface.py against the float64 twins in
// mtlstudio/preview/surface64.py.  All vectors are in world space.  Needs lighting.glsl (PI,
// safe_normalize).
//
// References
//  [1] Pixar, "UsdPreviewSurface Specification" (openusd.org, v2.5): inputs diffuseColor,
//      emissiveColor, useSpecularWorkflow, specularColor, metallic, roughness, clearcoat,
//      clearcoatRoughness, opacity, opacityThreshold, ior, normal, occlusion.
//  [2] Hydra Storm, usdImaging/.../previewSurface.glslfx (evaluateLight): the reference
//      implementation these functions follow: Schlick Fresnel on E.H, GGX with alpha =
//      roughness^2, Schlick-Smith geometry with k = alpha / 2; in the specular workflow F0 =
//      specularColor, F90 = 1; in the metallic workflow the diffuse is scaled by 1 - metallic;
//      the diffuse is then scaled by 1 - F (light that the specular lobe reflects is not also
//      diffused); occlusion scales every term.
//  [3] B. Walter et al., "Microfacet models for refraction through rough surfaces", EGSR 2007 (GGX).
//  [4] C. Schlick, "An inexpensive BRDF model for physically-based rendering", 1994.
//  [5] R. Guy, M. Agopian, "Physically Based Rendering in Filament" (google.github.io/filament),
//      section 4.4.2 "Specular occlusion" / f90 from f0 (after Schüler, ShaderX7, 2009).
//
// Light units: the light's colour is the radiance a white Lambertian surface facing it reflects,
// so that diffuseColor 0.5 under a white light along the normal (specularColor 0, roughness 1)
// gives exactly 0.5, as the Blinn-Phong preview's Kd Id N.L does: every term is multiplied by pi
// (the BRDF's 1/pi cancels), the specular and clearcoat lobes too, so the two shading models can
// be compared on the same scene.
//
// Where this differs from Storm, on purpose (a float64 twin must give the same numbers, and no
// input may give NaN or Inf):
//  * roughness is clamped to [ROUGHNESS_MIN, 1] (Storm: 0.001, whose alpha^2 = 1e-12 is lost in
//    float32): a mirror-smooth surface keeps a finite, sharp highlight;
//  * D's denominator is written as sin^2(h) + alpha^2 cos^2(h) (Storm: cos^2 (alpha^2 - 1) + 1,
//    which cancels to 0 in float32 at N.H = 1 for small alpha); sin^2 is computed as
//    (1 - N.H)(1 + N.H);
//  * G / (4 N.L N.E) is evaluated as one visibility term 1 / (4 (N.L (1 - k) + k)(N.E (1 - k) + k))
//    (Storm adds 0.001 to 4 N.L N.E): finite at grazing angles, exactly Storm's otherwise;
//  * the metallic workflow's F0 is mix(R^2, diffuseColor, metallic) with R = (1 - ior) / (1 + ior),
//    F90 = 1: the specification says "when metallic is 1.0, the specular color is the diffuseColor"
//    (Storm scales a metal's F0 by R^2 as well, F0 = R^2 mix(1, diffuseColor, metallic), so that a
//    copper of ior 1.5 reflects 4 % of its colour head-on and looks nearly black);
//  * F90 = clamp(16.5 (F0.r + F0.g + F0.b), 0, 1) (Storm: 1), Filament's rule [5]: 1 for every F0 of
//    2 % or more, 0 where F0 is 0, so that specularColor 0 (an MTL's Ks 0) has no specular at all,
//    not a Fresnel rim the Blinn-Phong preview does not have (nor a white furnace's lost energy);
//  * the clearcoat lobe has F0 = 0.04 (ior 1.5) and F90 = 1, as the specification describes it
//    (Storm uses a white F0 = F90, a mirror at full strength).

#define ROUGHNESS_MIN 0.02
#define CLEARCOAT_F0 0.04
#define F90_GAIN 16.5

struct UsdSurface {
    vec3 diffuse;       // diffuseColor
    vec3 specular;      // specularColor (specular workflow)
    float metallic;
    float roughness;
    float clearcoat;
    float clearcoat_roughness;
    float ior;
    float occlusion;
    bool specular_workflow;
};

float usd_schlick(float EdotH) {
    float m = clamp(1.0 - EdotH, 0.0, 1.0);
    float m2 = m * m;
    return m2 * m2 * m;
}

// GGX normal distribution, alpha = roughness^2.
float usd_ggx(float roughness, float NdotH) {
    float r = clamp(roughness, ROUGHNESS_MIN, 1.0);
    float a2 = r * r * r * r;
    float c = clamp(NdotH, 0.0, 1.0);
    float s2 = (1.0 - c) * (1.0 + c);
    float d = s2 + a2 * c * c;
    return a2 / (PI * d * d);
}

// Schlick-Smith G (k = alpha / 2) over 4 N.L N.E, as one factor.
float usd_visibility(float roughness, float NdotL, float NdotE) {
    float r = clamp(roughness, ROUGHNESS_MIN, 1.0);
    float k = r * r * 0.5;
    float l = clamp(NdotL, 0.0, 1.0) * (1.0 - k) + k;
    float e = clamp(NdotE, 0.0, 1.0) * (1.0 - k) + k;
    return 1.0 / (4.0 * l * e);
}

// F0 and F90 of the first specular lobe.
void usd_fresnel_colors(UsdSurface s, out vec3 F0, out vec3 F90) {
    if (s.specular_workflow) {
        F0 = s.specular;
    } else {
        float R = (1.0 - s.ior) / (1.0 + s.ior);
        F0 = mix(vec3(R * R), s.diffuse, s.metallic);
    }
    F90 = vec3(clamp(F90_GAIN * (F0.r + F0.g + F0.b), 0.0, 1.0));
}

// What one light of colour 1 along L gives toward E (times pi: see "Light units"), as its
// diffuse part and its specular part (first lobe and clearcoat): Storm scales them by the light's
// diffuse and specular colours.
void usd_light_parts(vec3 N, vec3 L, vec3 E, UsdSurface s, out vec3 diffuse, out vec3 specular) {
    diffuse = vec3(0.0);
    specular = vec3(0.0);
    float NdotL = dot(N, L);
    if (NdotL <= 0.0) return;
    float NdotE = max(dot(N, E), 0.0);
    vec3 H = safe_normalize(L + E);
    float NdotH = max(dot(N, H), 0.0);
    float EdotH = max(dot(E, H), 0.0);
    float fresnel = usd_schlick(EdotH);
    vec3 F0;
    vec3 F90;
    usd_fresnel_colors(s, F0, F90);
    vec3 F = mix(F0, F90, fresnel);
    vec3 d = s.diffuse * (s.specular_workflow ? 1.0 : 1.0 - s.metallic) * (vec3(1.0) - F);
    vec3 spec = F * (usd_ggx(s.roughness, NdotH) * usd_visibility(s.roughness, NdotL, NdotE) * PI);
    if (s.clearcoat > 0.0) {
        float Fc = mix(CLEARCOAT_F0, 1.0, fresnel);
        spec += vec3(s.clearcoat * Fc * usd_ggx(s.clearcoat_roughness, NdotH)
                     * usd_visibility(s.clearcoat_roughness, NdotL, NdotE) * PI);
    }
    diffuse = s.occlusion * NdotL * d;
    specular = s.occlusion * NdotL * spec;
}

vec3 usd_light(vec3 N, vec3 L, vec3 E, UsdSurface s) {
    vec3 d;
    vec3 sp;
    usd_light_parts(N, L, E, s, d, sp);
    return d + sp;
}
