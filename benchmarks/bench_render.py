"""Preview frame rate on this machine's OpenGL (llvmpipe in CI), per shader variant.

(a) one directional light, Kd only; (b) four mixed lights with every map.  Each
variant is timed against the all-features program on the same scene, in the
same run, and a uniform-only change is shown to compile nothing.
Goal (issue 3): at least 60 fps for (a) at 512 x 512 on a 2-core machine.

Run: ``python benchmarks/bench_render.py [--size 512] [--frames 60]``
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from mtlstudio import parse  # noqa: E402
from mtlstudio.preview import DEFAULT_LIGHTS, Scene, Settings, parse_light, preview_material  # noqa: E402
from mtlstudio.preview.gpu import GLRenderer  # noqa: E402
from mtlstudio.geometry.meshes import sphere  # noqa: E402
from mtlstudio.preview.textures import TextureLoader  # noqa: E402
from mtlstudio.mtl.resolver import FileResolver  # noqa: E402

EVERY_MAP = b"""newmtl every_map
Ka 0.2 0.2 0.2
Kd 1 1 1
Ks 1 1 1
Ke 0.5 0.5 0.5
Ns 64
d 0.9
map_Ka textures/checker_diffuse.png
map_Kd -s 2 2 textures/checker_diffuse.png
map_Ks textures/stripes_specular.png
map_Ke textures/ring_emissive.png
map_Ns textures/stripes_specular.png
map_d textures/disc_alpha.png
norm textures/bumps_normal.png
illum 2
"""


def time_frames(r, pm, scene, mesh, settings, loader, frames, *, all_features=False, read=False):
    r.render(pm, scene, mesh, settings, loader, all_features=all_features, read=read)  # warm up, compile
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        r.render(pm, scene, mesh, settings, loader, all_features=all_features, read=read)
        with r.ctx:
            r.ctx.finish()  # the GPU work done, not just queued
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--frames", type=int, default=60)
    args = ap.parse_args()
    r = GLRenderer()
    print(f"GL: {r.ctx.info['GL_RENDERER']} ({r.ctx.info['GL_VERSION']}), {args.size}x{args.size}, "
          f"median of {args.frames} frames")
    mesh = sphere()
    samples = os.path.join(ROOT, "samples")
    loader = TextureLoader(FileResolver(samples))
    with tempfile.NamedTemporaryFile("wb", suffix=".mtl", dir=samples, delete=False) as f:
        f.write(EVERY_MAP)
    try:
        every = preview_material(parse(EVERY_MAP).material("every_map"))
    finally:
        os.unlink(f.name)
    kd_only = preview_material(parse(b"newmtl kd\nKd 0.8 0.3 0.2\nillum 1\n").material("kd"))
    mixed = (parse_light("directional:1,1,2"), parse_light("point:2,2,2:1,1,1:1,0.1,0.05"),
             parse_light("spot:0,3,3:0,-1,-1:1,1,1:10,25"), parse_light("point:-2,0,2:0.5,0.5,1"))
    cases = {
        "(a) 1 directional, Kd only": (kd_only, Scene((parse_light("directional:1,1,2"),))),
        "(b) 4 mixed lights, every map": (every, Scene(mixed)),
        "studio rig, Kd only": (kd_only, Scene(DEFAULT_LIGHTS)),
    }
    s = Settings(size=args.size)
    print(f"{'scene':34s} {'variant ms':>10s} {'fps':>7s} {'all-features ms':>16s} {'ratio':>6s} "
          f"{'with readback ms':>17s}")
    for name, (pm, scene) in cases.items():
        t_var = time_frames(r, pm, scene, mesh, s, loader, args.frames)
        t_all = time_frames(r, pm, scene, mesh, s, loader, args.frames, all_features=True)
        t_read = time_frames(r, pm, scene, mesh, s, loader, max(5, args.frames // 4), read=True)
        print(f"{name:34s} {t_var * 1e3:10.2f} {1 / t_var:7.1f} {t_all * 1e3:16.2f} {t_all / t_var:6.2f} "
              f"{t_read * 1e3:17.2f}")
    # a slider: values change, features do not
    before = r.programs.compiles
    for i in range(20):
        pm = kd_only.__class__(kd_only.name, kd_only.Ka, (i / 20, 0.3, 0.2), kd_only.Ks, kd_only.Ke, float(i),
                               kd_only.opacity, kd_only.illum, kd_only.maps)
        r.render(pm, cases["(a) 1 directional, Kd only"][1], mesh, s, loader, read=False)
    print(f"uniform-only changes (20 slider steps): {r.programs.compiles - before} programs compiled "
          f"({len(r.programs)} in the cache)")
    a_fps = 1 / time_frames(r, kd_only, cases["(a) 1 directional, Kd only"][1], mesh, s, loader, args.frames)
    print(f"goal (a) >= 60 fps: {'met' if a_fps >= 60 else 'NOT met'} ({a_fps:.0f} fps)")
    usd_frame_times(r, mesh, args, samples)


def usd_frame_times(r, mesh, args, samples):
    """The UsdPreviewSurface program next to Blinn-Phong, on the same scenes, alternating (ABAB)."""
    import tempfile

    from mtlstudio.preview.surface import SurfaceInputs
    from mtlstudio.usd.look import surface_of_material

    lib = parse(open(os.path.join(samples, "studio.mtl"), "rb").read())
    loader = TextureLoader(FileResolver(samples, allow_outside=True))
    s_bp, s_usd = Settings(size=args.size), Settings(size=args.size, model="usdpreviewsurface")
    print(f"\nUsdPreviewSurface against Blinn-Phong, {args.size}x{args.size}, studio rig, median of {args.frames}:")
    print(f"{'material':34s} {'Blinn-Phong ms':>14s} {'UsdPreviewSurface ms':>21s} {'ratio':>6s}")
    with tempfile.TemporaryDirectory() as scratch:
        for name in ("matte_clay", "glossy_plastic", "checker_wood", "normal_tiles", "pbr_copper"):
            mat = lib.material(name)
            surf = surface_of_material(mat, samples, scratch)
            assert isinstance(surf, SurfaceInputs)
            pm = preview_material(mat)
            bp = usd = float("inf")
            for _ in range(2):  # ABAB
                bp = min(bp, time_frames(r, pm, Scene(DEFAULT_LIGHTS), mesh, s_bp, loader, args.frames))
                usd = min(usd, time_frames(r, surf, Scene(DEFAULT_LIGHTS), mesh, s_usd, loader, args.frames))
            print(f"{name:34s} {bp * 1e3:14.2f} {usd * 1e3:21.2f} {usd / bp:6.2f}")


if __name__ == "__main__":
    main()
