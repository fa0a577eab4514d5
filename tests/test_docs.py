"""The generated reference pages in docs/ are up to date with the tables."""

import os

import pytest

from helpers import ROOT
from mtlstudio import docgen


@pytest.mark.parametrize("name", sorted(docgen.PAGES))
def test_generated_page_is_current(name):
    with open(os.path.join(ROOT, "docs", name), encoding="utf-8") as f:
        assert f.read() == docgen.PAGES[name](), f"run `python -m mtlstudio.docgen` to refresh docs/{name}"
