"""``mtlstudio thumbs``: batch preview images of materials and models, and contact sheets.

* ``LIB.mtl`` -> ``OUTDIR/LIB/<material>.<ext>``, one sphere (or ``--mesh``) per material, and with
  ``--sheet`` a labelled contact sheet ``OUTDIR/LIB.<ext>``.
* ``MODEL.obj`` -> ``OUTDIR/MODEL.<ext>``, the model with its own materials, framed automatically.

Each worker process keeps one GL context, its program cache and its texture cache for the whole
batch.  Output is deterministic: the same input gives the same bytes on the same machine.
"""

from __future__ import annotations

import glob
import math
import os
import re
import sys
import unicodedata
from dataclasses import dataclass, field

import numpy as np

from mtlstudio.mtl.document import display_text

FORMATS = ("png", "jpg", "exr", "tif")
#: the camera of model thumbnails: a three-quarter view from above, distance 3 (frames the unit sphere)
MODEL_CAMERA = tuple(3.0 * c / np.linalg.norm((1.6, 1.1, 2.2)) for c in (1.6, 1.1, 2.2))
_WINDOWS_RESERVED = {"con", "prn", "aux", "nul", *(f"com{i}" for i in range(1, 10)), *(f"lpt{i}" for i in range(1, 10))}


def safe_name(name: str) -> str:
    """A file-name-safe version of a material name: letters (any script), digits, ``. _ -``."""
    name = unicodedata.normalize("NFC", display_text(name))
    out = "".join(c if (c.isalnum() or c in "._-") else "_" for c in name).strip(" .")
    out = re.sub(r"_+", "_", out) or "material"
    if out.split(".")[0].lower() in _WINDOWS_RESERVED:
        out = "_" + out
    return out[:120]


def next_free(base: str, taken) -> str:
    """``base``, or ``base-2``, ``base-3``... the first not in ``taken`` (compared in lower case)."""
    cand, k = base, 2
    while cand.lower() in taken:
        cand = f"{base}-{k}"
        k += 1
    return cand


def unique_names(names: list[str]) -> tuple[list[str], list[str]]:
    """File names for ``names``, collisions resolved with -2, -3...; and notes about each collision
    (case-insensitive, so the output works on every file system)."""
    used: dict[str, str] = {}
    out, notes = [], []
    for n in names:
        base = safe_name(n)
        cand = next_free(base, used)
        if cand != base:
            notes.append(f"material '{display_text(n)}' is written as '{cand}' ('{base}' is taken by "
                         f"'{display_text(used[base.lower()])}')")
        used[cand.lower()] = n
        out.append(cand)
    return out, notes


def expand_inputs(inputs: list[str]) -> tuple[list[str], list[str]]:
    """Files from files, folders (recursively: *.mtl, *.obj) and globs; and inputs that matched nothing."""
    files, missing = [], []
    for item in inputs:
        if os.path.isdir(item):
            found = sorted(p for p in glob.glob(os.path.join(item, "**", "*"), recursive=True)
                           if p.lower().endswith((".mtl", ".obj")) and os.path.isfile(p))
        elif any(c in item for c in "*?["):
            found = sorted(p for p in glob.glob(item, recursive=True) if os.path.isfile(p))
        else:
            found = [item] if os.path.exists(item) else []
        if not found:
            missing.append(item)
        files += found
    seen = set()
    return [f for f in files if not (f in seen or seen.add(f))], missing


@dataclass
class Options:
    size: int = 256
    mesh: str = "sphere"
    fmt: str = "png"
    sheet: bool = False
    lights: tuple = ()
    ambient: tuple = (0.1, 0.1, 0.1)
    msaa: int = 1
    allow_outside: bool = False
    workers: int = 1


@dataclass
class Job:
    kind: str  # "material" | "model"
    source: str  # the .mtl or .obj
    out: str
    index: int = 0  # material index in the .mtl
    want_tile: bool = False  # return the display tile for a contact sheet


@dataclass
class Result:
    job: Job
    ok: bool
    warnings: list = field(default_factory=list)
    error: str | None = None
    where: str = ""  # ":line:col" of an error in the input, when known
    tile: np.ndarray | None = None


# -- the worker side ------------------------------------------------------------------
_STATE: dict = {}
#: the GIL switch interval of a thumbnail worker (seconds; Python's default is 0.005)
SWITCH_INTERVAL = 0.0005


def _worker_init(opts: Options):
    if opts.workers > 1:
        # one rasteriser thread per worker: the workers already use every core
        os.environ.setdefault("LP_NUM_THREADS", "1")
    # texture threads hand the GIL back and forth many times per JPEG (Pillow's reading, numpy's
    # copies); at the default 5 ms switch interval each hand-over can wait that long behind the
    # OBJ parse on the main thread (a 4.6 ms decode took 12 ms in a model's batch step)
    sys.setswitchinterval(min(sys.getswitchinterval(), SWITCH_INTERVAL))
    _STATE.clear()
    _STATE["opts"] = opts
    _STATE["docs"] = {}
    _STATE["loaders"] = {}
    _STATE["meshes"] = {}


def reset_caches() -> None:
    """Forget loaded documents and textures (GPU copies too); the GL context and programs stay."""
    from mtlstudio.render import shared_gpu_renderer

    _STATE["docs"].clear()
    _STATE["loaders"].clear()
    shared_gpu_renderer().release_textures()


def _loader(folder: str):
    from mtlstudio.render.textures import TextureLoader
    from mtlstudio.mtl.resolver import FileResolver

    opts = _STATE["opts"]
    ld = _STATE["loaders"].get(folder)
    if ld is None:
        if len(_STATE["loaders"]) >= 8:  # a new folder: forget the textures of the old ones
            reset_caches()
        ld = _STATE["loaders"][folder] = TextureLoader(FileResolver(folder, allow_outside=opts.allow_outside),
                                                       max_size=max(256, 2 * opts.size))
    return ld


def _doc(path: str):
    from mtlstudio.mtl.document import parse

    doc = _STATE["docs"].get(path)
    if doc is None:
        with open(path, "rb") as f:
            doc = _STATE["docs"][path] = parse(f.read())
    return doc


def _scene(camera):
    from mtlstudio.render import DEFAULT_AMBIENT, DEFAULT_LIGHTS, Camera, Scene, sanitize_light

    opts = _STATE["opts"]
    lights = tuple(sanitize_light(lt)[0] for lt in (opts.lights or DEFAULT_LIGHTS))
    return Scene(lights, tuple(max(0.0, a) for a in (opts.ambient or DEFAULT_AMBIENT)), Camera(camera))


def sphere_segments(size: int) -> int:
    """The fewest sphere segments whose silhouette stays within a quarter pixel of a circle at this
    image size with the default camera (48 at 256 pixels), between 16 and 128."""
    r_px = 0.43 * size  # the sphere's radius on screen
    seg = math.pi / math.acos(max(-1.0, 1.0 - 0.25 / max(r_px, 1.0)))
    return int(min(128, max(16, 8 * math.ceil(seg / 8))))


def thumbnail_sphere(size: int):
    """The unit sphere tessellated for the thumbnail size (see ``sphere_segments``; at most the
    128 x 64 of ``render``).  Fewer triangles draw much faster on a software rasteriser."""
    from mtlstudio.geometry.meshes import sphere

    seg = sphere_segments(size)
    return sphere(seg, seg // 2)


def _material_job(job: Job) -> Result:
    from mtlstudio.render import Settings, preview_material, shared_gpu_renderer
    from mtlstudio.geometry.model import get_mesh

    opts = _STATE["opts"]
    doc = _doc(job.source)
    mat = doc.materials[job.index]
    mesh = _STATE["meshes"].get(opts.mesh)
    if mesh is None:
        mesh = _STATE["meshes"][opts.mesh] = thumbnail_sphere(opts.size) if opts.mesh == "sphere" else \
            get_mesh(opts.mesh)
    pm = preview_material(mat)
    r = shared_gpu_renderer()
    img = r.render(pm, _scene((0.0, 0.0, 3.0)), mesh, Settings(size=opts.size, msaa=opts.msaa),
                   _loader(os.path.dirname(os.path.abspath(job.source))), read=opts.fmt == "exr")
    return _finish(job, img, list(pm.notes) + r.warnings, r)


def _pool():
    """The worker's texture-reading threads (started on first use): two in a single process, so
    that a large JPEG decodes beside the small ones while the OBJ is parsed; one per worker when
    several workers already share the cores."""
    pool = _STATE.get("pool")
    if pool is None:
        from concurrent.futures import ThreadPoolExecutor

        pool = _STATE["pool"] = ThreadPoolExecutor(max_workers=1 if _STATE["opts"].workers > 1 else 2,
                                                   thread_name_prefix="mtlstudio-textures")
    return pool


def _model_materials(obj_path: str, libs: list[str]):
    """``({name: (PreviewMaterial, material, library folder)}, warnings)`` of an OBJ's libraries;
    the first library that defines a name wins."""
    from mtlstudio.mtl.check import check_document
    from mtlstudio.geometry.obj import read_mtllibs
    from mtlstudio.render import preview_material

    docs, warnings = read_mtllibs(obj_path, libs)
    warnings = [f"{w}; default material used" for w in warnings]
    materials = {}
    for doc, path in docs:
        errors = [d for d in check_document(doc) if d.is_error]
        if errors:
            warnings.append(f"mtllib '{display_text(os.path.basename(path))}' has {len(errors)} error(s); its "
                            "readable materials are used")
        for m in doc.materials:
            if m.name not in materials:
                materials[m.name] = (preview_material(m), m, os.path.dirname(path))
    return materials, warnings


def _model_job(job: Job) -> Result:
    from mtlstudio.geometry.obj import scan_statements
    from mtlstudio.render import PreviewMaterial, Settings, shared_gpu_renderer
    from mtlstudio.render.features import used_maps
    from mtlstudio.geometry.model import load_model

    opts = _STATE["opts"]
    r = shared_gpu_renderer()
    scene, settings = _scene(MODEL_CAMERA), Settings(size=opts.size, msaa=opts.msaa)
    folder = os.path.dirname(os.path.abspath(job.source))
    with open(job.source, "rb") as f:
        data = f.read()
    # a quick look at the mtllib / usemtl lines, to read the textures while the geometry is parsed
    libs = scan_statements(data, b"mtllib")
    materials, lib_warnings = _model_materials(job.source, libs)
    used = set(scan_statements(data, b"usemtl"))
    wanted: dict = {}  # library folder -> its texture slots (names are relative to the library's folder)
    for name, (pm, _, mfolder) in materials.items():
        if name in used:
            wanted.setdefault(mfolder, []).extend(pm.maps[key] for key in used_maps(r.features_for(pm, scene, settings))
                                                  if key in pm.maps)
    for mfolder, slots in wanted.items():
        _loader(mfolder).prefetch(slots, _pool())
    model = load_model(job.source, data=data)
    if model.mtllibs != libs:  # the look ahead missed something (a continued line): read them again
        materials, lib_warnings = _model_materials(job.source, model.mtllibs)
    warnings = list(model.warnings) + lib_warnings
    parts = []
    for name, mesh in model.parts:
        if name in materials:
            pm, m, mfolder = materials[name]
            warnings += [f"material '{m.display_name}': {n}" for n in pm.notes]
            parts.append((pm, mesh, _loader(mfolder)))
        else:
            if name is not None:
                warnings.append(f"usemtl '{display_text(name)}' is not in any mtllib; default material used")
            parts.append((PreviewMaterial(), mesh, _loader(folder)))
    try:
        img = r.render_parts(parts, scene, settings, read=opts.fmt == "exr")
        return _finish(job, img, warnings + r.warnings, r)
    finally:
        for _, mesh, _ in parts:
            r.forget(mesh)


def _finish(job: Job, img, warnings, renderer) -> Result:
    """Write the image: EXR from the float read-back; PNG / TIFF / JPEG encoded on the GPU."""
    from mtlstudio.images import write_image

    if img is None:
        img = renderer.read_display(alpha=_STATE["opts"].fmt != "jpg")
    os.makedirs(os.path.dirname(os.path.abspath(job.out)), exist_ok=True)
    write_image(job.out, img)
    tile = None
    if job.want_tile:
        tile = img if img.shape[-1] == 4 else np.concatenate([img, np.full(img.shape[:2] + (1,), 255, np.uint8)],
                                                             axis=-1)
    return Result(job, True, warnings, tile=tile)


def run_job(job: Job) -> Result:
    from mtlstudio.geometry.obj import ObjError

    try:
        return _material_job(job) if job.kind == "material" else _model_job(job)
    except ObjError as e:
        return Result(job, False, error=e.message, where=f":{e.line}:{e.col}")
    except Exception as e:  # one bad input never stops the batch
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        return Result(job, False, error=msg)


# -- contact sheets ------------------------------------------------------------------------
def contact_sheet(tiles: list, labels: list[str], size: int, *, linear: bool) -> np.ndarray:
    """A grid of tiles with a label under each; float (linear, premultiplied) for EXR, else uint8 sRGB."""
    import OpenImageIO as oiio

    n = len(tiles)
    cols = max(1, int(np.ceil(np.sqrt(n))))
    rows = int(np.ceil(n / cols))
    label_h = max(14, size // 10)
    pad = max(4, size // 32)
    cw, ch = size + 2 * pad, size + label_h + 2 * pad
    bg = 0.18 if linear else 0.35
    sheet = oiio.ImageBuf(oiio.ImageSpec(cols * cw, rows * ch, 4, oiio.FLOAT))
    oiio.ImageBufAlgo.fill(sheet, (bg, bg, bg, 1.0))
    canvas = np.array(sheet.get_pixels(oiio.FLOAT))
    for k, tile in enumerate(tiles):
        r, c = divmod(k, cols)
        t = np.asarray(tile, np.float32)
        if not linear:
            t = t / 255.0
            rgb, a = t[..., :3], t[..., 3:4]
            t = np.concatenate([rgb * a + bg * (1 - a), np.ones_like(a)], axis=-1)
        else:
            t = np.concatenate([t[..., :3] + bg * (1 - t[..., 3:4]), np.ones_like(t[..., 3:4])], axis=-1)
        y, x = r * ch + pad, c * cw + pad
        canvas[y:y + size, x:x + size] = t
    sheet.set_pixels(oiio.ROI(0, cols * cw, 0, rows * ch, 0, 1, 0, 4), canvas)
    font = max(10, label_h - 4)
    for k, label in enumerate(labels):
        r, c = divmod(k, cols)
        text = label if len(label) <= 2 * size // font + 4 else label[: 2 * size // font + 1] + "..."
        oiio.ImageBufAlgo.render_text(sheet, c * cw + pad, r * ch + pad + size + label_h - 3, text, font,
                                      "", (0.92, 0.92, 0.92, 1.0))
    out = np.array(sheet.get_pixels(oiio.FLOAT))
    if linear:
        return out
    return np.clip(np.rint(out * 255.0), 0, 255).astype(np.uint8)


def write_sheet(path: str, pixels: np.ndarray):
    """Write a contact sheet: uint8 display pixels as they are, float pixels as linear EXR."""
    from mtlstudio.images import write_image

    if pixels.dtype == np.uint8:
        # write_image takes linear premultiplied data: undo the sRGB encoding exactly enough for 8 bits
        lin = np.asarray(pixels, np.float64) / 255.0
        rgb = np.where(lin[..., :3] <= 0.04045, lin[..., :3] / 12.92, ((lin[..., :3] + 0.055) / 1.055) ** 2.4)
        write_image(path, np.concatenate([rgb, lin[..., 3:4]], axis=-1))
    else:
        write_image(path, pixels)


# -- the batch -----------------------------------------------------------------------------
class Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total: int, stream=None):
        self.total = max(total, 1)
        self.done = 0
        self.stream = stream or sys.stderr
        self.on = self.stream.isatty()

    def step(self, what: str = ""):
        self.done += 1
        if self.on:
            w = 30
            k = int(w * self.done / self.total)
            self.stream.write(f"\r[{'#' * k}{'.' * (w - k)}] {self.done}/{self.total} {what[:40]:40s}")
            self.stream.flush()

    def close(self):
        if self.on:
            self.stream.write("\n")


def plan(files: list[str], outdir: str, opts: Options):
    """Jobs for the inputs, and per-file problems found while planning (unreadable, errors)."""
    from mtlstudio.mtl.check import check_file

    jobs, problems, notes, sheets = [], [], [], []
    ext = opts.fmt
    files_taken: set[str] = set()  # top-level images: model thumbnails and contact sheets
    folders_taken: set[str] = set()  # per-library folders

    def claim(stem: str, path: str, what: str, taken: set) -> str:
        base = safe_name(stem)
        cand = next_free(base, taken)
        if cand != base:
            notes.append(f"{display_text(path)}: its {what} is written as '{cand}' ('{base}' is taken by "
                         "another input)")
        taken.add(cand.lower())
        return cand

    # model images first: OUTDIR/<stem>.<ext> is theirs; a contact sheet of the same stem gives way
    for path in files:
        if path.lower().endswith(".obj"):
            stem = os.path.splitext(os.path.basename(path))[0]
            jobs.append(Job("model", path, os.path.join(outdir, f"{claim(stem, path, 'image', files_taken)}.{ext}")))
    for path in files:
        if path.lower().endswith(".obj"):
            continue
        stem = os.path.splitext(os.path.basename(path))[0]
        try:
            doc, diags = check_file(path, allow_outside=opts.allow_outside)
        except OSError as e:
            problems.append((path, [f"cannot read the file: {e.strerror or e}"]))
            continue
        errors = [d for d in diags if d.is_error]
        if errors:
            problems.append((path, [d.format(display_text(path)) for d in errors]))
            continue
        if not doc.materials:
            problems.append((path, ["the file defines no material"]))
            continue
        names, collisions = unique_names([m.name for m in doc.materials])
        notes += [f"{display_text(path)}: {c}" for c in collisions]
        folder = os.path.join(outdir, claim(stem, path, "folder", folders_taken))
        first = len(jobs)
        for i, n in enumerate(names):
            jobs.append(Job("material", path, os.path.join(folder, f"{n}.{ext}"), i, want_tile=opts.sheet))
        if opts.sheet:
            sheet = claim(stem, path, "contact sheet", files_taken)
            sheets.append((path, os.path.join(outdir, f"{sheet}.{ext}"), first, len(names),
                           [m.display_name for m in doc.materials]))
    return jobs, problems, notes, sheets


def _claim(counter, n: int, chunk: int):
    """Job indices taken from the shared counter, ``chunk`` at a time, until none are left."""
    while True:
        with counter.get_lock():
            first = counter.value
            counter.value = first + chunk
        if first >= n:
            return
        yield from range(first, min(n, first + chunk))


def _worker_loop(opts: Options, jobs: list, counter, chunk: int, queue) -> None:
    """A worker process: render jobs until the counter runs out, each result sent back by index."""
    _worker_init(opts)
    for i in _claim(counter, len(jobs), chunk):
        queue.put((i, run_job(jobs[i])))
    queue.put((None, os.getpid()))


def _run_jobs(jobs: list, opts: Options, progress, *, worker=_worker_loop) -> list:
    """Run the jobs here and in ``opts.workers - 1`` worker processes that share one job counter:
    this process starts at once (a spawned worker needs about 0.35 s to import and make its GL
    context, as long as 20 model thumbnails), the workers join in when ready.  A worker that dies
    (a driver crash) fails the jobs it had taken; the others go on."""
    import queue as queue_mod

    results: list = [None] * len(jobs)

    def done(i, res):
        results[i] = res
        progress.step(os.path.basename(res.job.out))

    def take(message):  # from a worker: (job index, result), or (None, its pid) when it is done
        nonlocal workers
        j, res = message
        if j is None:
            workers = [w for w in workers if w.pid != res]
        else:
            done(j, res)

    workers = []
    if opts.workers > 1:
        import multiprocessing as mp

        ctx = mp.get_context("spawn")  # a fresh GL context per worker; never fork one
        counter, queue = ctx.Value("q", 0), ctx.Queue()
        chunk = max(1, min(8, len(jobs) // (opts.workers * 8)))
        workers = [ctx.Process(target=worker, args=(opts, jobs, counter, chunk, queue), daemon=True)
                   for _ in range(opts.workers - 1)]
        for w in workers:
            w.start()
    procs = list(workers)
    for i in _claim(counter, len(jobs), chunk) if workers else range(len(jobs)):
        done(i, run_job(jobs[i]))
        while workers:  # results that came in meanwhile: keep the progress bar true
            try:
                take(queue.get_nowait())
            except queue_mod.Empty:
                break
    while workers:
        try:
            take(queue.get(timeout=0.5))
        except queue_mod.Empty:
            if not any(w.is_alive() for w in workers):
                break  # the rest died without a word (their results are all read: the queue is empty)
    for w in procs:  # reap them (they have finished, or died)
        w.join(timeout=5)
    for i, res in enumerate(results):
        if res is None:
            results[i] = Result(jobs[i], False, error="its worker process stopped unexpectedly")
    return results


def run_batch(inputs: list[str], outdir: str, opts: Options, jobs_n: int = 1, *, out=None, err=None) -> int:
    out = out or sys.stdout
    err = err or sys.stderr
    files, missing = expand_inputs(inputs)
    failed = 0
    for m in missing:
        print(f"{display_text(m)}: error: no such file, folder or match", file=err)
        failed += 1
    jobs, problems, notes, sheets = plan(files, outdir, opts)
    for path, msgs in problems:
        for m in msgs:
            print(m if m.startswith(display_text(path)) else f"{display_text(path)}: error: {m}", file=err)
        print(f"{display_text(path)}: skipped", file=err)
        failed += 1
    for n in notes:
        print(f"warning: {n}", file=err)
    os.makedirs(outdir, exist_ok=True)
    progress = Progress(len(jobs), err)
    opts.workers = jobs_n if len(jobs) >= 2 else 1
    interval = sys.getswitchinterval()
    _worker_init(opts)  # this process renders too (and sets what the workers inherit)
    try:
        results = _run_jobs(jobs, opts, progress)
    finally:
        sys.setswitchinterval(interval)  # this process may be the editor's
    progress.close()
    bad_sources = set()
    for res in results:
        where = display_text(res.job.source)
        for w in dict.fromkeys(res.warnings):
            print(f"{where}: warning: {os.path.basename(res.job.out)}: {w}", file=err)
        if not res.ok:
            print(f"{where}{res.where}: error: {res.error} (no {os.path.basename(res.job.out)})", file=err)
            bad_sources.add(res.job.source)
    failed += len(bad_sources)
    for path, sheet_path, first, n, labels in sheets:
        tiles = [results[i].tile for i in range(first, first + n)]
        if any(t is None for t in tiles):
            print(f"{display_text(path)}: error: contact sheet not written (a tile failed)", file=err)
            continue
        write_sheet(sheet_path, contact_sheet(tiles, labels, opts.size, linear=opts.fmt == "exr"))
    ok = sum(r.ok for r in results)
    print(f"{ok} thumbnail(s) written to {outdir}" + (f", {failed} input(s) failed" if failed else ""), file=out)
    return 1 if failed else 0
