"""Draw docs/images/architecture.png: the data flow through mtlstudio's packages.

Run: ``python docs/make_architecture.py`` (matplotlib only; no GL).
"""

from __future__ import annotations

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "images", "architecture.png")

#: name -> (x, y, width, text, colour)
BOXES = {
    "check": (0.2, 7.6, 2.4, "mtl/ check, semantics,\nresolver, library:\ndiagnostics as data", "#cfe3ff"),
    "table": (3.0, 7.6, 3.2, "mtl/statements.py\nthe statement table\n(one row per statement)", "#ffe9a8"),
    "bytes": (0.2, 6.0, 2.4, "MTL bytes\n(any encoding,\nany line endings)", "#e8e8e8"),
    "document": (3.0, 6.0, 3.2, "mtl/ lines, document:\nthe lossless Document\nand Material views", "#cfe3ff"),
    "preview": (7.0, 6.0, 3.0, "preview/ material, features:\nPreviewMaterial\n-> the feature set", "#f7d4d4"),
    "gpu": (10.8, 6.0, 3.3, "preview/ pipeline, programs, gpu\n+ mtlstudio/shaders\n(float64 twin: reference)",
            "#f7d4d4"),
    "image": (14.6, 6.0, 1.6, "image\n(PNG, EXR...)", "#e8e8e8"),
    "obj": (0.2, 4.2, 2.4, "OBJ bytes -> geometry/:\nOBJ reader, meshes,\nmodels", "#d9f2d9"),
    "usd": (7.0, 4.2, 3.0, "usd/ mapping, network, mesh,\nimporter, surface_network\n(previewsurface.py schema)",
            "#e3d4f7"),
    "usdfile": (10.8, 4.2, 2.9, "usda / usdc / usdz\n(and back to MTL)", "#e8e8e8"),
}
#: (from, side, to, side)
FLOWS = [("bytes", "right", "document", "left"), ("document", "right", "preview", "left"),
         ("preview", "right", "gpu", "left"), ("gpu", "right", "image", "left"), ("document", "left", "check", "bottom"),
         ("document", "bottom", "usd", "left"), ("obj", "right", "usd", "left"), ("usd", "right", "usdfile", "left"),
         ("obj", "top", "bytes", "bottom")]
H = 1.2


def point(name, side):
    x, y, w, _, _ = BOXES[name]
    return {"top": (x + w / 2, y + H), "bottom": (x + w / 2, y), "left": (x, y + H / 2),
            "right": (x + w, y + H / 2)}[side]


def main() -> None:
    fig, ax = plt.subplots(figsize=(13, 6.2), dpi=110)
    ax.set_xlim(0, 16.4)
    ax.set_ylim(1.9, 9.3)
    ax.axis("off")
    for name, (x, y, w, text, colour) in BOXES.items():
        ax.add_patch(FancyBboxPatch((x, y), w, H, boxstyle="round,pad=0.02,rounding_size=0.12", fc=colour,
                                    ec="#555555", lw=1.0))
        ax.text(x + w / 2, y + H / 2, text, ha="center", va="center", fontsize=8.5)
    for a, sa, b, sb in FLOWS:
        ax.add_patch(FancyArrowPatch(point(a, sa), point(b, sb), arrowstyle="-|>", mutation_scale=12, lw=1.1,
                                     color="#333333"))
    ax.text(1.45, 5.6, "mtllib", ha="center", fontsize=7.5, color="#333333")
    feeds = [((4.6, 7.6), point("document", "top")), ((3.0, 8.2), point("check", "right")),
             ((6.2, 8.3), (8.5, 7.2)), ((6.2, 7.9), (12.45, 7.2)), ((6.4, 7.6), (7.3, 5.4))]
    for a, b in feeds:
        ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=10, lw=0.9, color="#b08800", ls="--",
                                     connectionstyle="arc3,rad=-0.12"))
    ax.add_patch(FancyBboxPatch((0.2, 2.2), 16.0, 1.2, boxstyle="round,pad=0.02,rounding_size=0.12", fc="#fde2c4",
                                ec="#555555", lw=1.0))
    ax.text(8.2, 2.8, "options.py (one options model) -> batch/ (check, render, thumbnails, conversion: Diagnostics, "
            "BatchResult)   |   app/ (the editor)\napi.py and cli/ (one module per command) both call batch/ with the "
            "same options; kinds.py tells every file's kind; nothing above imports them", ha="center", va="center",
            fontsize=8.5)
    ax.text(0.2, 9.05, "mtlstudio: the data flow.  Solid arrows: data.  Dashed: the statement table's columns feed "
            "the parser, the checker, the preview's features and uniforms, the USD mapping (and the inspector, docs).",
            fontsize=9)
    os.makedirs(os.path.dirname(OUT), exist_ok=True)
    fig.savefig(OUT, bbox_inches="tight")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
