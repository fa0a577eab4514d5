"""Shared test fixtures: where the samples and the shared corpus live."""

from __future__ import annotations

import glob
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, "samples")
STUDIO = os.path.join(SAMPLES, "studio.mtl")
CORPUS = os.environ.get("MTLSTUDIO_CORPUS", os.path.join(os.path.dirname(ROOT), "shared", "corpus"))


def corpus_files(pattern: str = "**/*.mtl") -> list[str]:
    return sorted(glob.glob(os.path.join(CORPUS, pattern), recursive=True))


def corpus_params(pattern: str = "**/*.mtl"):
    """Parametrize over corpus files, or one skipped case when the corpus is absent."""
    files = corpus_files(pattern)
    if not files:
        return [pytest.param(None, marks=pytest.mark.skip(
            reason=f"shared corpus not found at {CORPUS} (a fresh clone has no ../shared/corpus)"))]
    return [pytest.param(f, id=os.path.relpath(f, CORPUS)) for f in files]


def corpus_file(relpath: str) -> str:
    path = os.path.join(CORPUS, relpath)
    if not os.path.exists(path):
        pytest.skip(f"shared corpus file {relpath} not found at {CORPUS}")
    return path


def dying_worker(opts, workers, jobs, counter, chunk, queue):
    """A thumbnail worker process that takes one job and dies without a word (a driver crash),
    leaving the file named by $MTLSTUDIO_TEST_DIED behind to say it has taken its job."""
    with counter.get_lock():
        counter.value += 1
    open(os.environ["MTLSTUDIO_TEST_DIED"], "w").close()
    os._exit(3)


def model_with_library_elsewhere(tmp_path):
    """models/m.obj names ../mats/lib.mtl and ../mats2/lib.mtl, whose textures are relative to
    each library's own folder (outside the OBJ's folder: read with --allow-outside only)."""
    import shutil

    (tmp_path / "models").mkdir()
    for lib, mat, tex in (("mats", "red", "c.png"), ("mats2", "blue", "d.png")):
        (tmp_path / lib / "tex").mkdir(parents=True)
        shutil.copyfile(os.path.join(SAMPLES, "textures", "checker_diffuse.png"), tmp_path / lib / "tex" / tex)
        (tmp_path / lib / "lib.mtl").write_bytes(f"newmtl {mat}\nKd 1 1 1\nmap_Kd tex/{tex}\n".encode())
    obj = tmp_path / "models" / "m.obj"
    obj.write_bytes(b"mtllib ../mats/lib.mtl\nmtllib ../mats2/lib.mtl\n"
                    b"v -1 -1 0\nv 0 -1 0\nv 0 1 0\nv -1 1 0\nv 1 -1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                    b"usemtl red\nf 1/1 2/2 3/3 4/4\nusemtl blue\nf 2/1 5/2 6/3 3/4\n")
    return obj


def per_corner(mesh):
    """A mesh's normals and st, one per corner (face-vertex), however they are written."""
    import numpy as np
    from pxr import UsdGeom

    counts = np.asarray(mesh.GetFaceVertexCountsAttr().Get())
    fvi = np.asarray(mesh.GetFaceVertexIndicesAttr().Get())
    of = {"vertex": fvi, "uniform": np.repeat(np.arange(len(counts)), counts), "faceVarying": np.arange(len(fvi))}
    normals = np.asarray(mesh.GetNormalsAttr().Get())[of[mesh.GetNormalsInterpolation()]]
    st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
    uv = np.asarray(st.ComputeFlattened())[of[st.GetInterpolation()]] if st else None
    return normals, uv, mesh.GetNormalsInterpolation(), st.GetInterpolation() if st else None, \
        bool(st and st.IsIndexed())


def preview_surface_usda(*inputs: str) -> str:
    """A usda of one Material /M whose UsdPreviewSurface /M/S has these input lines."""
    body = "\n".join(f"        {line}" for line in inputs)
    return f"""#usda 1.0
def Material "M"
{{
    token outputs:surface.connect = </M/S.outputs:surface>
    def Shader "S"
    {{
        uniform token info:id = "UsdPreviewSurface"
{body}
        token outputs:surface
    }}
}}
"""
