"""write(parse(data)) == data, for any bytes."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

from helpers import corpus_params
from mtlstudio import parse
from mtlstudio.mtl.check import check_document, check_file
from mtlstudio.mtl.statements import STATEMENTS

KEYWORDS = [s.keyword for s in STATEMENTS] + ["map_Bump", "map_kd", "NS", "Kt", "foo", "#", "\\"]
PIECES = hs.sampled_from(
    KEYWORDS + [" ", "  ", "\t", "\n", "\r\n", "\r", "\\\n", "\\\r\n", "#", "# c", "0", "1", "0.5", "-0.5", "1e400",
                "nan", "inf", "1.#QNAN", "-nan(ind)", "-s", "-o", "-bm", "-clamp", "on", "off", "-halo", "spectral",
                "xyz", "a.png", "my file.jpg", ".\\t.png", "../up.png", "/etc/passwd", "\xe6", "\u3000",
                "\ufeff", "\x00", "\x0c"])
MTL_LIKE = hs.lists(PIECES, max_size=60).map(lambda xs: "".join(xs).encode("utf-8"))
ODD_BYTES = hs.sampled_from([b"\xe6", b"\x81\x40", b"\xef\xbb\xbf", b"\xff\xfe", b"\xc3", b"\xed\xa0\x80"])
MIXED = hs.lists(hs.one_of(MTL_LIKE, ODD_BYTES, hs.binary(max_size=8)), max_size=8).map(b"".join)


@settings(max_examples=600, deadline=None)
@given(MIXED)
def test_roundtrip_property(data):
    doc = parse(data)
    assert doc.write() == data
    check_document(doc)  # never raises


@settings(max_examples=300, deadline=None)
@given(hs.binary(max_size=200))
def test_roundtrip_arbitrary_bytes(data):
    doc = parse(data)
    assert doc.write() == data
    check_document(doc)


@pytest.mark.parametrize("data", [
    b"", b"\n", b"\r", b"\r\n", b"\n\r", b"newmtl a", b"newmtl a\n", b"newmtl a\r\nKd 1\rKs 1\nNs 2",
    b"\xef\xbb\xbfnewmtl bom\nKd 1 1 1\n", b"newmtl caf\xe9\nKd 1\n", b"newmtl \x83e\x83X\x83g\n",
    b"newmtl a\nKd 1 \\\n 0.5 \\\r\n 0.25\n", b"  \t newmtl   a  b \t\n\tKd\t1   1 1  # c \n",
    b"newmtl a\n\\", b"\\\n\\\n", b"bin\x00ary\n", b"newmtl a\nKd 1\n\n\n",
])
def test_roundtrip_edge_cases(data):
    assert parse(data).write() == data


@pytest.mark.parametrize("path", corpus_params())
def test_corpus_roundtrips_and_has_no_errors(path):
    with open(path, "rb") as f:
        data = f.read()
    doc, diags = check_file(path)
    assert doc.write() == data
    assert doc.materials, "every corpus MTL defines materials"
    errors = [d for d in diags if d.is_error]
    assert not errors, errors
