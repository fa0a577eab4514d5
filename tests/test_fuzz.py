"""Fuzzing with a fixed seed and budget (hypothesis, derandomized): the MTL parser, both OBJ readers
and USD -> MTL on hostile input never crash, never hang, and never write more than they were given."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as hs

from mtlstudio.geometry.obj import ObjError, parse_obj
from mtlstudio.geometry.obj_careful import parse_careful
from mtlstudio.mtl.check import check_document
from mtlstudio.mtl.document import parse
from mtlstudio.mtl.dump import document_to_json, to_text

def fuzz(examples: int):
    """A fixed seed (derandomize) and a fixed budget: every run tries the same inputs."""
    return settings(derandomize=True, deadline=None, max_examples=examples, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

_MTL_WORDS = hs.sampled_from(["newmtl", "Kd", "Ks", "Ns", "d", "Tr", "illum", "map_Kd", "bump", "-s", "-o", "-bm",
                              "-clamp", "on", "1", "0.5", "-1", "1e400", "nan", "1" * 60, "#", "\\", "x.png", "é",
                              "\udcff", "spectral", "xyz", "-imfchan", "m", "Pr", "norm", "\t"])
_MTL_LINES = hs.lists(hs.lists(_MTL_WORDS, max_size=7).map(" ".join), max_size=25)
_EOLS = hs.sampled_from(["\n", "\r\n", "\r"])


@fuzz(400)
@given(_MTL_LINES, _EOLS, hs.binary(max_size=40))
def test_the_mtl_parser_and_checker_never_fail(lines, eol, tail):
    data = eol.join(lines).encode("utf-8", "surrogateescape") + tail
    doc = parse(data)
    assert doc.write() == data
    check_document(doc)
    json.loads(to_text(document_to_json(doc, [])))


_OBJ_WORDS = hs.sampled_from(["v", "vt", "vn", "f", "usemtl", "mtllib", "o", "g", "s", "1", "-1", "2/1", "3//1",
                              "1/1/1", "0", "0.5", "1e308", "-1e308", "nan", "x", "#", "\\", "1_0", "\u0663",
                              "\u2028", "\x00"])
_OBJ_LINES = hs.lists(hs.lists(_OBJ_WORDS, max_size=6).map(" ".join), max_size=30)


@fuzz(400)
@given(_OBJ_LINES, _EOLS)
def test_the_obj_readers_give_a_model_or_an_obj_error(lines, eol):
    data = ("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + eol.join(lines)).encode("utf-8", "surrogateescape")
    for reader in (parse_obj, parse_careful):
        try:
            model = reader(data)
        except ObjError as e:
            assert e.line >= 1 and e.message
            continue
        for part in model.parts:
            assert len(part.positions) % 3 == 0 and len(part.position_index) == len(part.positions)


_TEXT = hs.text(alphabet=hs.sampled_from(list("ab #\\\n\r\t.0129-") + ["é"]), max_size=14)


@pytest.fixture(scope="module")
def usd_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz-usd")


@fuzz(60)
@given(name=_TEXT, kept=hs.dictionaries(hs.sampled_from(["Ka", "illum", "map_Ka", "map_Ks_missing", "refl", "Tf",
                                                          "sharpness", "map_aat"]), _TEXT, max_size=4),
       unknown=hs.lists(_TEXT, max_size=3), roughness=hs.floats(0, 1), opacity=hs.floats(0, 1))
def test_usd_to_mtl_writes_only_whole_statements(usd_dir, name, kept, unknown, roughness, opacity):
    from mtlstudio.usd.importer import usd_to_mtl

    def usd_string(s: str) -> str:
        return json.dumps(s)  # (a JSON string literal is a valid usda string literal for these characters)

    entries = "".join(f"            string {k} = {usd_string(v)}\n" for k, v in kept.items())
    arr = ", ".join(usd_string(u) for u in unknown)
    text = ('#usda 1.0\ndef Material "M" (\n    customData = {\n        dictionary mtlstudio = {\n'
            f"            string mtl_name = {usd_string(name)}\n{entries}"
            f"            string[] unknown = [{arr}]\n        }}\n    }}\n)\n{{\n"
            '    token outputs:surface.connect = </M/S.outputs:surface>\n'
            '    def Shader "S"\n    {\n        uniform token info:id = "UsdPreviewSurface"\n'
            f"        float inputs:roughness = {roughness}\n        float inputs:opacity = {opacity}\n"
            "        token outputs:surface\n    }\n}\n")
    src = usd_dir / "in.usda"
    src.write_text(text, encoding="utf-8")
    out = usd_dir / "out.mtl"
    usd_to_mtl(str(src), str(out))
    doc = parse(out.read_bytes())
    assert len(doc.materials) <= 1
    for m in doc.materials:
        assert [ln.key for ln in m.lines].count("Kd") == 0  # nothing added that was not there
        assert m.get("d") is not None and abs(m.get("d").factor - opacity) < 1e-6
