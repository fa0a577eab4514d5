"""The one table of MTL statements.

Every other part of mtlstudio reads this table: the parser (which keywords
exist, their value form and aliases), the checker (usual ranges), the CLI
(``set`` validates values against the form), the docs (``docs/statements.md``
is generated from it) and, in later modules, the GUI widgets, the shader
features and the USD mapping.  A new statement is one new row.

References
----------
1. Wavefront, *MTL material format* (Lightwave-era spec, "mtl.txt"), the
   statements ``Ka Kd Ks Ke Tf illum d Ns sharpness Ni map_* decal disp bump
   refl`` and the texture options.
2. The "PBR extension" to MTL (Exocortex / tinyobjloader): ``Pr Pm Ps Pc Pcr
   aniso anisor map_Pr map_Pm map_Ps norm``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

# Value forms.  The parser has one function per form (see ``values.py``).
NAME = "name"  # newmtl: the rest of the line
COLOR = "color"  # r [g b] | spectral file [factor] | xyz x [y z]
SCALAR = "scalar"  # one number
OPACITY = "opacity"  # d [-halo] factor
INT = "int"  # one integer
FLAG = "flag"  # on | off
MAP = "map"  # [options] file

FORMS = (NAME, COLOR, SCALAR, OPACITY, INT, FLAG, MAP)

FORM_SYNTAX = {
    NAME: "name",
    COLOR: "r [g b] | spectral file [factor] | xyz x [y z]",
    SCALAR: "value",
    OPACITY: "[-halo] factor",
    INT: "integer",
    FLAG: "on | off",
    MAP: "[-options] file",
}


@dataclass(frozen=True)
class Statement:
    """One row of the statement table.

    Attributes
    ----------
    keyword : str
        The spec's spelling, used as the canonical key (``Kd``, ``map_Kd``).
    form : str
        The value form, one of ``FORMS``.
    label : str
        A short human name for the GUI and docs.
    aliases : tuple of str
        Other spellings accepted by the parser (matching is case-insensitive
        anyway; aliases are different words, such as ``map_Bump`` for ``bump``).
    default : object
        The value a renderer assumes when the statement is absent.
    ui_range : tuple of float or None
        Slider range for the GUI.
    valid : tuple of float or None
        The usual range; a value outside it gives an ``out-of-range`` warning.
    colorspace : str or None
        For maps: ``"srgb"`` for colour maps, ``"linear"`` for scalar maps.
    options : tuple of str
        For maps: the texture options the spec lists for this statement.
    group : str
        ``"colour"``, ``"scalar"``, ``"map"``, ``"pbr"``... (GUI sections).
    doc : str
        One line for the docs.
    """

    keyword: str
    form: str
    label: str
    aliases: tuple[str, ...] = ()
    default: object = None
    ui_range: tuple[float, float] | None = None
    valid: tuple[float, float] | None = None
    colorspace: str | None = None
    options: tuple[str, ...] = ()
    group: str = ""
    doc: str = ""
    usd: tuple[str, str] = ()  # (UsdPreviewSurface input or "customData", how), see usd_export.py

    @property
    def syntax(self) -> str:
        return f"{self.keyword} {FORM_SYNTAX[self.form]}"

    @property
    def spellings(self) -> tuple[str, ...]:
        return (self.keyword,) + self.aliases


# Texture options ------------------------------------------------------------
# name -> (argument form, default).  Argument forms:
#   "bool"   on | off
#   "float"  one number
#   "float2" two numbers (-mm base gain)
#   "uvw"    u [v [w]]: v and w only when the next token is a number
#   "chan"   r | g | b | m | l | z
#   "type"   sphere | cube_top | cube_bottom | cube_front | cube_back | cube_left | cube_right
@dataclass(frozen=True)
class TextureOption:
    name: str
    arg: str
    default: object
    doc: str


TEXTURE_OPTIONS: dict[str, TextureOption] = {
    o.name: o
    for o in (
        TextureOption("blendu", "bool", True, "horizontal texture blending"),
        TextureOption("blendv", "bool", True, "vertical texture blending"),
        TextureOption("bm", "float", 1.0, "bump multiplier"),
        TextureOption("boost", "float", 0.0, "sharpness boost of mip-maps"),
        TextureOption("cc", "bool", False, "colour correction"),
        TextureOption("clamp", "bool", False, "clamp texture coordinates to [0, 1]"),
        TextureOption("imfchan", "chan", None, "channel of a scalar map (r g b m l z)"),
        TextureOption("mm", "float2", (0.0, 1.0), "value range: base and gain"),
        TextureOption("o", "uvw", (0.0, 0.0, 0.0), "origin offset u [v [w]]"),
        TextureOption("s", "uvw", (1.0, 1.0, 1.0), "scale u [v [w]]"),
        TextureOption("t", "uvw", (0.0, 0.0, 0.0), "turbulence u [v [w]]"),
        TextureOption("texres", "float", None, "texture resolution"),
        TextureOption("type", "type", None, "reflection map type (refl)"),
    )
}
CHANNELS = ("r", "g", "b", "m", "l", "z")
REFL_TYPES = ("sphere", "cube_top", "cube_bottom", "cube_front", "cube_back", "cube_left", "cube_right")

_COMMON = ("blendu", "blendv", "cc", "clamp", "mm", "o", "s", "t", "texres")
_SCALAR_MAP = ("blendu", "blendv", "clamp", "imfchan", "mm", "o", "s", "t", "texres")
_BUMP = _SCALAR_MAP + ("bm",)


def _c(v):
    return (v, v, v)


# The table -------------------------------------------------------------------
STATEMENTS: tuple[Statement, ...] = (
    Statement("newmtl", NAME, "Material", group="material", doc="Starts a material; its name is the rest of the line."),
    # colours
    Statement("Ka", COLOR, "Ambient", default=_c(0.0), ui_range=(0.0, 1.0), valid=(0.0, float("inf")), group="colour",
              doc="Ambient reflectivity, multiplied by the scene's ambient light."),
    Statement("Kd", COLOR, "Diffuse", default=_c(0.8), ui_range=(0.0, 1.0), valid=(0.0, float("inf")), group="colour",
              doc="Diffuse reflectivity (Lambert)."),
    Statement("Ks", COLOR, "Specular", default=_c(0.0), ui_range=(0.0, 1.0), valid=(0.0, float("inf")), group="colour",
              doc="Specular reflectivity (Phong / Blinn-Phong highlight colour)."),
    Statement("Ke", COLOR, "Emissive", default=_c(0.0), ui_range=(0.0, 1.0), valid=(0.0, float("inf")), group="colour",
              doc="Emissive colour, added unlit."),
    Statement("Tf", COLOR, "Transmission filter", aliases=("Kt",), default=_c(1.0), ui_range=(0.0, 1.0),
              valid=(0.0, float("inf")), group="colour",
              doc="Transmission filter: the colour light keeps through the material. `Kt` is read as `Tf`."),
    # scalars
    Statement("Ns", SCALAR, "Shininess", default=0.0, ui_range=(0.0, 10000.0), valid=(0.0, float("inf")),
              group="scalar", doc="Specular exponent (0..1000 in the spec; higher values are accepted)."),
    Statement("Ni", SCALAR, "Index of refraction", default=1.0, ui_range=(1.0, 3.0), valid=(0.001, 10.0),
              group="scalar", doc="Optical density (index of refraction), 0.001..10."),
    Statement("d", OPACITY, "Dissolve", default=1.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="scalar",
              doc="Dissolve (opacity): 1 is opaque; `-halo` makes it depend on the view angle."),
    Statement("Tr", SCALAR, "Transparency", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="scalar",
              doc="Transparency, 1 - d (a common extension; see docs/mtl-semantics.md for `Tr 1`)."),
    Statement("illum", INT, "Illumination model", default=2, ui_range=(0, 10), valid=(0, 10), group="scalar",
              doc="Illumination model 0..10."),
    Statement("sharpness", SCALAR, "Reflection sharpness", default=60.0, ui_range=(0.0, 1000.0), valid=(0.0, 1000.0),
              group="scalar", doc="Sharpness of local reflections, 0..1000."),
    # maps
    Statement("map_Ka", MAP, "Ambient map", colorspace="srgb", options=_COMMON, group="map", doc="Multiplies Ka."),
    Statement("map_Kd", MAP, "Diffuse map", colorspace="srgb", options=_COMMON, group="map", doc="Multiplies Kd."),
    Statement("map_Ks", MAP, "Specular map", colorspace="srgb", options=_COMMON, group="map",
              doc="Specular colour map; multiplies Ks."),
    Statement("map_Ke", MAP, "Emissive map", colorspace="srgb", options=_COMMON, group="map", doc="Multiplies Ke."),
    Statement("map_Ns", MAP, "Shininess map", colorspace="linear", options=_SCALAR_MAP, group="map",
              doc="Scalar map; multiplies Ns."),
    Statement("map_d", MAP, "Alpha map", colorspace="linear", options=_SCALAR_MAP, group="map",
              doc="Scalar map; multiplies d."),
    Statement("map_aat", FLAG, "Texture anti-aliasing", default=False, group="map",
              doc="`on` turns on anti-aliasing of this material's textures."),
    Statement("bump", MAP, "Bump map", aliases=("map_Bump", "map_bump"), colorspace="linear", options=_BUMP,
              group="map", doc="Height (one channel) or normal map; `-bm` scales it."),
    Statement("disp", MAP, "Displacement map", aliases=("map_disp",), colorspace="linear", options=_SCALAR_MAP,
              group="map", doc="Scalar displacement map."),
    Statement("decal", MAP, "Decal map", colorspace="linear", options=_SCALAR_MAP, group="map",
              doc="Scalar map that blends the material over the surface."),
    Statement("refl", MAP, "Reflection map", aliases=("map_refl",), colorspace="srgb", options=_COMMON + ("type",),
              group="map", doc="Reflection map; `-type sphere` or the six `cube_*` faces."),
    Statement("norm", MAP, "Normal map", colorspace="linear", options=_BUMP, group="map",
              doc="Tangent-space normal map (PBR extension)."),
    # PBR extension
    Statement("Pr", SCALAR, "Roughness", default=0.5, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR roughness."),
    Statement("Pm", SCALAR, "Metallic", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR metallic."),
    Statement("Ps", SCALAR, "Sheen", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR sheen."),
    Statement("Pc", SCALAR, "Clearcoat", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR clearcoat thickness."),
    Statement("Pcr", SCALAR, "Clearcoat roughness", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR clearcoat roughness."),
    Statement("aniso", SCALAR, "Anisotropy", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0), group="pbr",
              doc="PBR anisotropy."),
    Statement("anisor", SCALAR, "Anisotropy rotation", default=0.0, ui_range=(0.0, 1.0), valid=(0.0, 1.0),
              group="pbr", doc="PBR anisotropy rotation."),
    Statement("map_Pr", MAP, "Roughness map", colorspace="linear", options=_SCALAR_MAP, group="pbr",
              doc="Scalar roughness map."),
    Statement("map_Pm", MAP, "Metallic map", colorspace="linear", options=_SCALAR_MAP, group="pbr",
              doc="Scalar metallic map."),
    Statement("map_Ps", MAP, "Sheen map", colorspace="linear", options=_SCALAR_MAP, group="pbr",
              doc="Scalar sheen map."),
)

# The USD column of the table (issue "MTL -> USD"): written here, joined to the rows below, so a
# statement's USD mapping lives with the rest of its row.
_USD: dict[str, tuple[str, str]] = {
    "Kd": ("diffuseColor", "linear colour"),
    "map_Kd": ("diffuseColor", "UsdUVTexture .rgb, sRGB, scale = Kd (1 with a warning when Kd is missing or 0 0 0)"),
    "Ks": ("specularColor", "with useSpecularWorkflow = 1 (unless Pm or Pr is given)"),
    "map_Ks": ("specularColor", "UsdUVTexture .rgb, sRGB, scale = Ks"),
    "Ns": ("roughness", "(2/(Ns+2))^(1/4) (--roughness beckmann); 1-sqrt(Ns/1000) (blender); "
                        "sqrt(2/(Ns lum(Ks)+2)) (adobe); not when Pr is given"),
    "map_Ns": ("roughness", "a roughness texture baked through the same formula (PNG next to the output), raw"),
    "Pr": ("roughness", "metallic workflow (useSpecularWorkflow = 0)"),
    "map_Pr": ("roughness", "UsdUVTexture .r, raw"),
    "Pm": ("metallic", "metallic workflow (useSpecularWorkflow = 0)"),
    "map_Pm": ("metallic", "UsdUVTexture .r, raw"),
    "d": ("opacity", "the effective opacity (d, else 1 - Tr; Tr 1 on illum 0-2 is opaque)"),
    "Tr": ("opacity", "1 - Tr when there is no d"),
    "map_d": ("opacity", "UsdUVTexture, raw, the channel -imfchan names (l or r: .r, m: .a; default .a with alpha)"),
    "Ke": ("emissiveColor", "linear colour"),
    "map_Ke": ("emissiveColor", "UsdUVTexture .rgb, sRGB, scale = Ke (or 1)"),
    "Ni": ("ior", "as is"),
    "Pc": ("clearcoat", "as is"),
    "Pcr": ("clearcoatRoughness", "as is"),
    "disp": ("displacement", "UsdUVTexture .r, raw, -mm base gain as bias and scale"),
    "norm": ("normal", "UsdUVTexture .rgb, raw, scale (2,2,2,1) x -bm on x, y, bias (-1,-1,-1,0)"),
    "bump": ("normal", "a 3-channel map: as norm; a 1-channel height map: baked into a tangent-space normal map "
                       "(PNG next to the output)"),
    "illum": ("customData", "kept (UsdPreviewSurface has no illumination model)"),
    "Ka": ("customData", "kept"), "map_Ka": ("customData", "kept"), "Tf": ("customData", "kept"),
    "sharpness": ("customData", "kept"), "decal": ("customData", "kept"), "refl": ("customData", "kept"),
    "Ps": ("customData", "kept"), "map_Ps": ("customData", "kept"), "aniso": ("customData", "kept"),
    "anisor": ("customData", "kept"), "map_aat": ("customData", "kept"),
}
STATEMENTS = tuple(replace(row, usd=_USD.get(row.keyword, ("customData", "kept") if row.form != NAME else ()))
                   for row in STATEMENTS)

#: canonical keyword -> row
BY_KEYWORD: dict[str, Statement] = {s.keyword: s for s in STATEMENTS}
#: lower-cased spelling (keyword or alias) -> row
BY_SPELLING: dict[str, Statement] = {sp.lower(): s for s in STATEMENTS for sp in s.spellings}

ILLUM_MODELS: dict[int, str] = {
    0: "Colour on, ambient off (Kd only)",
    1: "Colour on, ambient on (ambient + diffuse)",
    2: "Highlight on (ambient + diffuse + specular)",
    3: "Reflection on, ray trace on",
    4: "Transparency: glass on, reflection: ray trace on",
    5: "Reflection: Fresnel on, ray trace on",
    6: "Transparency: refraction on, reflection: Fresnel off, ray trace on",
    7: "Transparency: refraction on, reflection: Fresnel on, ray trace on",
    8: "Reflection on, ray trace off",
    9: "Transparency: glass on, reflection: ray trace off",
    10: "Casts shadows onto invisible surfaces",
}


def lookup(keyword: str) -> Statement | None:
    """Return the row for a keyword in any spelling or case, or None."""
    return BY_SPELLING.get(keyword.lower())


#: how Ns becomes a UsdPreviewSurface roughness (usd_export.roughness_from_ns); here so that the
#: command line can offer them without importing the exporter (and numpy)
ROUGHNESS_MODES = ("beckmann", "blender", "adobe")
