"""Generate the reference pages of docs/ from the tables in the code.

``python -m mtlstudio.docgen`` rewrites ``docs/statements.md`` (from
``statements.STATEMENTS`` and ``TEXTURE_OPTIONS``) and
``docs/diagnostics.md`` (from ``diagnostics.CODES``) and the tables of options in ``docs/cli.md``
(from ``mtlstudio.options``).  A test fails when the
committed pages differ from what this writes.
"""

from __future__ import annotations

import math
import os
import re
import sys

from mtlstudio.mtl import diagnostics as dg
from mtlstudio.mtl import statements as st

DOCS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "docs")


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return "∞" if math.isinf(v) else f"{v:g}"
    if isinstance(v, tuple):
        return " ".join(_fmt(x) for x in v)
    return str(v)


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def _range(r) -> str:
    return "" if r is None else f"{_fmt(r[0])} .. {_fmt(r[1])}"


def _preview(r) -> str:
    p = r.preview
    if p is None:
        return "not shown"
    if p.uniform:
        return f"`{p.uniform}`"
    needs = f" (with `{p.needs}`)" if p.needs else ""
    return f"`{p.feature}`{needs}, unit {p.unit}"


def _widget(r) -> str:
    w = r.widget
    if w is None:
        return ""
    text = w.kind + (f" {_range(w.range)}" if w.range and w.kind != "combo" else "")
    return text + ("" if w.preview else " (USD only)")


def statements_md() -> str:
    out = ["# MTL statements", "",
           "Generated from `mtlstudio/mtl/statements.py` by `python -m mtlstudio.docgen`; do not edit by hand.", "",
           "Keywords are matched case-insensitively (`map_kd`, `NS`); a rewrite keeps the file's spelling. "
           "*Default* is what the preview assumes when a material lacks the statement. "
           "A value outside *Usual range* is read, with an `out-of-range` warning.", "",
           "*Preview* says what the Blinn-Phong preview does with it; *Editor* how the inspector shows it.", "",
           "| Keyword | Aliases | Syntax | Meaning | Default | Usual range | Map colour space | Preview | Editor |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in st.STATEMENTS:
        out.append(f"| `{r.keyword}` | {' '.join(f'`{a}`' for a in r.aliases)} | `{_cell(r.syntax)}` | {r.doc} | "
                   f"{_fmt(r.default)} | {_range(r.valid)} | {r.colorspace or ''} | {_preview(r)} | {_widget(r)} |")
    out += ["", "## Texture options", "",
            "Options come before the file name; the file name is the rest of the line (spaces kept). "
            "`-o`, `-s` and `-t` take `u [v [w]]`: v and w are read only when the next word is a number, "
            "so `-s 0.5 1.Value.png` keeps its file name. Options written after the file name "
            "(`bump x.png -bm 1`) are read, with an `option-after-file` warning. "
            "An option the spec does not list for a map gives an `option-not-for-map` warning.", "",
            "| Option | Arguments | Default | Meaning | Maps |", "|---|---|---|---|---|"]
    args = {"bool": "on \\| off", "float": "value", "float2": "base gain", "uvw": "u [v [w]]",
            "chan": "r \\| g \\| b \\| m \\| l \\| z", "type": "sphere \\| cube_top \\| cube_bottom \\| cube_front "
            "\\| cube_back \\| cube_left \\| cube_right"}
    for o in st.TEXTURE_OPTIONS.values():
        maps = [r.keyword for r in st.STATEMENTS if o.name in r.options]
        out.append(f"| `-{o.name}` | {args[o.arg]} | {_fmt(o.default)} | {o.doc} | "
                   f"{' '.join(f'`{m}`' for m in maps)} |")
    out += ["", "## Illumination models", "", "| illum | Meaning |", "|---|---|"]
    out += [f"| {k} | {v} |" for k, v in st.ILLUM_MODELS.items()]
    return "\n".join(out) + "\n"


def diagnostics_md() -> str:
    out = ["# Diagnostics", "",
           "Generated from `mtlstudio/mtl/diagnostics.py` by `python -m mtlstudio.docgen`; do not edit by hand.", "",
           "`mtlstudio check` prints each as `path:line:col: severity: message [code]`; lines and columns "
           "count from 1, and a statement continued with `\\` is reported on its first physical line. "
           "Any error makes the exit status 1; `--strict` counts warnings as errors.", "",
           "| Code | Severity | Meaning |", "|---|---|---|"]
    out += [f"| `{code}` | {sev} | {desc} |" for code, (sev, desc) in dg.CODES.items()]
    return "\n".join(out) + "\n"


def usd_mapping_md() -> str:
    from mtlstudio.usd.mapping import OPTION_MAPPING

    out = ["# MTL to USD mapping", "",
           "Generated from the statement table's USD column (`mtlstudio/mtl/statements.py`) and "
           "`mtlstudio/usd/mapping.py` by "
           "`python -m mtlstudio.docgen`; do not edit by hand.", "",
           "How `mtlstudio convert` writes each MTL statement into a `UsdPreviewSurface` network. "
           "What UsdPreviewSurface has no input for is kept in the Material prim's `customData` "
           "(`mtlstudio` dictionary) and listed by the command, so nothing is lost.", "",
           "| MTL statement | UsdPreviewSurface input | How |", "|---|---|---|"]
    for row in st.STATEMENTS:
        u = row.usd
        if row.form == st.NAME:
            target, how = u.how.split(": ", 1)
        else:
            target, how = (f"`inputs:{u.input}`" if u.rule != "kept" else "customData"), u.how
        out.append(f"| `{row.keyword}` | {target} | {_cell(how)} |")
    out.append("| unknown statements | customData | kept verbatim (`unknown`) |")
    out += ["", "## Texture options", "", "| Option | USD |", "|---|---|"]
    out += [f"| `-{k}` | {_cell(v)} |" for k, v in OPTION_MAPPING.items()]
    out += ["", "Other options are kept in the MTL only. Every texture reads `st` through the material's "
            "`UsdPrimvarReader_float2`, through a `UsdTransform2d` when `-s` or `-o` is given. A texture file "
            "that does not exist is not connected (the constant is used) and its path is kept in customData "
            "as `<statement>_missing`. Every `UsdUVTexture` carries `inputs:fallback`, the texel a viewer "
            "reads when it cannot find the file: white for a texture scaled by its factor (so `Kd` x "
            "`map_Kd` with the map missing shows `Kd`, as the MTL means it), a flat normal for normal maps, "
            "the roughness of `Ns` for a baked roughness texture."]
    out += ["", *specular_section()]
    return "\n".join(out) + "\n"


def specular_section() -> list[str]:
    """docs/usd-mapping.md's account of the Ks -> specularColor formula and what it was fitted to."""
    from mtlstudio.usd.mapping import BLENDER_SPECULAR_F0, SPECULAR_EXPONENT, SPECULAR_GAIN

    return [
        "## Ks and specularColor", "",
        "UsdPreviewSurface's `specularColor` is the Fresnel reflectance at normal incidence (F0), not "
        "a highlight colour: written as Ks, the most common real material (Blender's `Ks 0.5`, `Ns 96`) "
        "becomes a 50 % mirror and its diffuse colour is dimmed by 1 − F. `convert` therefore writes, "
        f"by default (`--specular fitted`), **specularColor = min(1, {SPECULAR_GAIN:g} Ks "
        f"roughness^{SPECULAR_EXPONENT:g})** with the roughness it writes for Ns: the F0 whose GGX "
        "highlight looks like the Blinn-Phong highlight Ks (N·H)^Ns under the studio rig. The formula "
        "was chosen by measurement, not by hand: `benchmarks/fit_specular.py` shades a grid of "
        "126 materials (Ks 0.04–1, Ns 1–900, Kd 0.05–0.8) with both float64 renderers at the pixels of "
        "a material thumbnail and minimises the mean CIE76 ΔE of the two pictures over the gain and "
        "the exponent (the roughness exponent was searched too: keeping the Beckmann-equivalent 1/4 "
        "costs 0.04 ΔE).", "",
        "| mapping | mean ΔE | median | 95th percentile | worst (Ns 1–3: a lobe wider than GGX can be) |",
        "|---|---:|---:|---:|---:|",
        "| fitted (default) | 5.6 | 1.5 | 31 | 40 |",
        "| literal (specularColor = Ks) | 12.6 | 8.5 | 35 | 65 |", "",
        "Over real files (`benchmarks/bench_appearance.py`: every non-PBR material of `samples/` and the "
        "shared corpus with Ns ≥ 1, 96 × 96 thumbnails of both models under the studio rig, no "
        "environment, no ambient light): **median ΔE 0.00, 95th percentile 1.8, mean 0.60** fitted; "
        "95th percentile 23.6 and mean 6.8 literal (goal: median 3, 95th percentile 10; about half the "
        "materials are matte and identical in both). The worst is a baked bump map (5.7). `--specular literal` writes specularColor = Ks as before; "
        f"under `--convention blender` (and `auto` on Blender-written files) Ks is Blender's Principled "
        f"*Specular*, F0 = {BLENDER_SPECULAR_F0:g} × Ks. The layer keeps the Ks it was made from, so USD → "
        "MTL gives Ks back as written; a specularColor edited in USD comes back through the formula's "
        "inverse at the roughness the layer then has."]


_BLOCK = re.compile(r"(<!-- options: (\w+) -->\n)(.*?)(<!-- /options -->)", re.S)


def cli_md() -> str:
    """docs/cli.md with each command's table of options made anew from ``mtlstudio.options`` (the
    prose around the tables is written by hand; the tables sit between ``<!-- options: NAME -->``
    and ``<!-- /options -->``)."""
    from mtlstudio.options import COMMAND_OPTIONS, table

    with open(os.path.join(DOCS, "cli.md"), encoding="utf-8") as f:
        text = f.read()
    return _BLOCK.sub(lambda m: m.group(1) + table(COMMAND_OPTIONS[m.group(2)]) + "\n" + m.group(4), text)


PAGES = {"cli.md": cli_md, "statements.md": statements_md, "diagnostics.md": diagnostics_md, "usd-mapping.md": usd_mapping_md}


def main(argv=None) -> int:
    os.makedirs(DOCS, exist_ok=True)
    for name, fn in PAGES.items():
        text = fn()  # (before the file is opened for writing: cli.md's is made from the page itself)
        with open(os.path.join(DOCS, name), "w", encoding="utf-8") as f:
            f.write(text)
        print(f"wrote docs/{name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
