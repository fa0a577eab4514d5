"""Edits change only the lines they must, in the file's own style."""

from __future__ import annotations

import difflib

import pytest

from mtlstudio import Color, EditError, TextureMap, parse

SRC = (b"# library\r\n"
       b"newmtl a\r\n"
       b"\tKd  1.000 1.000 1.000   # white\r\n"
       b"\tNs 10\r\n"
       b"\r\n"
       b"# about b\r\n"
       b"newmtl b\r\n"
       b"Kd 0 0 0\r\n"
       b"\r\n")


def changed_lines(before: bytes, after: bytes):
    sm = difflib.SequenceMatcher(a=before.splitlines(True), b=after.splitlines(True))
    return [op for op in sm.get_opcodes() if op[0] != "equal"]


def test_edit_value_keeps_layout_comment_and_eol():
    doc = parse(SRC)
    doc.material("a").set("Kd", (0.5, 0.25, 1))
    out = doc.write()
    assert out == SRC.replace(b"1.000 1.000 1.000", b"0.5 0.25 1")
    assert len(changed_lines(SRC, out)) == 1


def test_edit_keeps_keyword_spelling():
    doc = parse(b"newmtl a\nMAP_BUMP -bm 2 h.png\nns 4\n")
    m = doc.material("a")
    m.set("Ns", 64)
    m.set_text("bump", "-bm 0.5 h.png")
    assert doc.write() == b"newmtl a\nMAP_BUMP -bm 0.5 h.png\nns 64\n"


def test_add_statement_after_last_statement_before_blank_lines():
    doc = parse(SRC)
    doc.material("a").set("Ks", 0.5)
    doc.material("a").set_text("map_Kd", "-s 2 2 wood grain.png")
    out = doc.write()
    assert out == SRC.replace(b"\tNs 10\r\n", b"\tNs 10\r\n\tKs 0.5 0.5 0.5\r\n\tmap_Kd -s 2 2 wood grain.png\r\n")


@pytest.mark.parametrize("eol", [b"\n", b"\r\n", b"\r"])
def test_new_lines_use_the_file_line_ending(eol):
    src = b"newmtl a" + eol + b"Kd 1 1 1" + eol
    doc = parse(src)
    doc.material("a").set("Ns", 5)
    assert doc.write() == src + b"Ns 5" + eol


def test_no_final_newline_is_kept():
    doc = parse(b"newmtl x\nKd 1 1 1")
    doc.material("x").set("Ns", 5)
    assert doc.write() == b"newmtl x\nKd 1 1 1\nNs 5"
    doc.material("x").remove("Ns")
    assert doc.write() == b"newmtl x\nKd 1 1 1"


def test_remove_deletes_the_line_only():
    doc = parse(SRC)
    assert doc.material("a").remove("Ns") is True
    assert doc.write() == SRC.replace(b"\tNs 10\r\n", b"")
    assert doc.material("a").remove("Ns") is False


def test_remove_a_continued_statement():
    src = b"newmtl a\nKd 1 \\\n 1 1\nNs 2\n"
    doc = parse(src)
    doc.material("a").remove("Kd")
    assert doc.write() == b"newmtl a\nNs 2\n"


def test_edit_a_continued_statement_joins_it():
    doc = parse(b"newmtl a\nKd 1 \\\n 1 1\nNs 2\n")
    doc.material("a").set("Kd", 0.5)
    assert doc.write() == b"newmtl a\nKd 0.5 0.5 0.5\nNs 2\n"
    assert doc.material("a").get("Ns") == 2 and doc.lines[-1].lineno == 3


def test_values_written_in_shortest_form():
    doc = parse(b"newmtl a\nNs 1\n")
    doc.material("a").set("Ns", 64.0)
    doc.material("a").set("Kd", Color((0.1, 0.2, 0.30000000000000004)))
    assert doc.write() == b"newmtl a\nNs 64\nKd 0.1 0.2 0.30000000000000004\n"


def test_set_map_from_a_texture_map():
    doc = parse(b"newmtl a\n")
    doc.material("a").set("map_Kd", TextureMap("t.png", {"s": (2.0, 2.0, 1.0), "clamp": True}))
    assert doc.write() == b"newmtl a\nmap_Kd -s 2 2 -clamp on t.png\n"
    assert doc.material("a")["map_Kd"].options == {"s": (2.0, 2.0, 1.0), "clamp": True}


@pytest.mark.parametrize("key, text", [("Kd", "1 1"), ("Kd", "x"), ("Ns", ""), ("Ns", "nan"), ("map_Kd", ""),
                                       ("map_Kd", "-s"), ("illum", "2.5"), ("Kq", "1")])
def test_bad_edits_are_refused_and_change_nothing(key, text):
    doc = parse(SRC)
    with pytest.raises(EditError):
        doc.material("a").set_text(key, text)
    assert doc.write() == SRC


def test_set_refuses_non_finite_python_values():
    doc = parse(SRC)
    with pytest.raises(EditError):
        doc.material("a").set("Ns", float("nan"))
    assert doc.write() == SRC


def test_views_stay_valid_across_edits():
    doc = parse(SRC)
    a = doc.material("a")
    a.set("Ks", 0.5)
    a.set("Ke", 0.1)
    doc.add_material("c")
    a.set("Ni", 1.5)
    assert a.keys() == ["Kd", "Ns", "Ks", "Ke", "Ni"]


def test_rename():
    doc = parse(b"newmtl  old name \t# comment\nKd 1\n")
    doc.material("old name").rename("new name")
    assert doc.write() == b"newmtl  new name \t# comment\nKd 1\n"
    assert doc.names() == ["new name"]


def test_add_material():
    doc = parse(SRC)
    m = doc.add_material("c")
    m.set("Kd", 0.5)
    assert doc.write() == SRC + b"newmtl c\r\nKd 0.5 0.5 0.5\r\n"
    doc2 = parse(b"newmtl a\nKd 1")
    doc2.add_material("b")
    assert doc2.write() == b"newmtl a\nKd 1\n\nnewmtl b"


def test_duplicate_material():
    doc = parse(SRC)
    doc.duplicate_material(doc.material("a"), "a2")
    assert doc.write() == SRC.replace(b"# about b", b"newmtl a2\r\n\tKd  1.000 1.000 1.000   # white\r\n"
                                                   b"\tNs 10\r\n\r\n# about b")
    assert doc.names() == ["a", "a2", "b"]


def test_delete_material_takes_its_glued_comment():
    doc = parse(SRC)
    doc.remove_material(doc.material("b"))
    assert doc.write() == b"# library\r\nnewmtl a\r\n\tKd  1.000 1.000 1.000   # white\r\n\tNs 10\r\n"
    doc = parse(SRC)
    doc.remove_material(doc.material("a"))  # the file header comment stays
    assert doc.write() == b"# library\r\n# about b\r\nnewmtl b\r\nKd 0 0 0\r\n\r\n"


def test_add_then_delete_is_the_identity():
    for src in (b"newmtl x\nKd 1 1 1", b"newmtl x\nKd 1 1 1\n", b"newmtl x\r\nKd 1\r\n"):
        doc = parse(src)
        doc.remove_material(doc.add_material("tmp"))
        assert doc.write() == src


@pytest.mark.parametrize("bad", ["", " lead", "trail ", "two\nlines"])
def test_bad_names_are_refused(bad):
    doc = parse(SRC)
    with pytest.raises(EditError):
        doc.add_material(bad)
    with pytest.raises(EditError):
        doc.material("a").rename(bad)
    assert doc.write() == SRC


def test_latin1_names_are_found_and_kept():
    src = b"newmtl Terraind\xe6k\nKd 1\n"
    doc = parse(src)
    m = doc.material("Terraind\u00e6k")  # the Latin-1 reading finds it
    assert m.display_name == "Terraind\u00e6k"
    m.set("Ns", 2)
    assert doc.write() == b"newmtl Terraind\xe6k\nKd 1\nNs 2\n"


# -- an edit changes one statement, never more ------------------------------------------
from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as hs  # noqa: E402

from mtlstudio.mtl import statements as _st  # noqa: E402

_NASTY = hs.text(alphabet=hs.sampled_from(list("ab #\\\n\r\t\x0b\x0c.-_0129e") + ["\x00", "\u2028", "é"]),
                 max_size=16)


@given(hs.sampled_from([r.keyword for r in _st.STATEMENTS]), _NASTY)
@settings(max_examples=600, deadline=None)
def test_set_any_text_reads_back_as_that_one_statement_or_is_refused(key, text):
    doc = parse(b"newmtl m\nKd 1 0 0\nnewmtl other\nKd 0 1 0\n")
    mat = doc.materials[0]
    try:
        if key == "newmtl":
            mat.rename(text)
        else:
            mat.set_text(key, text)
    except EditError:
        assert doc.write() == b"newmtl m\nKd 1 0 0\nnewmtl other\nKd 0 1 0\n"  # refused: nothing changed
        return
    again = parse(doc.write())
    assert [m.name for m in again.materials][1:] == ["other"] and len(again.materials) == 2
    assert again.materials[1].get("Kd").rgb == (0.0, 1.0, 0.0)  # the next material is untouched
    m = again.materials[0]
    if key == "newmtl":
        assert m.name == text
    else:
        assert m.get(key) == mat.get(key) and m.get(key) is not None
        others = [ln.key for ln in m.lines if ln.key not in (None, key)]
        assert others == (["Kd"] if key != "Kd" else [])


@pytest.mark.parametrize("key, text", [("map_Kd", "tex\\"), ("map_Kd", "a #b.png"), ("Kd", "1 0 0\nKd 9 9 9"),
                                       ("map_Kd", "x.png\rKd 9 9 9"), ("newmtl", "tail\\"), ("newmtl", "other"),
                                       ("newmtl", "x #y")])
def test_the_edits_the_attack_found_are_refused(key, text):
    doc = parse(b"newmtl m\nKd 1 0 0\nnewmtl other\n")
    with pytest.raises(EditError):
        doc.materials[0].rename(text) if key == "newmtl" else doc.materials[0].set_text(key, text)


@pytest.mark.parametrize("eol", ["\n", "\r\n", "\r"])
def test_line_numbers_stay_right_after_edits_in_place_and_after_ones_that_move_lines(eol):
    from mtlstudio import parse as parse_doc

    text = eol.join(["# head", "newmtl a", "Kd 1 1 1", "Ns 10", "", "newmtl b", "Kd 0 0 0", ""])
    doc = parse_doc(text.encode())
    a = doc.material("a")
    a.set("Ns", 250)  # in place: nothing moves
    a.set("Ks", (0.5, 0.5, 0.5))  # a new line: everything below moves down
    doc.material("b").set("Kd", (0.1, 0.2, 0.3))
    fresh = parse_doc(doc.write())
    assert [ln.lineno for ln in doc.lines] == [ln.lineno for ln in fresh.lines]
    assert [m.line for m in doc.materials] == [m.line for m in fresh.materials] == [2, 7]
