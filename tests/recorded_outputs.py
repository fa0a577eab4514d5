"""Every output of the CLI on ``samples/`` and the shared corpus, as a manifest of digests.

The manifest in ``tests/recorded/manifest.json`` was written by this script before the package was
reorganised (issue "one table, one house"); ``test_recorded_outputs.py`` runs the same commands
and compares, so a move that changes one output byte fails.  Run it by hand to record anew:

    .venv/bin/python tests/recorded_outputs.py --write

Paths in the printed text are replaced by ``<SAMPLES>``, ``<CORPUS>`` and ``<OUT>`` so that the
manifest does not depend on where the checkout lies.  Images the GPU drew are recorded as a grid of
block means and compared with a tolerance (``grids_match``), so that the suite passes on another GL
driver; everything else byte for byte.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SAMPLES = os.path.join(ROOT, "samples")
CORPUS = os.environ.get("MTLSTUDIO_CORPUS", os.path.join(os.path.dirname(ROOT), "shared", "corpus"))
MANIFEST = os.path.join(HERE, "recorded", "manifest.json")


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:32]


def _crate_text(data: bytes) -> bytes:
    """A usdc's scene description as usda text: what it says, not how usd-core laid the crate out
    (its bytes follow the order in which fields were authored, which says nothing about the scene)."""
    from pxr import Sdf

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "layer.usdc")
        with open(path, "wb") as f:
            f.write(data)
        return Sdf.Layer.OpenAsAnonymous(path).ExportToString().encode("utf-8")


def _content(name: str, data: bytes) -> bytes:
    return _crate_text(data) if name.endswith(".usdc") else data


def _file_digest(path: str) -> str:
    """A file's digest; a usdz by its members' names and contents (the zip stamps the time); a
    usdc (alone or in a usdz) by its scene description (``_crate_text``)."""
    if path.endswith(".usdz"):
        with zipfile.ZipFile(path) as z:
            return _digest(b"".join(i.filename.encode() + b"\0" + _content(i.filename, z.read(i))
                                    for i in z.infolist()))
    with open(path, "rb") as f:
        return _digest(_content(path, f.read()))


#: images the GPU drew (render and thumbs, not --reference): recorded as an 8 x 8 grid of their mean
#: 8-bit RGBA, compared with a tolerance (another GL driver rounds and rasterises a little otherwise);
#: every other file, the CPU's, byte for byte
GRID = 8
IMAGE_SUFFIXES = (".png", ".jpg", ".tif", ".exr")


def gpu_drawn(command: str, name: str) -> bool:
    return command.startswith(("render-", "thumbs-")) and command != "render-reference" and \
        name.lower().endswith(IMAGE_SUFFIXES)


def image_grid(path: str) -> str:
    """The image's mean RGBA over a GRID x GRID grid of blocks, 8-bit, as hex."""
    import numpy as np
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(path)
    px = np.asarray(buf.get_pixels(oiio.FLOAT), np.float64)
    if px.shape[-1] == 3:
        px = np.concatenate([px, np.ones(px.shape[:2] + (1,))], axis=-1)
    px = np.clip(px[..., :4], 0.0, 1.0)
    rows = [np.array_split(band, GRID, axis=1) for band in np.array_split(px, GRID, axis=0)]
    means = np.array([[block.reshape(-1, 4).mean(axis=0) for block in row] for row in rows])
    return bytes(np.round(means * 255).astype(np.uint8).reshape(-1)).hex()


def grids_match(a: str, b: str, mean_tol: float = 1.5, max_tol: int = 12) -> bool:
    """Two grids match when their blocks differ by at most ``max_tol`` / 255 each and ``mean_tol``
    / 255 on average (an image moved, recoloured or missing a texture differs by far more)."""
    x, y = bytes.fromhex(a), bytes.fromhex(b)
    if len(x) != len(y):
        return False
    d = [abs(p - q) for p, q in zip(x, y)]
    return max(d) <= max_tol and sum(d) / len(d) <= mean_tol


def commands(samples: str, corpus: str | None) -> list[tuple[str, list[str]]]:
    """(name, argv) of every recorded command; outputs go under ``out/<name>``."""
    studio = os.path.join(samples, "studio.mtl")
    scene = os.path.join(samples, "studio_scene.obj")
    cmds = [
        ("check-studio", ["check", studio]),
        ("dump-studio", ["dump", studio]),
        ("set-studio", ["set", studio, "glossy_plastic", "Ns", "250", "-o", "out/set-studio/studio.mtl"]),
        ("thumbs-samples", ["thumbs", samples, "-o", "out/thumbs-samples", "--size", "48", "--sheet", "--jobs", "1"]),
        ("convert-usda", ["convert", studio, scene, "-o", "out/convert-usda", "--jobs", "1"]),
        ("convert-usdc", ["convert", studio, scene, "-o", "out/convert-usdc", "--format", "usdc", "--jobs", "1"]),
        ("convert-usdz", ["convert", scene, "-o", "out/convert-usdz", "--format", "usdz", "--jobs", "1"]),
        ("back-usda", ["convert", "out/convert-usda/studio.usda", "out/convert-usda/studio_scene.usda",
                       "-o", "out/back-usda", "--jobs", "1"]),
        ("back-usdz", ["convert", "out/convert-usdz/studio_scene.usdz", "-o", "out/back-usdz", "--jobs", "1"]),
    ]
    for mat in ("glossy_plastic", "checker_wood", "normal_tiles", "cutout_leaf", "neon_sign"):
        cmds.append((f"render-{mat}", ["render", studio, "-m", mat, "--size", "64", "-o", f"out/render-{mat}/x.png"]))
    cmds.append(("render-reference", ["render", studio, "-m", "glossy_plastic", "--size", "24", "--reference",
                                      "-o", "out/render-reference/x.exr"]))
    cmds.append(("render-mesh", ["render", studio, "-m", "checker_wood", "--size", "64", "--mesh", scene,
                                 "--shading", "gouraud", "-o", "out/render-mesh/x.png"]))
    if corpus:
        mtls = sorted(glob.glob(os.path.join(corpus, "**", "*.mtl"), recursive=True))
        objs = sorted(glob.glob(os.path.join(corpus, "**", "*.obj"), recursive=True))
        for i, m in enumerate(mtls):
            cmds.append((f"check-corpus-{i}", ["check", m]))
            cmds.append((f"dump-corpus-{i}", ["dump", m]))
        cmds.append(("convert-corpus", ["convert", *objs, "-o", "out/convert-corpus", "--jobs", "1"]))
        cmds.append(("convert-corpus-mtl", ["convert", *mtls, "-o", "out/convert-corpus-mtl", "--jobs", "1"]))
        cmds.append(("thumbs-corpus", ["thumbs", *objs, *mtls, "-o", "out/thumbs-corpus", "--size", "48",
                                       "--jobs", "1"]))
    return cmds


def record(samples: str = SAMPLES, corpus: str | None = None, exe: list[str] | None = None) -> dict:
    """Run every command in a fresh folder; return {name: {"rc", "stdout", "stderr", "files"}}."""
    corpus = corpus if corpus is not None else (CORPUS if os.path.isdir(CORPUS) else None)
    exe = exe or [sys.executable, "-m", "mtlstudio"]
    work = tempfile.mkdtemp(prefix="mtlstudio-recorded-")
    # inputs are copied so that nothing is written next to the real samples
    local_samples = os.path.join(work, "samples")
    shutil.copytree(samples, local_samples, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    # the corpus too: convert writes texture paths relative to its output, and those must not
    # depend on where the checkout lies (CI clones it elsewhere)
    local_corpus = None
    if corpus:
        local_corpus = os.path.join(work, "corpus")
        shutil.copytree(corpus, local_corpus)

    def clean(text: bytes) -> str:
        s = text.decode("utf-8", "replace")
        for path, tag in ((os.path.join(work, "out"), "<OUT>"), (local_samples, "<SAMPLES>"),
                          (local_corpus or "\0", "<CORPUS>"), (work, "<WORK>")):
            s = s.replace(path, tag)
        return s

    out: dict = {}
    env = dict(os.environ, PYTHONHASHSEED="0")
    try:
        for name, argv in commands(local_samples, local_corpus):
            os.makedirs(os.path.join(work, "out", name), exist_ok=True)
            p = subprocess.run(exe + argv, cwd=work, capture_output=True, env=env, timeout=600)
            folder = os.path.join(work, "out", name)
            files = {}
            for dirpath, _, names in os.walk(folder):
                for n in names:
                    full = os.path.join(dirpath, n)
                    rel = os.path.relpath(full, folder).replace(os.sep, "/")
                    files[rel] = {"grid": image_grid(full)} if gpu_drawn(name, n) else _file_digest(full)
            out[name] = {"rc": p.returncode, "stdout": clean(p.stdout), "stderr": clean(p.stderr),
                         "files": dict(sorted(files.items()))}
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return out


if __name__ == "__main__":
    result = record()
    if "--write" in sys.argv:
        os.makedirs(os.path.dirname(MANIFEST), exist_ok=True)
        with open(MANIFEST, "w", encoding="utf-8") as f:
            json.dump(result, f, indent=1, sort_keys=True)
            f.write("\n")
    else:
        json.dump(result, sys.stdout, indent=1, sort_keys=True)
