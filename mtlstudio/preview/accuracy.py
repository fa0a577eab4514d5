"""What accuracy costs in time: each preview knob against an analytic ground truth.

The ground truth is a float64 ray-cast of the exact unit sphere, supersampled (8 x 8 per pixel
by default), lit with the preview's own equations (``render/lighting64.py``) under the same lights
and camera.  Each knob is varied on its own from a baseline (Phong shading, the 128 x 64 sphere,
MSAA 4, highp, Blinn-Phong, trilinear filtering); for every setting we measure the median
milliseconds per frame (GPU work finished, read-back included) and the RMSE, maximum error and
PSNR of the displayed image (sRGB over black, clamped) against the ground truth.
"""

from __future__ import annotations

import csv
import math
import os
import statistics
import time
from dataclasses import dataclass, replace

import numpy as np

from mtlstudio.resources import sample_path

from mtlstudio.preview import lighting64 as lg
from mtlstudio.preview.material import MapSlot, PreviewMaterial
from mtlstudio.preview.surface import SurfaceInputs
from mtlstudio.previewsurface import DEFAULTS
from mtlstudio.geometry.meshes import sphere
from mtlstudio.preview.scene import Camera, Scene, Settings, parse_light
from mtlstudio.images import linear_to_srgb, read_image, srgb_to_linear
from mtlstudio.preview.textures import TextureLoader

LIGHTS = (parse_light("directional:1,1,2:1,0.98,0.95:id=0.9:is=1"),
          parse_light("point:-2,1.5,2.5:0.6,0.7,1:0.5,0.1,0.05"))
AMBIENT = (0.08, 0.08, 0.08)
GLOSSY = PreviewMaterial("glossy", Ka=(0.1, 0.1, 0.1), Kd=(0.7, 0.35, 0.2), Ks=(0.6, 0.6, 0.6), Ns=60.0)
TEXTURE = "textures/checker_diffuse.png"
TEXTURED = PreviewMaterial("textured", Ka=(0.1, 0.1, 0.1), Kd=(1.0, 1.0, 1.0), Ks=(0.3, 0.3, 0.3), Ns=30.0,
                           maps={"map_Kd": MapSlot("map_Kd", TEXTURE, True, (6.0, 6.0))})
BASE = Settings(size=256, shading="phong", model="blinn-phong", msaa=4, filtering="trilinear")
TESSELLATION = (8, 16, 32, 64, 128, 256)
BASE_TESSELLATION = 128
COLUMNS = ("knob", "setting", "ms_per_frame", "rmse", "max_err", "psnr_db", "rmse_interior", "rmse_silhouette")


# -- the ground truth -------------------------------------------------------------------------
def _bilinear(px, uv):
    h, w = px.shape[:2]
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    x0, y0 = x0.astype(np.int64) % w, y0.astype(np.int64) % h
    x1, y1 = (x0 + 1) % w, (y0 + 1) % h
    return (px[y0, x0] * (1 - fx) + px[y0, x1] * fx) * (1 - fy) + (px[y1, x0] * (1 - fx) + px[y1, x1] * fx) * fy


#: the UsdPreviewSurface knobs' material: a glossy dielectric with a clearcoat
GLOSSY_SURFACE = SurfaceInputs("glossy (UsdPreviewSurface)", {**DEFAULTS, "diffuseColor": (0.7, 0.35, 0.2),
                                                              "roughness": 0.35, "clearcoat": 0.5,
                                                              "clearcoatRoughness": 0.1})


def _surface_color(surf: SurfaceInputs, P, N, V, scene: Scene):
    """usdsurface.frag's colour in float64 (``surface64.shade``), for the ground truth."""
    from mtlstudio.preview import surface64 as s64

    v = surf.value
    return s64.shade(P, N, V, scene.lights, scene.ambient, emissive=v("emissiveColor"),
                     diffuse=np.asarray(v("diffuseColor")), specular=np.asarray(v("specularColor")),
                     metallic=v("metallic"), roughness=v("roughness"), clearcoat=v("clearcoat"),
                     clearcoat_roughness=v("clearcoatRoughness"), ior=v("ior"), occlusion=v("occlusion"),
                     specular_workflow=v("useSpecularWorkflow") == 1)


def ground_truth(mat, scene: Scene, size: int, ss: int = 8, *, texture=None,
                 model: str = "blinn-phong") -> np.ndarray:
    """Premultiplied linear RGBA of the exact unit sphere, ``ss`` x ``ss`` samples per pixel.

    ``texture`` is the sRGB-decoded float RGBA of map_Kd (rows bottom-up, as the renderers hold
    it), sampled bilinearly at every sample: the average over the pixel is the ideal filtered
    texture the knobs are compared with.
    """
    cam = scene.camera
    eye = np.asarray(cam.position, np.float64)
    f = np.asarray(cam.target, np.float64) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, [0.0, 1.0, 0.0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    t = math.tan(math.radians(cam.fov_deg) / 2)
    out = np.zeros((size, size, 4))
    offs = (np.arange(ss) + 0.5) / ss
    for row in range(0, size, 16):  # bands of rows keep memory small
        rows = np.arange(row, min(size, row + 16))
        j = rows[:, None, None, None] + offs[None, None, :, None]
        i = np.arange(size)[None, :, None, None] + offs[None, None, None, :]
        x = (i / size * 2 - 1) * t
        y = (1 - j / size * 2) * t
        x, y = np.broadcast_arrays(x, y)
        d = f + x[..., None] * s + y[..., None] * u
        d /= np.linalg.norm(d, axis=-1, keepdims=True)
        b = d @ eye
        disc = b * b - (eye @ eye - 1.0)
        hit = disc > 0
        tt = -b - np.sqrt(np.where(hit, disc, 0.0))
        P = eye + tt[..., None] * d
        N = P / np.linalg.norm(P, axis=-1, keepdims=True)
        V = -d
        if isinstance(mat, SurfaceInputs):  # the UsdPreviewSurface BRDF
            col = np.where(hit[..., None], _surface_color(mat, P, N, V, scene), 0.0)
            out[rows, :, :3] = col.mean(axis=(2, 3))
            out[rows, :, 3] = hit.mean(axis=(2, 3))
            continue
        Kd = np.broadcast_to(np.asarray(mat.Kd, np.float64), P.shape).copy()
        if texture is not None:
            slot = mat.maps["map_Kd"]
            phi = np.arctan2(N[..., 0], N[..., 2])
            uv = np.stack([(phi + np.pi) / (2 * np.pi), 1.0 - np.arccos(np.clip(N[..., 1], -1, 1)) / np.pi], -1)
            Kd *= _bilinear(texture, uv * np.asarray(slot.scale) + np.asarray(slot.offset))[..., :3]
        diffuse, spec = lg.accumulate_lights(P, N, V, mat.Ns, scene.lights, model=model)
        col = (np.asarray(mat.Ke) + np.asarray(mat.Ka) * np.asarray(scene.ambient) + Kd * diffuse
               + np.asarray(mat.Ks) * spec)
        col = np.where(hit[..., None], col, 0.0)
        out[rows, :, :3] = col.mean(axis=(2, 3))
        out[rows, :, 3] = hit.mean(axis=(2, 3))
    return out


# -- metrics ----------------------------------------------------------------------------------
def display(img: np.ndarray) -> np.ndarray:
    """What a person sees: the premultiplied image over black, clamped, sRGB-encoded, in [0, 1]."""
    return linear_to_srgb(np.asarray(img, np.float64)[..., :3])


def errors(img, truth, mask=None) -> tuple[float, float, float]:
    """(RMSE, max error, PSNR in dB) of the displayed images, optionally over ``mask`` pixels."""
    d = display(img) - display(truth)
    if mask is not None:
        d = d[mask]
    rmse = float(np.sqrt(np.mean(d * d)))
    return rmse, float(np.abs(d).max()), (float("inf") if rmse == 0 else 20 * math.log10(1.0 / rmse))


def silhouette_band(truth: np.ndarray, width: int = 2) -> np.ndarray:
    """Pixels within ``width`` of the sphere's edge (where coverage is fractional or changes)."""
    a = truth[..., 3]
    edge = (a > 0) & (a < 1)
    band = edge.copy()
    for _ in range(width):
        grown = band.copy()
        grown[1:] |= band[:-1]
        grown[:-1] |= band[1:]
        grown[:, 1:] |= band[:, :-1]
        grown[:, :-1] |= band[:, 1:]
        band = grown
    return band


# -- running the knobs ----------------------------------------------------------------------------
@dataclass
class Row:
    knob: str
    setting: str
    ms_per_frame: float
    rmse: float
    max_err: float
    psnr_db: float
    rmse_interior: float = 0.0  # away from the silhouette: shading, tessellation, precision, filtering
    rmse_silhouette: float = 0.0  # the band around the edge: antialiasing
    image: np.ndarray | None = None


def _time(fn, frames: int):
    img = fn()  # warm-up: compiles, uploads
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        img = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e3, img


def _supersampled(gpu, mat, scene, mesh, settings, textures, samples):
    """``samples`` per pixel where MSAA offers fewer: 2 x 2 supersampling of MSAA samples / 4."""
    if samples <= gpu.ctx.max_samples:
        return gpu.render(mat, scene, mesh, replace(settings, msaa=samples), textures)
    big = gpu.render(mat, scene, mesh, replace(settings, size=settings.size * 2, msaa=max(1, samples // 4)),
                     textures)
    n = settings.size
    return big.reshape(n, 2, n, 2, 4).mean(axis=(1, 3))


def _samples_dir() -> str:
    return sample_path()


def texture_truth(scene: Scene, size: int, ss: int, samples_dir: str) -> np.ndarray:
    image = read_image(os.path.join(samples_dir, TEXTURE))
    tex = np.asarray(image.pixels, np.float64) / 255.0
    tex = np.concatenate([srgb_to_linear(tex[..., :3]), tex[..., 3:]], axis=-1)
    return ground_truth(TEXTURED, scene, size, ss, texture=tex)


def run(size: int = 256, *, quick: bool = False, ss: int = 8, frames: int | None = None, knobs=None,
        samples_dir: str | None = None, log=None) -> tuple[list[Row], dict]:
    """Measure every knob: the rows (coarsest setting first within each knob) and the ground truths
    (``"default"``, and ``"filtering"`` for the textured material)."""
    from mtlstudio.mtl import resolver
    from mtlstudio.preview.pipeline import shared_gpu_renderer
    from mtlstudio.preview.reference import ReferenceRenderer

    frames = frames or (5 if quick else 15)
    gpu = shared_gpu_renderer()
    scene = Scene(LIGHTS, AMBIENT, Camera())
    base = replace(BASE, size=size)
    samples_dir = samples_dir or _samples_dir()
    textures = TextureLoader(resolver.FileResolver(samples_dir))
    meshes = {n: sphere(n, n // 2) for n in TESSELLATION}
    base_mesh = meshes[BASE_TESSELLATION]
    truth = ground_truth(GLOSSY, scene, size, ss)
    truths = {"default": truth}
    rows: list[Row] = []
    from mtlstudio.preview.accuracy_env import KNOBS as ENV_KNOBS
    from mtlstudio.preview.accuracy_env import environment_knobs

    wanted = set(knobs or ("shading", "tessellation", "msaa", "precision", "specular", "filtering",
                           "usd tessellation", "usd precision", *ENV_KNOBS))

    band = silhouette_band(truth)
    interior = (truth[..., 3] == 1.0) & ~band

    def add(knob, setting, fn, gt=truth):
        ms, img = _time(fn, frames)
        rows.append(Row(knob, setting, ms, *errors(img, gt), errors(img, gt, interior)[0], errors(img, gt, band)[0],
                        image=img))
        if log:
            log(f"{knob:13s} {setting:28s} {ms:8.2f} ms  RMSE {rows[-1].rmse:.5f}  PSNR {rows[-1].psnr_db:6.2f} dB")

    if "shading" in wanted:
        for shading in ("flat", "gouraud", "phong"):
            add("shading", shading, lambda s=shading: gpu.render(GLOSSY, scene, base_mesh, replace(base, shading=s)))
    if "tessellation" in wanted:
        for n in TESSELLATION:
            add("tessellation", f"{n}x{n // 2}", lambda m=meshes[n]: gpu.render(GLOSSY, scene, m, base))
    if "msaa" in wanted:
        for samples in (1, 2, 4, 8):
            label = f"{samples}" + ("" if samples <= gpu.ctx.max_samples else f" (2x2 supersampling x {samples // 4})")
            add("msaa", label, lambda k=samples: _supersampled(gpu, GLOSSY, scene, base_mesh, base, None, k))
        msaa_rows = [r for r in rows if r.knob == "msaa"]
        if np.allclose(msaa_rows[1].image, msaa_rows[2].image, atol=1e-6):
            msaa_rows[1].setting = "2 (the driver renders 4)"  # llvmpipe offers only 1 or 4 samples
    if "precision" in wanted:
        add("precision", "mediump (not honoured here)",
            lambda: gpu.render(GLOSSY, scene, base_mesh, replace(base, precision="mediump")))
        add("precision", "highp (float32)", lambda: gpu.render(GLOSSY, scene, base_mesh, base))
        ref = ReferenceRenderer()
        add("precision", "float64 reference (numpy)", lambda: ref.render(GLOSSY, scene, base_mesh, base))
    if "specular" in wanted:
        phong_same = replace(GLOSSY, Ns=GLOSSY.Ns)
        phong_matched = replace(GLOSSY, Ns=GLOSSY.Ns / 4)
        add("specular", f"phong, Ns {GLOSSY.Ns:g} (unmatched)",
            lambda: gpu.render(phong_same, scene, base_mesh, replace(base, model="phong")))
        add("specular", f"phong, Ns {GLOSSY.Ns / 4:g} (matched)",
            lambda: gpu.render(phong_matched, scene, base_mesh, replace(base, model="phong")))
        add("specular", f"blinn-phong, Ns {GLOSSY.Ns:g}", lambda: gpu.render(GLOSSY, scene, base_mesh, base))
    if "filtering" in wanted:
        tex_truth = truths["filtering"] = texture_truth(scene, size, ss, samples_dir)
        for filtering in ("nearest", "bilinear", "trilinear"):
            add("filtering", filtering, lambda fl=filtering: gpu.render(TEXTURED, scene, base_mesh,
                                                                        replace(base, filtering=fl), textures),
                gt=tex_truth)
    if wanted & {"usd tessellation", "usd precision"}:
        _usd_knobs(gpu, scene, base, meshes, wanted, truths, size, ss, add)
    if wanted & set(ENV_KNOBS):
        environment_knobs(gpu, base, base_mesh, wanted, truths, add, log)
    return rows, truths


def _usd_knobs(gpu, scene, base, meshes, wanted, truths, size, ss, add):
    """The UsdPreviewSurface program's knobs, against a float64 ground truth of the same BRDF."""
    from mtlstudio.preview.reference import ReferenceRenderer

    usd = replace(base, model="usdpreviewsurface")
    gt = truths["usd"] = ground_truth(GLOSSY_SURFACE, scene, size, ss)
    if "usd tessellation" in wanted:
        for n in TESSELLATION:
            add("usd tessellation", f"{n}x{n // 2}", lambda m=meshes[n]: gpu.render(GLOSSY_SURFACE, scene, m, usd),
                gt=gt)
    if "usd precision" in wanted:
        mesh = meshes[BASE_TESSELLATION]
        add("usd precision", "mediump (not honoured here)",
            lambda: gpu.render(GLOSSY_SURFACE, scene, mesh, replace(usd, precision="mediump")), gt=gt)
        add("usd precision", "highp (float32)", lambda: gpu.render(GLOSSY_SURFACE, scene, mesh, usd), gt=gt)
        ref = ReferenceRenderer()
        add("usd precision", "float64 reference (numpy)", lambda: ref.render(GLOSSY_SURFACE, scene, mesh, usd),
            gt=gt)


# -- the report ---------------------------------------------------------------------------------
def pareto(rows: list[Row]) -> list[Row]:
    """The settings no other setting beats in both time and error, fastest first."""
    best = []
    for r in sorted(rows, key=lambda r: (r.ms_per_frame, r.rmse)):
        if not best or r.rmse < best[-1].rmse:
            best.append(r)
    return best


def write_csv(rows, path):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for r in rows:
            w.writerow([r.knob, r.setting, f"{r.ms_per_frame:.3f}", f"{r.rmse:.6f}", f"{r.max_err:.6f}",
                        "inf" if math.isinf(r.psnr_db) else f"{r.psnr_db:.2f}", f"{r.rmse_interior:.6f}",
                        f"{r.rmse_silhouette:.6f}"])


def write_markdown(rows, path, size, ss):
    front = {(r.knob, r.setting) for r in pareto(rows)}
    lines = [f"# Accuracy against time ({size} x {size}, ground truth {ss} x {ss} supersampled)", "",
             "| knob | setting | ms per frame | RMSE | max error | PSNR (dB) | RMSE interior | RMSE silhouette "
             "| Pareto |",
             "|---|---|---:|---:|---:|---:|---:|---:|:---:|"]
    for r in rows:
        lines.append(f"| {r.knob} | {r.setting} | {r.ms_per_frame:.2f} | {r.rmse:.5f} | {r.max_err:.4f} | "
                     f"{r.psnr_db:.2f} | {r.rmse_interior:.5f} | {r.rmse_silhouette:.5f} | "
                     f"{'✓' if (r.knob, r.setting) in front else ''} |")
    lines += ["", "Errors are of the displayed image (sRGB over black, clamped, in [0, 1]); PSNR = "
              "20 log10(1 / RMSE). *Interior* is the sphere away from its edge, *silhouette* a 2-pixel band "
              "around it. Milliseconds are the median per frame, GPU work finished and the image read "
              "back. ✓ marks the Pareto front: no other setting is both faster and more accurate."]
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def plot_error_vs_time(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    knobs = list(dict.fromkeys(r.knob for r in rows))
    for k in knobs:
        rs = [r for r in rows if r.knob == k]
        ax.plot([r.ms_per_frame for r in rs], [r.rmse for r in rs], "o-", label=k, alpha=0.8)
        for r in rs:
            ax.annotate(r.setting.split(" (")[0], (r.ms_per_frame, r.rmse), fontsize=6, xytext=(3, 3),
                        textcoords="offset points")
    front = pareto(rows)
    ax.plot([r.ms_per_frame for r in front], [r.rmse for r in front], "k--", lw=1.5, label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("milliseconds per frame (median, read-back included)")
    ax.set_ylabel("RMSE against the ground truth (displayed image)")
    ax.set_title("What accuracy costs in time")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def plot_crops(rows, truths, path, size):
    """For each knob: the ground truth, and the error (x8) of its coarsest and finest settings, cropped."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    knobs = list(dict.fromkeys(r.knob for r in rows))
    fig, axes = plt.subplots(len(knobs), 3, figsize=(7.5, 2.5 * len(knobs)), dpi=100)
    axes = np.atleast_2d(axes)
    y0, y1, x0, x1 = size // 8, size // 2, size // 2, size * 7 // 8  # the upper right: highlight and edge
    for i, k in enumerate(knobs):
        rs = [r for r in rows if r.knob == k]
        truth = truths.get(k, truths["default"])
        panels = [("ground truth", display(truth))]
        for r in (rs[0], rs[-1]):
            panels.append((f"{r.setting.split(' (')[0]}: error x8", np.clip(np.abs(display(r.image)
                                                                                   - display(truth)) * 8, 0, 1)))
        for j, (title, img) in enumerate(panels):
            axes[i, j].imshow(img[y0:y1, x0:x1], interpolation="nearest")
            axes[i, j].set_title(f"{k}: {title}" if j == 0 else title, fontsize=8)
            axes[i, j].axis("off")
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)


def write_report(outdir: str, size: int = 256, *, quick: bool = False, ss: int = 8, log=None) -> list[Row]:
    os.makedirs(outdir, exist_ok=True)
    rows, truths = run(size, quick=quick, ss=ss, log=log)
    write_csv(rows, os.path.join(outdir, "accuracy.csv"))
    write_markdown(rows, os.path.join(outdir, "accuracy.md"), size, ss)
    plot_error_vs_time(rows, os.path.join(outdir, "error_vs_time.png"))
    plot_crops(rows, truths, os.path.join(outdir, "error_crops.png"), size)
    return rows
