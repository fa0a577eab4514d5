// Environment light: lat-long (equirectangular) maps looked up by world direction, for the
// UsdPreviewSurface split sum (usdsurface.frag) and the MTL reflection term (preview.frag).
// Needs lighting.glsl (PI).  Maps are made by mtlstudio/preview/prefilter.py; float64 twins of
// every lookup are in prefilter.py (split_sum) and the ground truth in environment64.py.
//
// References
//  [1] B. Karis, "Real Shading in Unreal Engine 4", SIGGRAPH 2013: the split sum, specular =
//      prefiltered radiance(R, roughness) x (F0 A + F90 B), A and B from a 2-D table.
//  [2] The Khronos glTF-Sample-Viewer, source/shaders/ibl.glsl (getIBLRadianceGGX): the same
//      lookups, the mip level = roughness x (levels - 1).
//  [3] Filament documentation, 5.3 "Image based lights" (the DFG table, its sampling).
//  [4] S. Lagarde, C. de Rousiers, "Moving Frostbite to PBR", SIGGRAPH 2014, 4.9.3: a rough lobe's
//      energy comes from nearer the normal than R (the dominant direction, mix(R, N, alpha)); the
//      prefiltered map is read there (without it a rough metal glows on the side turned away from
//      a bright light).
//
// Directions (OpenEXR's latitude-longitude maps, as UsdLux's DomeLight reads them):
// d(u, v) = (sin(pi v) sin(lon), cos(pi v), sin(pi v) cos(lon)), lon = pi (1 - 2u), row 0 (v = 0) at +Y;
// the maps repeat in u and clamp in v.  Mip levels are chosen explicitly
// (textureLod), so the seam at u = 0 has no derivative jump.

vec2 latlong_uv(vec3 d) {
    float flat_ = abs(d.x) + abs(d.z);
    float u = 0.5 - (flat_ > 1e-12 ? atan(d.x, d.z) : 0.0) / (2.0 * PI);
    float v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    return vec2(u, v);
}

vec3 dominant_direction(vec3 N, vec3 R, float roughness) {
    float r = clamp(roughness, 0.0, 1.0);
    return safe_normalize(mix(R, N, r * r));
}

// radiance toward world direction d from a lat-long chain, rotated into its frame, at a level
vec3 latlong_radiance(sampler2D chain, mat3 rot, vec3 d, float lod) {
    vec3 e = rot * safe_normalize(d);
    return max(textureLod(chain, latlong_uv(e), lod).rgb, vec3(0.0));
}

#if defined(HAS_ENV) || defined(AMBIENT_ENV)
uniform sampler2D u_env_radiance;    // the scene's environment, prefiltered per roughness
uniform sampler2D u_env_irradiance;  // E / pi per normal
uniform sampler2D u_env_dfg;         // (A, B, C): rows roughness, columns N.V
uniform mat3 u_env_rot;
uniform float u_env_intensity;
uniform float u_env_lod_max;         // levels - 1

vec3 env_radiance(vec3 d, float roughness) {
    return latlong_radiance(u_env_radiance, u_env_rot, d, clamp(roughness, 0.0, 1.0) * u_env_lod_max)
        * u_env_intensity;
}

vec3 env_irradiance(vec3 N) {
    return latlong_radiance(u_env_irradiance, u_env_rot, N, 0.0) * u_env_intensity;
}

vec3 env_dfg(float NdotV, float roughness) {
    return textureLod(u_env_dfg, vec2(clamp(NdotV, 0.0, 1.0), clamp(roughness, 0.0, 1.0)), 0.0).rgb;
}
#endif

#if defined(HAS_REFLECTION)
uniform sampler2D u_refl_radiance;   // the material's refl map (as a lat-long chain) or the scene's environment
uniform mat3 u_refl_rot;
uniform float u_refl_intensity;
uniform float u_refl_lod;            // the level sharpness asks for

vec3 refl_radiance(vec3 R) {
    return latlong_radiance(u_refl_radiance, u_refl_rot, R, u_refl_lod) * u_refl_intensity;
}
#endif
