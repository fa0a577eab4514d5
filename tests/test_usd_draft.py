"""usd/draft.py: what a drafted layer commits is what authoring the same specs through the Sdf API
gives, value for value (hostile strings, extreme numbers, customData of every type)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs
from pxr import Gf, Sdf, Vt

from mtlstudio.usd import draft as dr

TYPES = Sdf.ValueTypeNames
SDF_TYPE = {dr.TOKEN: TYPES.Token, dr.STRING: TYPES.String, dr.ASSET: TYPES.Asset, dr.INT: TYPES.Int,
            dr.FLOAT: TYPES.Float, dr.FLOAT2: TYPES.Float2, dr.FLOAT3: TYPES.Float3, dr.FLOAT4: TYPES.Float4,
            dr.COLOR3F: TYPES.Color3f, dr.NORMAL3F: TYPES.Normal3f, dr.INT_ARRAY: TYPES.IntArray,
            dr.POINT3F_ARRAY: TYPES.Point3fArray, dr.NORMAL3F_ARRAY: TYPES.Normal3fArray,
            dr.TEXCOORD2F_ARRAY: TYPES.TexCoord2fArray, dr.FLOAT3_ARRAY: TYPES.Float3Array}
VT_OF = {dr.INT_ARRAY: Vt.IntArray, dr.POINT3F_ARRAY: Vt.Vec3fArray, dr.NORMAL3F_ARRAY: Vt.Vec3fArray,
         dr.FLOAT3_ARRAY: Vt.Vec3fArray, dr.TEXCOORD2F_ARRAY: Vt.Vec2fArray}
GF_OF = {dr.FLOAT2: Gf.Vec2f, dr.FLOAT3: Gf.Vec3f, dr.FLOAT4: Gf.Vec4f, dr.COLOR3F: Gf.Vec3f,
         dr.NORMAL3F: Gf.Vec3f}


def by_api(d: dr.Draft):
    """The same draft authored spec by spec through the Sdf API (what the exporter did before)."""
    layer = Sdf.Layer.CreateAnonymous(".usda")
    for key, v in d.metadata.items():
        if key == "defaultPrim":
            layer.defaultPrim = v
        else:
            layer.pseudoRoot.SetInfo(key, v)

    def prim(parent, p):
        spec = Sdf.PrimSpec(parent, p.name, Sdf.SpecifierDef, p.type_name)
        if p.api_schemas:
            spec.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=p.api_schemas))
        for key, v in p.info.items():
            if key == "customData":
                spec.customData = v
            else:
                spec.SetInfo(key, v)
        for prop in p.properties.values():
            if isinstance(prop, dr.Rel):
                rel = Sdf.RelationshipSpec(spec, prop.name, custom=False)
                for t in prop.targets:
                    rel.targetPathList.explicitItems.append(t)
                continue
            a = Sdf.AttributeSpec(spec, prop.name, SDF_TYPE[prop.type_name],
                                  Sdf.VariabilityUniform if prop.uniform else Sdf.VariabilityVarying)
            v = prop.default
            if v is not None:
                if prop.type_name in VT_OF:
                    v = VT_OF[prop.type_name].FromNumpy(v)
                elif prop.type_name in GF_OF:
                    v = GF_OF[prop.type_name](*v)
                elif prop.type_name == dr.ASSET:
                    v = Sdf.AssetPath(v)
                a.default = v
            for key, m in prop.info.items():
                a.SetInfo(key, m)
            for c in prop.connections:
                a.connectionPathList.explicitItems.append(c)
        for child in p.children:
            prim(spec, child)

    for p in d.roots:
        prim(layer, p)
    return layer


def same(d: dr.Draft) -> None:
    assert d.layer().ExportToString() == by_api(d).ExportToString()


def sample_draft(text="plain", number=0.5, asset="tex/wood.png", custom=None) -> dr.Draft:
    d = dr.Draft()
    d.metadata.update(defaultPrim="A", metersPerUnit=1.0, upAxis="Y")
    root = d.prim(None, "A", "Xform")
    root.info["kind"] = "component"
    m = d.prim(d.prim(root, "Materials", "Scope"), "m", "Material")
    m.info["displayName"] = text
    m.info["customData"] = {"mtlstudio": custom if custom is not None else {"mtl_name": text, "Ns_value": number}}
    s = d.prim(m, "PreviewSurface", "Shader")
    s.attr("info:id", dr.TOKEN, "UsdPreviewSurface", uniform=True)
    out = s.attr("outputs:surface", dr.TOKEN)
    m.attr("outputs:surface", dr.TOKEN).connections.append(out.path)
    s.attr("inputs:roughness", dr.FLOAT, number)
    s.attr("inputs:diffuseColor", dr.COLOR3F, (number, 0.25, -number))
    s.attr("inputs:scale", dr.FLOAT4, (number, 1.0, 2.0, 1.0))
    s.attr("inputs:varname", dr.STRING, text)
    t = d.prim(m, "Tex", "Shader")
    t.attr("inputs:file", dr.ASSET, asset)
    mesh = d.prim(d.prim(root, "Geom", "Scope"), "mesh", "Mesh")
    mesh.apply("MaterialBindingAPI")
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, number, 0]], np.float32)
    mesh.attr("points", dr.POINT3F_ARRAY, pts)
    mesh.attr("faceVertexCounts", dr.INT_ARRAY, np.array([3], np.int32))
    n = mesh.attr("normals", dr.NORMAL3F_ARRAY, pts)
    n.info["interpolation"] = "faceVarying"
    mesh.rel("material:binding", m.path)
    sub = d.prim(mesh, "sub", "GeomSubset")
    sub.attr("indices", dr.INT_ARRAY, np.arange(dr.INLINE_INTS + 3, dtype=np.int32))  # (set, not written)
    sub.attr("familyName", dr.TOKEN, "materialBind", uniform=True)
    return d


def test_a_material_and_a_mesh_commit_as_the_api_would_author_them():
    same(sample_draft())


@pytest.mark.parametrize("text", ['quote " and \\ backslash', "new\nline\r\ttab", "bell \x07 \x1f \x7f",
                                  "ünïcødé 漢字 🎨", "'single' ''' triple", "", "@ at @@@ signs"])
def test_strings_and_asset_paths_that_need_escaping(text):
    asset = "".join(c for c in text if c >= " " and c != "\x7f")  # (USD refuses control characters in paths)
    same(sample_draft(text=text, asset=asset or "x.png"))


@pytest.mark.parametrize("number", [0.0, -0.0, 1e-45, 3.4028234663852886e38, -3.4028234663852886e38, 0.1,
                                    1 / 3, 1e-7, 123456789.0, math.inf, -math.inf])
def test_numbers_at_the_edges(number):
    same(sample_draft(number=number))


def test_customdata_of_every_type():
    same(sample_draft(custom={"b": True, "f": False, "i": 7, "neg": -(2 ** 31), "big": 2 ** 40, "d": 0.1,
                              "s": 'a "b"\n', "l": Vt.StringArray(["x", "y\\z"]),
                              "v": Gf.Vec3f(0.1, 0.2, 0.3), "key with spaces": 1, "def": 2,
                              "nested": {"deeper": {"x": 1.5}}}))


@settings(max_examples=150, deadline=None)
@given(text=hs.text(hs.characters(blacklist_categories=("Cs",)), max_size=30),
       number=hs.floats(allow_nan=False, width=32))
def test_any_text_and_float32(text, number):
    same(sample_draft(text=text, number=number))


def test_a_value_with_no_scene_description_type_is_refused_as_the_api_refuses_it():
    with pytest.raises(TypeError):
        sample_draft(custom={"plain_list": ["p", "q"]}).layer()


def test_a_nan_is_written_as_nan():
    layer = sample_draft(number=math.nan).layer()
    v = layer.GetAttributeAtPath("/A/Materials/m/PreviewSurface.inputs:roughness").default
    assert math.isnan(v)


def test_attributes_are_a_prims_attributes_only():
    d = sample_draft()
    mesh = d.roots[0].children[1].children[0]
    assert mesh.path == "/A/Geom/mesh" and list(mesh.attributes) == ["points", "faceVertexCounts", "normals"]
