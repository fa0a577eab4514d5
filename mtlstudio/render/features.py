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
=================  ==========================================================

``ALL_FEATURES`` is the program with every material and light feature
compiled in, driven by uniforms; tests check that each variant matches it.
"""

from __future__ import annotations

from mtlstudio.render.scene import DIRECTIONAL, POINT, SPOT

MATERIAL_FEATURES = ("HAS_AMBIENT", "HAS_EMISSIVE", "HAS_SPECULAR", "HAS_ATTENUATION", "HAS_MAP_KA", "HAS_MAP_KD",
                     "HAS_MAP_KS", "HAS_MAP_KE", "HAS_MAP_NS", "HAS_MAP_D", "HAS_NORM", "HAS_BUMP", "HAS_ALPHA")


def settings_features(settings) -> set[str]:
    f = {f"SHADING_{settings.shading.upper()}"}
    if settings.model == "phong":
        f.add("MODEL_PHONG")
    if settings.energy_normalized:
        f.add("ENERGY_NORM")
    if getattr(settings, "precision", "highp") == "mediump":
        f.add("PRECISION_MEDIUMP")
    return f


def scene_features(mat, lights, ambient, settings) -> frozenset[str]:
    """The features that this material under these lights needs."""
    f = settings_features(settings)
    maps = mat.maps
    if "map_Kd" in maps:
        f.add("HAS_MAP_KD")
    if mat.opacity < 1.0 or "map_d" in maps:
        f.add("HAS_ALPHA")
        if "map_d" in maps:
            f.add("HAS_MAP_D")
    if mat.lighting == 0:
        f.add("UNLIT")
        return frozenset(f | {"NUM_DIR=0", "NUM_POINT=0", "NUM_SPOT=0"})
    counts = {t: sum(1 for lt in lights if lt.type == t) for t in (DIRECTIONAL, POINT, SPOT)}
    f |= {f"NUM_DIR={counts[DIRECTIONAL]}", f"NUM_POINT={counts[POINT]}", f"NUM_SPOT={counts[SPOT]}"}
    if any(not lt.trivial_attenuation for lt in lights):
        f.add("HAS_ATTENUATION")
    if max(mat.Ka) > 0 and max(ambient) > 0:
        f.add("HAS_AMBIENT")
        if "map_Ka" in maps:
            f.add("HAS_MAP_KA")
    if max(mat.Ke) > 0:
        f.add("HAS_EMISSIVE")
        if "map_Ke" in maps:
            f.add("HAS_MAP_KE")
    if mat.lighting >= 2 and max(mat.Ks) > 0 and any(lt.specular > 0 and max(lt.color) > 0 for lt in lights):
        f.add("HAS_SPECULAR")
        if "map_Ks" in maps:
            f.add("HAS_MAP_KS")
        if "map_Ns" in maps and settings.shading != "gouraud":
            f.add("HAS_MAP_NS")
    if settings.shading != "gouraud":
        if "norm" in maps:
            f.add("HAS_NORM")
        elif "bump" in maps:
            f.add("HAS_BUMP")
    return frozenset(f)


#: the map each feature samples
FEATURE_MAPS = {"HAS_MAP_KA": "map_Ka", "HAS_MAP_KD": "map_Kd", "HAS_MAP_KS": "map_Ks", "HAS_MAP_KE": "map_Ke",
                "HAS_MAP_NS": "map_Ns", "HAS_MAP_D": "map_d", "HAS_NORM": "norm", "HAS_BUMP": "bump"}


def used_maps(features: frozenset[str]) -> list[str]:
    """The maps a program with these features reads (the textures worth loading)."""
    return [key for feat, key in FEATURE_MAPS.items() if feat in features]


def all_features(settings) -> frozenset[str]:
    """The all-features program for these settings (light counts and illum become uniforms)."""
    f = settings_features(settings) | {"ALL_FEATURES"} | set(MATERIAL_FEATURES)
    if settings.shading == "gouraud":
        f -= {"HAS_NORM", "HAS_BUMP", "HAS_MAP_NS"}
    return frozenset(f)
