"""Environment light: the studio environment and files, the split sum on the GPU against the
Monte-Carlo ground truth (white furnace, metals, roughness 0 and 1, grazing angles, a single bright
texel, broken texels, rotation), MTL reflection maps and illum 3/5, backgrounds, and the options."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gl_helpers import gpu
from helpers import STUDIO
from mtlstudio.cli import main
from mtlstudio.geometry.model import get_mesh
from mtlstudio.images import read_image, write_image
from mtlstudio.preview import environment as E
from mtlstudio.preview import environment64 as env64
from mtlstudio.preview import prefilter as P
from mtlstudio.preview.pipeline import render_surface
from mtlstudio.preview.reference import ReferenceRenderer
from mtlstudio.preview.scene import DEFAULT_LIGHTS, Camera, Scene, Settings
from mtlstudio.preview.surface import SurfaceInputs
from mtlstudio.previewsurface import DEFAULTS

SPHERE = get_mesh("sphere")
USD = Settings(size=40, model="usdpreviewsurface")


def surface(**values) -> SurfaceInputs:
    v = dict(DEFAULTS)
    v.update(values)
    return SurfaceInputs("s", v)


WHITE = surface(diffuseColor=(1.0, 1.0, 1.0), useSpecularWorkflow=1, specularColor=(0.0, 0.0, 0.0))


def both(surf, env, lights=(), settings=USD):
    """(GPU image, float64 reference image, pixels both cover) under ``env`` alone."""
    gpu()
    scene = Scene(tuple(lights), (0.0, 0.0, 0.0), Camera(), environment=env)
    g, _ = render_surface(surf, "/", SPHERE, scene, settings)
    r, _ = render_surface(surf, "/", SPHERE, scene, settings, reference=True)
    cov = (g[..., 3] > 0.999) & (r[..., 3] > 0.999)
    return g, r, cov


# -- the environment itself -------------------------------------------------------------------
def test_studio_is_deterministic_finite_and_lit_from_above():
    a, b = E.studio_environment(128), E.studio_environment(128)
    assert np.array_equal(a.pixels, b.pixels) and a.digest == b.digest
    assert np.isfinite(a.pixels).all() and a.pixels.min() >= 0
    top, bottom = a.pixels[:8].mean(), a.pixels[-8:].mean()
    assert top > 2 * bottom  # a dome over a darker floor
    assert a.pixels.max() > 2.0  # softboxes


def test_studio_pixels_are_cached_and_checked(tmp_path, monkeypatch):
    monkeypatch.setenv(E.CACHE_ENV, str(tmp_path))
    monkeypatch.setattr(E, "_STUDIO", None)
    made = E.studio()
    cached = tmp_path / f"studio-v{E.STUDIO_VERSION}.npy"
    assert cached.is_file()
    monkeypatch.setattr(E, "_STUDIO", None)
    assert np.array_equal(E.studio().pixels, made.pixels)  # read back
    np.save(cached, np.full((4, 8, 3), np.nan, np.float32))  # a damaged or foreign file: made again
    monkeypatch.setattr(E, "_STUDIO", None)
    assert np.array_equal(E.studio().pixels, made.pixels)


def test_lat_long_directions_round_trip():
    d = E.directions(64, 32).reshape(-1, 3)
    uv = E.uv_of(d)
    assert np.allclose(uv, np.stack(np.meshgrid((np.arange(64) + 0.5) / 64, (np.arange(32) + 0.5) / 32), -1)
                       .reshape(-1, 2))
    # OpenEXR's lat-long orientation: the centre looks along +Z, a quarter across along +X
    assert np.allclose(E.uv_of(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]])),
                       [[0.5, 0.5], [0.25, 0.5], [0.5, 0.0], [0.5, 1.0]])
    assert np.isclose(E.texel_solid_angles(64, 32).sum() * 64, 4 * math.pi)


def test_broken_texels_are_clamped_never_spread():
    px = np.full((16, 32, 3), 0.5, np.float32)
    px[3, 4] = np.nan
    px[8, 9] = np.inf
    px[10, 11] = -7.0
    clean, notes = E.clean_radiance(px)
    assert np.isfinite(clean).all() and clean.min() >= 0 and len(notes) == 2
    assert clean[3, 4].tolist() == [0.0] * 3 and clean[10, 11].tolist() == [0.0] * 3
    pref = P.compute(E.Environment(clean, "broken"), P.EnvKnobs(size=32, levels=4, samples=16, irradiance=16))
    assert all(np.isfinite(lv).all() for lv in pref.levels) and np.isfinite(pref.irradiance).all()


def test_read_environment_files(tmp_path):
    ok = tmp_path / "sky.exr"
    px = np.zeros((16, 32, 4), np.float32)
    px[..., 2] = 2.0
    px[..., 3] = 1.0
    px[0, 0, 0] = -1.0
    write_image(str(ok), px)
    env = E.read_environment(str(ok))
    assert env.pixels.shape == (16, 32, 3) and np.allclose(env.pixels[..., 2], 2.0)
    assert env.notes and "negative" in env.notes[0]
    square = tmp_path / "square.exr"
    write_image(str(square), np.ones((16, 16, 4), np.float32))
    with pytest.raises(ValueError, match="twice as wide"):
        E.read_environment(str(square))
    with pytest.raises(ValueError, match=".hdr or .exr"):
        E.read_environment(str(tmp_path / "x.png"))


def test_prefiltered_maps_are_cached_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv(E.CACHE_ENV, str(tmp_path))
    env = E.Environment(E.studio_environment(64).pixels * 1.5, "cached")
    knobs = P.EnvKnobs(size=32, levels=3, samples=8, irradiance=16)
    first = P.prefiltered(env, knobs)
    assert len(list(tmp_path.iterdir())) == 1
    P._MEMORY.clear()
    monkeypatch.setattr(P, "compute", lambda *a: pytest.fail("recomputed although cached"))
    again = P.prefiltered(env, knobs)
    assert all(np.array_equal(a, b) for a, b in zip(first.levels, again.levels))
    # a damaged cache file is not trusted: computed again
    P._MEMORY.clear()
    next(tmp_path.iterdir()).write_bytes(b"not an npz")
    monkeypatch.undo()
    monkeypatch.setenv(E.CACHE_ENV, str(tmp_path))
    assert np.array_equal(P.prefiltered(env, knobs).irradiance, first.irradiance)


def test_prefiltered_radiance_against_monte_carlo():
    env = E.studio()
    pref = P.prefiltered(env)
    d = E.directions(32, 16).reshape(-1, 3)
    for level, rough in ((1, 0.2), (3, 0.6), (5, 1.0)):
        truth = env64.prefiltered(env, d, rough, samples=512)
        got = P.split_sum(pref, d, rough)
        err = np.abs(got - truth).mean() / truth.mean()
        assert err < 0.06, (rough, err)
    irr = env64.irradiance(env, d, samples=1024)
    got = E.bilinear(np.asarray(pref.irradiance, np.float64), E.uv_of(d))
    assert np.abs(got - irr).mean() / irr.mean() < 0.02


# -- the white furnace and the split sum on the GPU -------------------------------------------------------
def test_white_furnace_lambertian_reads_one():
    g, r, cov = both(WHITE, E.uniform_environment())
    assert abs(g[cov, :3].mean() - 1.0) < 0.01 and np.abs(g[cov, :3] - 1.0).max() < 0.01
    assert np.abs(r[cov, :3] - 1.0).max() < 1e-9


@pytest.mark.parametrize("roughness", [0.0, 0.25, 0.5, 0.75, 1.0])
def test_white_furnace_metal_never_gains_energy(roughness):
    metal = surface(diffuseColor=(1.0, 1.0, 1.0), metallic=1.0, roughness=roughness)
    g, r, cov = both(metal, E.uniform_environment())
    assert g[cov, :3].max() <= 1.0 + 2e-3 and r[cov, :3].max() <= 1.0 + 1e-6
    assert abs(g[cov, :3].mean() - r[cov, :3].mean()) < 0.02
    if roughness == 0.0:
        assert g[cov, :3].mean() > 0.98  # a mirror loses nothing; a rough metal does (single scatter)


@pytest.mark.parametrize("values", [
    dict(diffuseColor=(0.95, 0.64, 0.54), metallic=1.0, roughness=0.3),  # copper
    dict(diffuseColor=(0.8, 0.8, 0.8), metallic=1.0, roughness=0.0),  # a mirror (roughness 0)
    dict(diffuseColor=(0.2, 0.4, 0.8), roughness=1.0),  # rough plastic (roughness 1)
    dict(diffuseColor=(0.5, 0.1, 0.1), roughness=0.4, clearcoat=1.0, clearcoatRoughness=0.05),
    dict(diffuseColor=(0.5, 0.5, 0.5), useSpecularWorkflow=1, specularColor=(0.5, 0.5, 0.5), roughness=0.2),
])
def test_gpu_split_sum_matches_the_monte_carlo_truth(values):
    g, r, cov = both(surface(**values), E.studio())
    d = np.abs(g[cov, :3] - r[cov, :3])
    assert d.mean() < 0.03 and np.percentile(d, 90) < 0.08, (d.mean(), np.percentile(d, 90))
    assert abs(g[cov, :3].mean() - r[cov, :3].mean()) < 0.02


def quadrature(surf, env, mesh_pixels):
    """The exact integral over a small environment's texels (each a light of its solid angle):
    the truth where BRDF sampling would miss a single bright texel."""
    from mtlstudio.preview import surface64 as s64

    N, V = mesh_pixels
    h, w = env.pixels.shape[:2]
    dirs = E.directions(w, h).reshape(-1, 3)
    weight = (np.repeat(E.texel_solid_angles(w, h), w)[:, None] * env.pixels.reshape(-1, 3)) / math.pi
    lit = np.nonzero(weight.max(axis=1) > 0)[0]
    v = {k: surf.value(k) for k in DEFAULTS}
    out = np.zeros(N.shape)
    for i in lit:
        d, s = s64.light_parts(N, dirs[i], V, diffuse=v["diffuseColor"], specular=v["specularColor"],
                               metallic=v["metallic"], roughness=v["roughness"], ior=v["ior"],
                               specular_workflow=v["useSpecularWorkflow"] == 1)
        out += (d + s) * weight[i]
    return out


def test_grazing_angles_and_a_single_bright_texel_stay_finite():
    px = np.zeros((32, 64, 3), np.float32)
    px[16, 40] = 5000.0  # one texel: the sun
    env = E.Environment(px, "sun")
    from mtlstudio.preview.appearance import sphere_samples

    _, N, V = sphere_samples(USD.size)
    for values in (dict(metallic=1.0, roughness=0.0), dict(metallic=1.0, roughness=1.0), dict(roughness=0.5),
                   dict(metallic=1.0, roughness=0.5)):
        g, r, cov = both(surface(**values), env)
        assert np.isfinite(g).all() and np.isfinite(r).all()
        assert g.min() >= 0 and r.min() >= 0
        if values["roughness"] > 0:
            # the energy of the one texel arrives: the mean over the sphere near what the exact quadrature
            # says (a point of light is the split sum's worst case: measured 23 % at roughness 0.5 and 1, 44 %
            # for a rough dielectric, whose lobe the prefilter's N = V = R spreads most; docs/accuracy.md)
            truth = quadrature(surface(**values), env, (N, V)).mean()
            assert abs(g[cov, :3].mean() - truth) < 0.5 * truth, (values, g[cov, :3].mean(), truth)


def test_environment_rotation_turns_the_lighting():
    px = np.zeros((32, 64, 3), np.float32)
    px[:, 8:24] = 4.0  # a bright band on the +X side (u about 0.25)
    env = E.Environment(px, "band")
    left_right = []
    for rotate in (0.0, 180.0):
        g, _, cov = both(WHITE, env.placed(rotate, 1.0))
        half = g.shape[1] // 2
        left_right.append((g[:, :half, 0][cov[:, :half]].mean(), g[:, half:, 0][cov[:, half:]].mean()))
    assert left_right[0][1] > 2 * left_right[0][0]  # lit from +X: the right half
    assert left_right[1][0] > 2 * left_right[1][1]  # turned half round: the left half
    # the reference turns the same way
    scene = Scene((), (0.0, 0.0, 0.0), Camera(), environment=env.placed(180.0, 1.0))
    r = ReferenceRenderer().render(WHITE, scene, SPHERE, USD)
    assert r[:, :20, 0].sum() > 2 * r[:, 20:, 0].sum()


# -- what the command line does ------------------------------------------------------------------------------
def render(capsys, *argv):
    code = main(["render", *argv])
    out, err = capsys.readouterr()
    return code, err


def test_copper_is_copper_by_default_and_env_none_is_the_old_picture(capsys, tmp_path):
    gpu()
    on, off = tmp_path / "on.exr", tmp_path / "off.exr"
    assert render(capsys, STUDIO, "-m", "pbr_copper", "--model", "usdpreviewsurface", "--size", "64", "-o",
                  str(on))[0] == 0
    assert render(capsys, STUDIO, "-m", "pbr_copper", "--model", "usdpreviewsurface", "--env", "none", "--size",
                  "64", "-o", str(off))[0] == 0
    a, b = read_image(str(on)).pixels, read_image(str(off)).pixels
    cov = (a[..., 3] > 0.99) & (b[..., 3] > 0.99)
    shadow = cov & (b[..., 0] < np.percentile(b[cov][:, 0], 30))  # where no direct light reaches
    assert a[shadow, 0].mean() > 3 * b[shadow, 0].mean() and a[shadow, 0].mean() > 0.08
    assert (a[cov, 0] > a[cov, 2]).mean() > 0.95  # copper: red over blue


def test_furnace_from_the_command_line_on_gpu_and_reference(capsys, tmp_path):
    gpu()
    sky = tmp_path / "white.exr"
    write_image(str(sky), np.ones((32, 64, 4), np.float32))
    mtl = tmp_path / "w.mtl"
    mtl.write_text("newmtl white\nKd 1 1 1\nKs 0 0 0\n")
    for extra in ((), ("--reference",)):
        out = tmp_path / f"w{len(extra)}.exr"
        code, err = render(capsys, str(mtl), "--model", "usdpreviewsurface", "--env", str(sky), "--light", "none",
                           "--ambient", "0,0,0", "--size", "32", "-o", str(out), *extra)
        assert code == 0, err
        px = read_image(str(out)).pixels
        cov = px[..., 3] > 0.999
        assert cov.sum() > 300 and np.abs(px[cov, :3] - 1.0).max() < 0.01


def test_environment_options_are_checked(capsys, tmp_path):
    out = str(tmp_path / "x.png")
    for argv, said in ((("--env", str(tmp_path / "missing.hdr")), "--env: "),
                       (("--light", "none", "--light", "directional:0,0,1"), "cannot be combined"),
                       (("--background", "pink"), "--background must be one of"),
                       (("--env", "none", "--ambient", "env"), "--ambient env needs an environment"),
                       (("--env", "none", "--background", "env"), "--background env needs an environment"),
                       (("--env-intensity", "-1"), "--env-intensity must be")):
        code, err = render(capsys, STUDIO, *argv, "-o", out)
        assert code == 1 and said in err and "Traceback" not in err, (argv, err)
        assert len(err.strip().splitlines()) == 1


def test_backgrounds(capsys, tmp_path):
    gpu()
    for bg, expect in (("grey", (0.18, 0.18, 0.18)), ("0.1,0.2,0.3", (0.1, 0.2, 0.3))):
        out = tmp_path / "bg.exr"
        assert render(capsys, STUDIO, "--background", bg, "--size", "32", "-o", str(out))[0] == 0
        px = read_image(str(out)).pixels
        assert np.allclose(px[0, 0], (*expect, 1.0), atol=1e-6)
    g, r = tmp_path / "g.exr", tmp_path / "r.exr"
    for out, extra in ((g, ()), (r, ("--reference",))):
        assert render(capsys, STUDIO, "--background", "env", "--size", "32", "-o", str(out), *extra)[0] == 0
    a, b = read_image(str(g)).pixels, read_image(str(r)).pixels
    assert (a[..., 3] == 1.0).all() and np.abs(a[:4, :4] - b[:4, :4]).max() < 0.01


# -- Blinn-Phong reflections (the MTL spec's illum 3-9) -----------------------------------------------------
REFL_MTL = """newmtl red_mirror
Kd 0.05 0.05 0.05
Ks 0.9 0.9 0.9
Ns 300
illum 3
sharpness 1000
refl -type sphere red.png

newmtl studio_mirror
Kd 0.05 0.05 0.05
Ks 0.9 0.9 0.9
Ns 300
illum 3
sharpness 1000

newmtl studio_blur
Kd 0.05 0.05 0.05
Ks 0.9 0.9 0.9
Ns 300
illum 3
sharpness 5

newmtl fresnel
Kd 0.05 0.05 0.05
Ks 0.04 0.04 0.04
Ns 300
illum 5
sharpness 1000

newmtl plain
Kd 0.05 0.05 0.05
Ks 0.9 0.9 0.9
Ns 300
illum 2
"""


@pytest.fixture
def refl_lib(tmp_path):
    red = np.zeros((16, 16, 4), np.float32)
    red[..., 0] = red[..., 3] = 1.0
    write_image(str(tmp_path / "red.png"), red)
    p = tmp_path / "r.mtl"
    p.write_text(REFL_MTL)
    return p


def refl_render(capsys, lib, name, *extra):
    out = lib.parent / f"{name}{len(extra)}.exr"
    code, err = render(capsys, str(lib), "-m", name, "--size", "48", "--light", "none", "--ambient", "0,0,0",
                       "-o", str(out), *extra)
    assert code == 0, err
    px = read_image(str(out)).pixels
    return px, px[..., 3] > 0.999


@pytest.mark.parametrize("reference", [False, True])
def test_illum_3_reflects_its_refl_map_else_the_environment(capsys, refl_lib, reference):
    gpu()
    extra = ("--reference",) if reference else ()
    red, cov = refl_render(capsys, refl_lib, "red_mirror", *extra)
    assert red[cov, 0].mean() > 0.7 and red[cov, 1].mean() < 0.1
    studio, cov = refl_render(capsys, refl_lib, "studio_mirror", *extra)
    assert studio[cov, :3].max() > 2.0  # a softbox, seen in the mirror
    none, cov0 = refl_render(capsys, refl_lib, "studio_mirror", "--env", "none", *extra)
    assert none[cov0, :3].max() < 1e-6  # nothing to reflect, no light
    blur, cov = refl_render(capsys, refl_lib, "studio_blur", *extra)
    assert blur[cov, :3].max() < 0.5 * studio[cov, :3].max()  # sharpness 5 spreads the softboxes


def test_reflection_gpu_matches_reference(capsys, refl_lib):
    gpu()
    for name in ("red_mirror", "studio_blur", "fresnel"):
        g, cg = refl_render(capsys, refl_lib, name)
        r, cr = refl_render(capsys, refl_lib, name, "--reference")
        cov = cg & cr
        assert np.abs(g[cov, :3] - r[cov, :3]).mean() < 0.02 * max(1.0, r[cov, :3].mean()), name


def test_fresnel_brightens_the_rim(capsys, refl_lib):
    gpu()
    px, cov = refl_render(capsys, refl_lib, "fresnel")
    c = px.shape[0] // 2
    centre = px[c - 3:c + 3, c - 3:c + 3, :3].mean()
    rim = px[c, 2:5, :3][cov[c, 2:5]].mean()
    assert rim > 3 * centre


def test_only_what_the_scene_calls_for():
    """An environment changes nothing in the program of a material that does not reflect."""
    from mtlstudio.mtl.document import parse
    from mtlstudio.preview.features import scene_features
    from mtlstudio.preview.material import preview_material

    with open(STUDIO, "rb") as f:
        doc = parse(f.read())
    studio = E.studio()
    for mat in doc.materials:
        pm = preview_material(mat)
        plain = scene_features(pm, DEFAULT_LIGHTS, (0.1,) * 3, Settings())
        lit = scene_features(pm, DEFAULT_LIGHTS, (0.1,) * 3, Settings(), environment=studio)
        if pm.reflection == 0:
            assert lit == plain, mat.name
        else:
            assert lit - plain <= {"HAS_REFLECTION", "REFL_FRESNEL"}, mat.name


def test_ambient_env_uses_the_irradiance(capsys, tmp_path):
    gpu()
    mtl = tmp_path / "a.mtl"
    mtl.write_text("newmtl amb\nKa 1 1 1\nKd 0 0 0\nKs 0 0 0\nillum 1\n")
    sky = tmp_path / "blue.exr"
    px = np.zeros((32, 64, 4), np.float32)
    px[..., 2] = px[..., 3] = 1.0
    write_image(str(sky), px)
    for extra in ((), ("--reference",)):
        out = tmp_path / f"a{len(extra)}.exr"
        assert render(capsys, str(mtl), "--env", str(sky), "--ambient", "env", "--size", "32", "-o", str(out),
                      *extra)[0] == 0
        img = read_image(str(out)).pixels
        cov = img[..., 3] > 0.999
        assert np.abs(img[cov, :3] - (0.0, 0.0, 1.0)).max() < 0.01


# -- a USD file's own lights --------------------------------------------------------------------------------
DOME_USDA = """#usda 1.0
(
    defaultPrim = "World"
    upAxis = "Y"
)
def Xform "World"
{
    def DomeLight "Sky"
    {
        asset inputs:texture:file = @blue.exr@
        float inputs:intensity = 1
    }
    def Material "White"
    {
        token outputs:surface.connect = </World/White/Surface.outputs:surface>
        def Shader "Surface"
        {
            uniform token info:id = "UsdPreviewSurface"
            color3f inputs:diffuseColor = (1, 1, 1)
            color3f inputs:specularColor = (0, 0, 0)
            int inputs:useSpecularWorkflow = 1
            token outputs:surface
        }
    }
    %s
}
"""


def blue_sky(folder):
    px = np.zeros((32, 64, 4), np.float32)
    px[..., 2] = px[..., 3] = 1.0
    write_image(str(folder / "blue.exr"), px)


@pytest.mark.parametrize("reference", [False, True])
def test_a_dome_light_lights_a_usd_file(capsys, tmp_path, reference):
    gpu()
    blue_sky(tmp_path)
    usda = tmp_path / "dome.usda"
    usda.write_text(DOME_USDA % "")
    out = tmp_path / "dome.exr"
    code, err = render(capsys, str(usda), "--size", "32", "-o", str(out), *(("--reference",) if reference else ()))
    assert code == 0, err
    px = read_image(str(out)).pixels
    cov = px[..., 3] > 0.999
    assert np.abs(px[cov, :3] - (0.0, 0.0, 1.0)).max() < 0.01  # no rig, no ambient: the dome alone


def test_usd_lights_replace_the_rig(capsys, tmp_path):
    gpu()
    blue_sky(tmp_path)
    usda = tmp_path / "lit.usda"
    usda.write_text(DOME_USDA % '''def DistantLight "Sun" (
        prepend apiSchemas = ["ShadowAPI"]
    )
    {
        float inputs:intensity = 2
        color3f inputs:color = (1, 0, 0)
        double3 xformOp:rotateXYZ = (0, 90, 0)
        uniform token[] xformOpOrder = ["xformOp:rotateXYZ"]
    }
    def CylinderLight "Tube"
    {
    }''')
    from mtlstudio.usd.lights import stage_lights

    lights = stage_lights(str(usda))
    (sun,) = lights.lights
    assert sun.type == "directional" and np.allclose(sun.vector, (1.0, 0.0, 0.0), atol=1e-9)
    assert sun.color == (2.0, 0.0, 0.0) and lights.dome is not None
    assert any("CylinderLight" in n for n in lights.notes)
    out = tmp_path / "lit.exr"
    code, err = render(capsys, str(usda), "--size", "32", "-o", str(out))
    assert code == 0 and "CylinderLight /World/Tube: not a light the preview has" in err
    px = read_image(str(out)).pixels
    right, left = px[16, 28], px[16, 3]
    assert right[0] > 1.0 and left[0] < 0.05  # red from +X: the sun; blue all round: the dome
    assert left[2] > 0.5
    # --env none and --light flags still win over the file's own
    code, _ = render(capsys, str(usda), "--size", "32", "--env", "none", "--light", "none", "-o", str(out))
    px = read_image(str(out)).pixels
    assert code == 0 and px[..., :3].max() < 1e-6


def test_a_dome_texture_outside_the_folder_is_not_read(capsys, tmp_path):
    (tmp_path / "inner").mkdir()
    blue_sky(tmp_path)
    usda = tmp_path / "inner" / "dome.usda"
    usda.write_text((DOME_USDA % "").replace("@blue.exr@", "@../blue.exr@"))
    code, err = render(capsys, str(usda), "--size", "16", "--reference", "-o", str(tmp_path / "o.exr"))
    assert code == 0 and "leaves the file's folder" in err


def test_cube_faces_and_blender_refl():
    """Six cube faces become one environment (each face where its direction is); a missing face
    reads black with a warning; under Blender's convention refl is its metallic texture, not a map."""
    from mtlstudio.mtl.document import parse
    from mtlstudio.preview import reflmaps
    from mtlstudio.preview.material import preview_material

    faces = {name: np.full((4, 4, 3), k + 1.0) for k, name in enumerate(reflmaps.CUBE_FACES)}
    px = reflmaps.cube_to_latlong(faces, 64)
    env = E.Environment(px.astype(np.float32), "cube")
    looks = {"cube_front": (0.0, 0.0, -1.0), "cube_back": (0.0, 0.0, 1.0), "cube_right": (1.0, 0.0, 0.0),
             "cube_left": (-1.0, 0.0, 0.0), "cube_top": (0.0, 1.0, 0.0), "cube_bottom": (0.0, -1.0, 0.0)}
    for k, name in enumerate(reflmaps.CUBE_FACES):
        assert np.allclose(E.radiance(env, np.array([looks[name]])), k + 1.0), name
    doc = parse(b"newmtl m\nKs 1 1 1\nillum 3\nrefl -type cube_top top.png\nrefl -type cube_front front.png\n"
                b"refl -type wavy w.png\n")
    pm = preview_material(doc.materials[0])
    assert [k for k, _ in pm.refl] == ["cube_top", "cube_front"]  # (-type wavy: an error of the line, skipped)
    blender = parse(b"# Blender 4.2.0 MTL File: 'x.blend'\nnewmtl m\nKs 1 1 1\nillum 3\nrefl metal.png\n")
    assert preview_material(blender.materials[0]).refl == ()
    assert reflmaps.sharpness_roughness(1000) == 0.0 and reflmaps.sharpness_roughness(0) == 1.0
    assert 0.3 < reflmaps.sharpness_roughness(60) < 0.5
