"""Simulate only the effects a scene calls for: the feature set of a (material, lights, settings).

A feature is a GLSL define, ``NAME`` or ``NAME=VALUE``.  The set is a
``frozenset``, the key of the program cache: two scenes with the same
features share one compiled program, and a value change (a slider) that
keeps the features compiles nothing.

=================  ==========================================================
``SHADING_*``      FLAT, GOURAUD or PHONG
``MODEL_PHONG``    Phong's R.V specular instead of Blinn-Phong's N.H
``ENERGY_NORM``    the (Ns + 8) / (8 pi) factor
``UNLIT``          illum 0: Kd only
``NUM_DIR=n``      directional / point / spot light counts (compile-time loop bounds)
``NUM_POINT=n``
``NUM_SPOT=n``
``HAS_ATTENUATION``  some point or spot light has kc, kl, kq other than 1, 0, 0
``HAS_AMBIENT``    Ka and the ambient light are both non-zero
``HAS_EMISSIVE``   Ke (or map_Ke) is non-zero
``HAS_SPECULAR``   illum >= 2, Ks (or map_Ks) non-zero and some light has Is > 0
``HAS_MAP_*``      KA KD KS KE NS D: the map is present (and its term is on)
``HAS_NORM``       a tangent-space normal map (not in Gouraud mode)
``HAS_BUMP``       a height map (not in Gouraud mode; ``norm`` wins over ``bump``)
``HAS_ALPHA``      opacity < 1 or map_d
``HAS_REFLECTION`` illum 3-9 with Ks, and something to reflect: the material's ``refl``
                   maps or the scene's environment (``Ks x Ir``)
``REFL_FRESNEL``   illum 5 and 7: the reflection with Schlick's Fresnel on Ks
``AMBIENT_ENV``    ``--ambient env``: Ia is the environment's irradiance
``HAS_ENV``        (UsdPreviewSurface) the scene has an environment: the split sum
=================  ==========================================================

The environment is a feature of the scene: a material with no reflection term under Blinn-Phong
compiles to exactly the program it has without an environment.

``ALL_FEATURES`` is the program with every material and light feature
compiled in, driven by uniforms; tests check that each variant matches it.
"""

from __future__ import annotations

from mtlstudio.mtl import statements as st
from mtlstudio.preview.scene import DIRECTIONAL, POINT, SPOT



@st.per_table
def preview_map_rows(rows) -> tuple:
    """The map rows of the statement table the preview samples, in table order."""
    return tuple(r for r in rows if r.preview is not None and r.preview.feature)


@st.per_table
def feature_maps(rows) -> dict:
    """The map each feature samples."""
    return {r.preview.feature: r.keyword for r in preview_map_rows()}


@st.per_table
def material_features(rows) -> tuple:
    """The terms a material may switch on, then every map feature, then alpha (the all-features
    program has them all)."""
    return ("HAS_AMBIENT", "HAS_EMISSIVE", "HAS_SPECULAR", "HAS_ATTENUATION", *feature_maps(), "HAS_ALPHA")


def settings_features(settings) -> set[str]:
    f = {f"SHADING_{settings.shading.upper()}"}
    if settings.model == "phong":
        f.add("MODEL_PHONG")
    if settings.energy_normalized:
        f.add("ENERGY_NORM")
    if getattr(settings, "precision", "highp") == "mediump":
        f.add("PRECISION_MEDIUMP")
    return f


def _terms(mat, lights, ambient) -> set[str]:
    """The lighting terms this material under these lights has (before its maps)."""
    f = set()
    if mat.opacity < 1.0 or "map_d" in mat.maps:
        f.add("HAS_ALPHA")
    if mat.lighting == 0:
        return f
    if any(not lt.trivial_attenuation for lt in lights):
        f.add("HAS_ATTENUATION")
    if max(mat.Ka) > 0 and max(ambient) > 0:
        f.add("HAS_AMBIENT")
    if max(mat.Ke) > 0:
        f.add("HAS_EMISSIVE")
    if mat.lighting >= 2 and max(mat.Ks) > 0 and any(lt.specular > 0 and max(lt.color) > 0 for lt in lights):
        f.add("HAS_SPECULAR")
    return f


def _environment_terms(mat, environment, ambient_env: bool) -> set[str]:
    """The terms the environment (or the material's refl maps) adds to a lit material."""
    f = set()
    if mat.reflection and max(mat.Ks) > 0 and (mat.refl or environment is not None):
        f.add("HAS_REFLECTION")
        if mat.reflection == 2:
            f.add("REFL_FRESNEL")
    if ambient_env and environment is not None and max(mat.Ka) > 0:
        f |= {"HAS_AMBIENT", "AMBIENT_ENV"}
    return f


def scene_features(mat, lights, ambient, settings, *, environment=None, ambient_env=False) -> frozenset[str]:
    """The features that this material under these lights (and this environment) needs: its
    terms, and each map of the statement table's preview column whose term is on
    (``Preview.needs``; the reflection needs ``Ks`` as the highlight does), unless it works per
    pixel in Gouraud mode or unlit, or yields to another map the material has."""
    f = settings_features(settings) | _terms(mat, lights, ambient)
    unlit = mat.lighting == 0
    if unlit:
        f |= {"UNLIT", "NUM_DIR=0", "NUM_POINT=0", "NUM_SPOT=0"}
    else:
        counts = {t: sum(1 for lt in lights if lt.type == t) for t in (DIRECTIONAL, POINT, SPOT)}
        f |= {f"NUM_DIR={counts[DIRECTIONAL]}", f"NUM_POINT={counts[POINT]}", f"NUM_SPOT={counts[SPOT]}"}
        f |= _environment_terms(mat, environment, ambient_env)
    for row in preview_map_rows():
        p = row.preview
        needed = p.needs and p.needs not in f and not (p.needs == "HAS_SPECULAR" and "HAS_REFLECTION" in f)
        if row.keyword not in mat.maps or needed or (p.yields_to in mat.maps):
            continue
        if p.per_pixel and (unlit or settings.shading == "gouraud"):
            continue
        f.add(p.feature)
    return frozenset(f)


def used_maps(features: frozenset[str]) -> list[str]:
    """The maps a program with these features reads (the textures worth loading)."""
    return [key for feat, key in feature_maps().items() if feat in features]


def all_features(settings) -> frozenset[str]:
    """The all-features program for these settings (light counts and illum become uniforms)."""
    f = settings_features(settings) | {"ALL_FEATURES"} | set(material_features())
    if settings.shading == "gouraud":
        f -= {r.preview.feature for r in preview_map_rows() if r.preview.per_pixel}
    return frozenset(f)
