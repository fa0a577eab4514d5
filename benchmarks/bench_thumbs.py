"""Thumbnail speed: model thumbnails against f3d, and material spheres per second.

* Model thumbnails of the corpus OBJ files at 256 x 256, in one process each, side by side with
  f3d 4.0 (``pip install f3d``; offscreen EGL, its engine reused across the batch). Goal: at
  least 3x faster than f3d per model thumbnail.
* USD asset thumbnails: each corpus OBJ's own usdz against the OBJ (the same picture), in one
  worker.  Goal: at most 2x the OBJ's time.
* Material-sphere thumbnails at 256 x 256 through the real batch path (``thumbs.run_batch``, PNG
  files written), one worker per core.  Goal: at least 100 thumbnails per second on 2 cores.

Run: ``python benchmarks/bench_thumbs.py [--materials 400] [--corpus ../shared/corpus]``
"""

from __future__ import annotations

import argparse
import glob
import io
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio.batch import jobs as batch_jobs  # noqa: E402
from mtlstudio.batch import thumbs  # noqa: E402
from mtlstudio.options import ThumbnailOptions  # noqa: E402


def _f3d_engine(size):
    try:
        import f3d
    except ImportError:
        print("f3d is not installed (pip install f3d==4.0.0): no baseline")
        return None
    f3d.Log.set_verbose_level(f3d.Log.VerboseLevel.QUIET)
    f3d.Engine.autoload_plugins()
    eng = f3d.Engine.create_egl()
    eng.window.size = (size, size)
    return eng


def bench_models(objs, size, repeat):
    """Median time per model thumbnail, ours and f3d's, measured in alternation (model by model,
    round by round) so that a machine getting faster or slower during the run favours neither."""
    opts = ThumbnailOptions(size=size)
    batch_jobs.worker_init(opts)
    eng = _f3d_engine(size)
    ours = {p: [] for p in objs}
    theirs = {p: [] for p in objs}
    with tempfile.TemporaryDirectory() as tmp:
        def run_ours(path):
            batch_jobs.reset_caches()  # each model as if first met in the batch: textures read again
            t = time.perf_counter()
            res = batch_jobs.run_job(batch_jobs.Job("model", path, os.path.join(tmp, "ours.png")))
            dt = time.perf_counter() - t
            assert res.ok, res.error
            return dt

        def run_theirs(path):
            t = time.perf_counter()
            eng.scene.clear()
            eng.scene.add(path)
            eng.window.render_to_image().save(os.path.join(tmp, "f3d.png"))
            return time.perf_counter() - t

        for path in objs:  # warm-up: contexts, programs, plugins
            run_ours(path)
            if eng:
                run_theirs(path)
        for _ in range(repeat):
            for path in objs:
                ours[path].append(run_ours(path))
                if eng:
                    theirs[path].append(run_theirs(path))
    med = {p: statistics.median(ts) for p, ts in ours.items()}
    return med, ({p: statistics.median(ts) for p, ts in theirs.items()} if eng else None)


def bench_usd_assets(objs, size, repeat):
    """Median time per thumbnail of each OBJ and of its own usdz (``convert --format usdz``), in
    one worker (usd-core started once, as a batch worker starts it), alternating OBJ, usdz, OBJ,
    usdz...; both with ``--model usdpreviewsurface`` (the same picture: tests/test_usd_assets.py)."""
    opts = ThumbnailOptions(size=size, model="usdpreviewsurface")
    batch_jobs.worker_init(opts)
    times: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        pairs = []
        for i, obj in enumerate(objs):
            out = os.path.join(tmp, str(i))
            subprocess.run([sys.executable, "-m", "mtlstudio", "convert", obj, "--format", "usdz", "-o", out],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            pairs.append((obj, os.path.join(out, os.path.splitext(os.path.basename(obj))[0] + ".usdz")))

        def run(path):
            batch_jobs.reset_caches()
            t = time.perf_counter()
            res = batch_jobs.run_job(batch_jobs.Job("model", path, os.path.join(tmp, "x.png")))
            assert res.ok, res.error
            return time.perf_counter() - t

        for obj, usdz in pairs:  # warm-up: programs, usd-core's plugins
            run(obj), run(usdz)
        for _ in range(repeat):
            for obj, usdz in pairs:
                times.setdefault(obj, []).append(run(obj))
                times.setdefault(usdz, []).append(run(usdz))
    return [(obj, statistics.median(times[obj]), statistics.median(times[usdz])) for obj, usdz in pairs]


def bench_batch(objs, size, copies, jobs):
    """A batch of ``copies`` copies of every corpus model (each copy in its own folder, so nothing is
    shared between them): the wall time of ``thumbs.run_batch`` with ``jobs`` workers (worker start
    included), and of f3d rendering the same files one after the other; seconds per thumbnail."""
    eng = _f3d_engine(size)
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for k in range(copies):
            for i, obj in enumerate(objs):
                folder = os.path.join(tmp, "in", f"{k:02d}_{i:02d}")
                shutil.copytree(os.path.dirname(obj), folder)
                paths.append(os.path.join(folder, os.path.basename(obj)))
        t = time.perf_counter()
        code = thumbs.run_batch(paths, os.path.join(tmp, "out"), ThumbnailOptions(size=size), jobs,
                                progress_stream=open(os.devnull, "w")).status
        ours = (time.perf_counter() - t) / len(paths)
        assert code == 0 or all(os.path.exists(os.path.join(tmp, "out", os.path.splitext(os.path.basename(p))[0]
                                                            + ".png")) for p in paths[:1]), code
        theirs = None
        if eng:
            eng.scene.add(objs[0])  # warm
            eng.window.render_to_image()
            t = time.perf_counter()
            for p in paths:
                eng.scene.clear()
                eng.scene.add(p)
                eng.window.render_to_image().save(os.path.join(tmp, "f3d.png"))
            theirs = (time.perf_counter() - t) / len(paths)
    return ours, theirs, len(paths)


def bench_materials(n, size, jobs):
    lib = io.StringIO()
    with open(os.path.join(ROOT, "samples", "studio.mtl"), encoding="utf-8") as f:
        sample = f.read()
    lib.write(sample)
    for i in range(n - 12):
        lib.write(f"\nnewmtl gen_{i:05d}\nKa 0.05 0.05 0.05\nKd {(i % 7) / 7:.3f} {(i % 5) / 5:.3f} 0.4\n"
                  f"Ks 0.5 0.5 0.5\nNs {8 + i % 300}\nillum 2\n")
        if i % 3 == 0:
            lib.write("map_Kd textures/checker_diffuse.png\n")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(ROOT, "samples", ".bench_library.mtl")
        with open(path, "w", encoding="utf-8") as f:
            f.write(lib.getvalue())
        try:
            t = time.perf_counter()
            code = thumbs.run_batch([path], os.path.join(tmp, "out"), ThumbnailOptions(size=size), jobs,
                                    progress_stream=open(os.devnull, "w")).status
            dt = time.perf_counter() - t
            written = len(glob.glob(os.path.join(tmp, "out", "*", "*.png")))
        finally:
            os.unlink(path)
    assert code == 0 and written == n, (code, written)
    return n / dt, dt


def bench_environment(n: int = 100, size: int = 128, repeat: int = 3) -> dict:
    """Whole ``thumbs`` commands over ``n`` materials (a quarter of them illum 3, so that Blinn-Phong
    reflects too) with ``--env studio`` and ``--env none``, alternating, best of ``repeat``; per
    model.  The prefiltered studio is on disk after the first run (a batch's workers and later runs
    read it: that is the cost measured)."""
    lib = io.StringIO()
    with open(os.path.join(ROOT, "samples", "studio.mtl"), encoding="utf-8") as f:
        lib.write(f.read())
    for i in range(n - 12):
        lib.write(f"\nnewmtl gen_{i:05d}\nKa 0.05 0.05 0.05\nKd {(i % 7) / 7:.3f} {(i % 5) / 5:.3f} 0.4\n"
                  f"Ks 0.5 0.5 0.5\nNs {8 + i % 300}\nillum {3 if i % 4 == 0 else 2}\n")
        if i % 3 == 0:
            lib.write("map_Kd textures/checker_diffuse.png\n")
    path = os.path.join(ROOT, "samples", ".bench_env_library.mtl")
    with open(path, "w", encoding="utf-8") as f:
        f.write(lib.getvalue())
    best: dict = {}
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for _ in range(repeat + 1):  # (the first round warms the cache and is not counted)
                for model in ("blinn-phong", "usdpreviewsurface"):
                    for env in ("studio", "none"):
                        out = os.path.join(tmp, f"{model}-{env}")
                        shutil.rmtree(out, ignore_errors=True)
                        t = time.perf_counter()
                        subprocess.run([sys.executable, "-m", "mtlstudio", "thumbs", path, "-o", out, "--size",
                                        str(size), "--env", env, "--model", model], check=True,
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                        dt = time.perf_counter() - t
                        if _ > 0:
                            best[model, env] = min(best.get((model, env), dt), dt)
    finally:
        os.unlink(path)
    return best


def bench_sheet(n: int, size: int, repeat: int) -> tuple[float, float]:
    """``(seconds without --sheet, seconds with it)``: ``mtlstudio thumbs`` of an ``n``-material
    library at ``size`` pixels, one process, whole command, alternating, best of ``repeat``."""
    with tempfile.TemporaryDirectory() as tmp:
        lib = os.path.join(tmp, "lib.mtl")
        with open(lib, "w", encoding="utf-8") as f:
            for i in range(n):
                f.write(f"newmtl material_with_a_long_exporter_name_{i:05d}\nKd {(i % 7) / 7:.3f} 0.5 0.4\n"
                        f"Ks 0.5 0.5 0.5\nNs {8 + i % 300}\nillum 2\n")
        best = {False: float("inf"), True: float("inf")}
        for _ in range(repeat):
            for sheet in (False, True):
                out = os.path.join(tmp, "out")
                shutil.rmtree(out, ignore_errors=True)
                cmd = [sys.executable, "-m", "mtlstudio", "thumbs", lib, "-o", out, "--size", str(size), "--jobs", "1"]
                t = time.perf_counter()
                subprocess.run(cmd + (["--sheet"] if sheet else []), capture_output=True, check=True)
                best[sheet] = min(best[sheet], time.perf_counter() - t)
    return best[False], best[True]


_LARGE = """
import sys, time
import OpenImageIO as oiio
from mtlstudio.cli import main
t = time.perf_counter()
if sys.argv[1] == "decode":  # (else a thumbnail of the library sys.argv[3])
    inp = oiio.ImageInput.open(sys.argv[2]); inp.read_image(0, 0, 0, 4, oiio.UINT8); inp.close()
else:
    assert main(["thumbs", sys.argv[3], "-o", sys.argv[4], "--size", "128", "--jobs", "1"]) == 0
# (the high-water mark of this process's own memory: ru_maxrss would carry the parent's over from fork)
hwm = next(int(ln.split()[1]) for ln in open("/proc/self/status") if ln.startswith("VmHWM:"))
print(time.perf_counter() - t, hwm / 1024)
"""


def bench_large_texture(n: int = 8192, repeat: int = 3) -> tuple[float, float, float, float]:
    """A 128-pixel thumbnail of a material whose map_Kd is an n x n PNG, against OpenImageIO decoding
    that file (each in a fresh process, alternating, best of ``repeat``): ``(thumb s, decode s,
    thumb peak MB, decode peak MB)``."""
    import numpy as np

    from mtlstudio.images import write_png8

    with tempfile.TemporaryDirectory() as tmp:
        y, x = np.mgrid[0:n, 0:n]
        px = np.empty((n, n, 4), np.uint8)
        px[..., 0], px[..., 1], px[..., 2], px[..., 3] = x * 255 // n, y * 255 // n, (x ^ y) & 255, 255
        png = os.path.join(tmp, "big.png")
        write_png8(png, px)
        del px, x, y
        write_png8(os.path.join(tmp, "small.png"), np.full((64, 64, 4), 200, np.uint8))
        libs = {}
        for what, tex in (("thumb", "big.png"), ("small", "small.png")):
            libs[what] = os.path.join(tmp, f"{what}.mtl")
            with open(libs[what], "w") as f:
                f.write(f"newmtl m\nKd 1 1 1\nmap_Kd {tex}\n")
        best = {"thumb": (1e9, 0.0), "decode": (1e9, 0.0), "small": (1e9, 0.0)}
        for k in range(repeat):
            for what in ("thumb", "decode", "small"):
                r = subprocess.run([sys.executable, "-c", _LARGE, what, png, libs.get(what, ""),
                                    os.path.join(tmp, f"o{what}{k}")], capture_output=True, text=True, check=True)
                t, mb = map(float, r.stdout.split()[-2:])
                best[what] = min(best[what], (t, mb))
    # the texture's share of the peak: over the same thumbnail with a 64 x 64 texture (the GL context
    # and libraries alone are ~150 MB of any thumbnail process here)
    return best["thumb"][0], best["decode"][0], best["thumb"][1] - best["small"][1], best["decode"][1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=os.path.join(os.path.dirname(ROOT), "shared", "corpus"))
    ap.add_argument("--materials", type=int, default=400)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--copies", type=int, default=6, help="copies of each model in the batch measurement")
    args = ap.parse_args()
    objs = sorted(glob.glob(os.path.join(args.corpus, "**", "*.obj"), recursive=True))
    if objs:
        ours, theirs = bench_models(objs, args.size, args.repeat)
        print(f"model thumbnails at {args.size}x{args.size}, median of {args.repeat} (alternating), in-process batch:")
        print(f"{'model':30s} {'mtlstudio ms':>12s} {'f3d ms':>9s} {'speed-up':>9s}")
        for p in objs:
            o = ours[p] * 1e3
            if theirs:
                f = theirs[p] * 1e3
                print(f"{os.path.basename(p):30s} {o:12.1f} {f:9.1f} {f / o:8.1f}x")
            else:
                print(f"{os.path.basename(p):30s} {o:12.1f}")
        if theirs:
            tot_o, tot_f = sum(ours.values()), sum(theirs.values())
            worst = min(theirs[p] / ours[p] for p in objs)
            print(f"total: mtlstudio {tot_o * 1e3:.0f} ms, f3d {tot_f * 1e3:.0f} ms: {tot_f / tot_o:.1f}x faster "
                  f"(worst model {worst:.1f}x; goal >= 3x: {'met' if worst >= 3 else 'NOT met'})")
        jobs = os.cpu_count() or 1
        ours_b, theirs_b, n = bench_batch(objs, args.size, args.copies, jobs)
        line = (f"batch of {n} models ({args.copies} copies of each, own folders), --jobs {jobs}, workers' start "
                f"included: mtlstudio {ours_b * 1e3:.1f} ms per thumbnail")
        if theirs_b:
            line += (f", f3d {theirs_b * 1e3:.1f} ms: {theirs_b / ours_b:.1f}x faster "
                     f"(goal >= 3x: {'met' if theirs_b / ours_b >= 3 else 'NOT met'})")
        print(line)
        rows = bench_usd_assets(objs, args.size, args.repeat)
        print(f"USD asset thumbnails: each OBJ and its own usdz at {args.size}x{args.size}, --model usdpreviewsurface, "
              f"median of {args.repeat} (alternating), one worker:")
        for obj, t_obj, t_usd in rows:
            print(f"{os.path.basename(obj):30s} OBJ {t_obj * 1e3:7.1f} ms  usdz {t_usd * 1e3:7.1f} ms  "
                  f"{t_usd / t_obj:5.2f}x")
        worst = max(t_usd / t_obj for _, t_obj, t_usd in rows)
        total = sum(r[2] for r in rows) / sum(r[1] for r in rows)
        print(f"usdz / OBJ: {total:.2f}x in total, worst {worst:.2f}x (goal <= 2x: {'met' if worst <= 2 else 'NOT met'})")
    else:
        sys.exit(f"no OBJ files under {args.corpus}: give --corpus (the shared corpus is ../shared/corpus)")
    thumb, decode, thumb_mb, decode_mb = bench_large_texture()
    print(f"128-px thumbnail (whole process) of a material with an 8192x8192 PNG: {thumb:.2f} s, the texture's share "
          f"of its peak {thumb_mb:+.0f} MB; decoding the file alone {decode:.2f} s, {decode_mb:.0f} MB peak: "
          f"{thumb / decode:.2f}x (goal <= 1.3x and <= 150 MB: "
          f"{'met' if thumb / decode <= 1.3 and thumb_mb <= 150 else 'NOT met'})")
    env = bench_environment()
    for model in ("blinn-phong", "usdpreviewsurface"):
        on, off = env[model, "studio"], env[model, "none"]
        print(f"thumbs of 100 materials at 128x128, --model {model}, whole command, best of 3 (alternating): "
              f"--env studio {on:.2f} s, --env none {off:.2f} s: {on / off:.2f}x "
              f"(goal <= 1.3x: {'met' if on / off <= 1.3 else 'NOT met'})")
    plain, with_sheet = bench_sheet(150, 128, 3)
    extra = with_sheet / plain - 1
    print(f"150 materials at 128x128, one process, whole command: {plain:.2f} s, with --sheet {with_sheet:.2f} s: "
          f"+{extra * 100:.0f}% (goal <= 30%: {'met' if extra <= 0.30 else 'NOT met'})")
    cores = os.cpu_count() or 1
    rates = {1: [], cores: [], None: []}
    for _ in range(2):  # alternating: --jobs 1, --jobs <cores>, the default
        for jobs in rates:
            rates[jobs].append(bench_materials(args.materials, args.size, jobs)[0])
    for jobs, rs in rates.items():
        label = f"--jobs {jobs}" if jobs else "default --jobs"
        print(f"material spheres, {args.materials} at {args.size}x{args.size}, PNG written, {label}: {max(rs):.0f}/s"
              + (f" (goal >= 100/s: {'met' if max(rs) >= 100 else 'NOT met'})" if jobs == cores else ""))
    ratio = max(rates[None]) / max(rates[1])
    print(f"default / --jobs 1 throughput: {ratio:.2f}x (goal >= 1: {'met' if ratio >= 0.95 else 'NOT met'}, "
          "5% noise allowed)")


if __name__ == "__main__":
    main()
