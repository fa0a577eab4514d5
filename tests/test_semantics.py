"""What materials mean: Kd 0.5, effective opacity, Tr 1, duplicates, statements before newmtl."""

from __future__ import annotations

import pytest

from helpers import corpus_file
from mtlstudio import parse
from mtlstudio.mtl.check import check_document, check_file
from mtlstudio.mtl.dump import material_to_json


def mat(text: str):
    doc = parse(("newmtl m\n" + text).encode())
    return doc, doc.material("m")


def test_single_number_colour_is_grey():
    _, m = mat("Kd 0.5\n")
    assert m["Kd"].rgb == (0.5, 0.5, 0.5)


@pytest.mark.parametrize("text, opacity, codes", [
    ("", 1.0, []),
    ("d 0.25\n", 0.25, []),
    ("Tr 0.25\n", 0.75, []),
    ("d 0.25\nTr 0.9\n", 0.25, ["d-and-tr"]),
    ("Tr 1\n", 1.0, ["tr-opaque"]),
    ("Tr 1\nillum 0\n", 1.0, ["tr-opaque"]),
    ("Tr 1\nillum 2\n", 1.0, ["tr-opaque"]),
    ("Tr 1\nillum 4\n", 0.0, ["invisible"]),
    ("d 0\n", 1.0, ["d-opaque"]),  # (no illum: an opaque model, as for Tr 1)
    ("d 0\nillum 2\n", 1.0, ["d-opaque"]),
    ("d 0\nillum 4\n", 0.0, ["invisible"]),
    ("d 0\nillum 9\n", 0.0, ["invisible"]),
    ("d 0.2\nillum 2\n", 0.2, []),
    ("Tr 0\n", 1.0, []),
])
def test_effective_opacity(text, opacity, codes):
    doc, m = mat(text)
    assert m.opacity == opacity
    assert [d.code for d in check_document(doc)] == codes
    if "d" in text or "Tr" in text:
        assert material_to_json(m)["d"] == opacity


def test_tr_one_corpus_files_are_opaque():
    for rel in ("trimesh/fuze/fuze.obj.mtl", "trimesh/capsule/capsule.mtl"):
        doc, diags = check_file(corpus_file(rel))
        assert all(m.opacity == 1.0 for m in doc.materials)
        assert "tr-opaque" in [d.code for d in diags]


def test_duplicate_newmtl_first_wins_and_both_kept():
    src = b"newmtl a\nKd 1 0 0\nnewmtl a\nKd 0 1 0\n"
    doc = parse(src)
    assert doc.material("a")["Kd"].rgb == (1.0, 0.0, 0.0)
    assert len(doc.materials) == 2 and doc.write() == src
    d = [d for d in check_document(doc) if d.code == "duplicate-material"][0]
    assert "line 1" in d.message and d.line == 3


def test_statements_before_newmtl_are_ignored():
    doc = parse(b"Kd 1 0 0\nnewmtl a\n")
    assert doc.material("a").get("Kd") is None
    assert [d.severity for d in check_document(doc)] == ["warning"]


def test_names_are_the_rest_of_the_line_trimmed():
    doc = parse(b"newmtl\t my material  name \t\r\nnewmtl a#b\n")
    assert doc.names() == ["my material  name", "a#b"]


def test_latin1_name_bytes_are_exact():
    doc = parse(corpus_file_bytes("assimp/regr01/regr01.mtl"))
    names = [m.name.encode("utf-8", "surrogateescape") for m in doc.materials]
    assert b"Terraind\xe6k" in names


def corpus_file_bytes(rel):
    with open(corpus_file(rel), "rb") as f:
        return f.read()


def test_kd_half_from_tinyobj_complaint():
    doc = parse(b"newmtl a\nKd 0.5\nmap_Kd -o 0.1 diffuse.jpg\n")
    m = doc.material("a")
    assert m["Kd"].rgb == (0.5, 0.5, 0.5)
    assert m["map_Kd"].path == "diffuse.jpg" and m["map_Kd"].options["o"] == (0.1, 0.0, 0.0)


def test_tab_after_keyword():
    doc = parse(b"newmtl\ta\nKd\t1\t0\t0\nmap_Kd\tt.png\n")
    m = doc.material("a")
    assert m["Kd"].rgb == (1.0, 0.0, 0.0) and m["map_Kd"].path == "t.png"


def test_d_and_tr_that_agree_say_nothing_and_disagreeing_ones_warn():
    from mtlstudio import parse
    from mtlstudio.mtl.check import check_document

    agree = parse(b"newmtl a\nd 0.25\nTr 0.75\n")
    assert [d.code for d in check_document(agree)] == []
    disagree = parse(b"newmtl a\nd 0.25\nTr 0.2\n")
    assert [d.code for d in check_document(disagree)] == ["d-and-tr"]
