"""The preview renderer: feature variants, the float64 reference, hard cases, the render contract."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings as hsettings
from hypothesis import strategies as hs

from gl_helpers import gpu
from helpers import SAMPLES, STUDIO
from mtlstudio import parse
from mtlstudio.preview import (DEFAULT_LIGHTS, Camera, PreviewMaterial, Scene, Settings, parse_light, preview_material, render_material)
from mtlstudio.preview import lighting64 as lg
from mtlstudio.preview.features import scene_features
from mtlstudio.geometry.meshes import Mesh, cube, plane, sphere
from mtlstudio.preview.reference import ReferenceRenderer
from mtlstudio.preview.textures import TextureLoader
from mtlstudio.mtl.resolver import FileResolver

SPHERE = sphere()
DOC = parse(open(STUDIO, "rb").read())
LOADER = TextureLoader(FileResolver(SAMPLES))
MIXED = (parse_light("point:2,2,2:1,1,1:1,0.1,0.05"), parse_light("spot:0,3,3:0,-1,-1:1,0.9,0.8:10,25:1,0,0.02"),
         parse_light("directional:1,1,2:1,1,1:id=0.7:is=1"), parse_light("point:-2,0,2:0.5,0.5,1"))
RIGS = {"studio": DEFAULT_LIGHTS, "mixed": MIXED}


def mats():
    return [preview_material(m) for m in DOC.materials]


# -- variants ---------------------------------------------------------------------
@pytest.mark.parametrize("rig", sorted(RIGS))
@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
def test_every_variant_matches_the_all_features_program(rig, shading):
    r = gpu()
    s = Settings(size=96, shading=shading)
    for pm in mats():
        a = r.render(pm, Scene(RIGS[rig]), SPHERE, s, LOADER)
        b = r.render(pm, Scene(RIGS[rig]), SPHERE, s, LOADER, all_features=True)
        assert np.abs(a - b).max() <= 1e-5, pm.name


def test_a_scene_without_specular_compiles_no_specular_code():
    r = gpu()
    pm = preview_material(DOC.material("matte_clay"))  # illum 1, Ks 0
    feats = scene_features(pm, DEFAULT_LIGHTS, (0.1, 0.1, 0.1), Settings())
    assert "HAS_SPECULAR" not in feats
    with r.ctx:
        prog = r.programs.get("preview", feats)
        full = r.programs.get("preview", scene_features(preview_material(DOC.material("glossy_plastic")),
                                                        DEFAULT_LIGHTS, (0.1, 0.1, 0.1), Settings()))
    for name in ("u_Ks", "u_dir_Is", "u_map_Ks"):
        assert name not in prog, name
    assert "u_Ks" in full and "u_dir_Is" in full


def test_only_the_features_used_are_compiled():
    pm = preview_material(DOC.material("checker_wood"))
    f = scene_features(pm, (parse_light("directional:0,0,1"),), (0, 0, 0), Settings())
    assert f == frozenset({"SHADING_PHONG", "NUM_DIR=1", "NUM_POINT=0", "NUM_SPOT=0", "HAS_SPECULAR", "HAS_MAP_KD"})
    unlit = scene_features(preview_material(DOC.material("unlit_marker")), MIXED, (0.1,) * 3, Settings())
    assert "UNLIT" in unlit and "HAS_SPECULAR" not in unlit and "NUM_POINT=0" in unlit


def test_value_changes_update_uniforms_only():
    r = gpu()
    pm = preview_material(DOC.material("glossy_plastic"))
    s = Settings(size=64)
    first = r.render(pm, Scene(DEFAULT_LIGHTS), SPHERE, s, LOADER)
    before = r.programs.compiles
    for kd in ((1.0, 0.0, 0.0), (0.2, 0.9, 0.1)):
        for ns in (5.0, 500.0):
            pm2 = PreviewMaterial(pm.name, pm.Ka, kd, pm.Ks, pm.Ke, ns, pm.opacity, pm.illum, pm.maps)
            img = r.render(pm2, Scene(DEFAULT_LIGHTS), SPHERE, s, LOADER)
            assert not np.array_equal(img, first)
    moved = tuple(parse_light(f"directional:{x},1,1") for x in (-1, 0, 1))
    r.render(pm, Scene(moved), SPHERE, s, LOADER)
    assert r.programs.compiles == before


# -- the float64 reference ------------------------------------------------------------
@pytest.mark.parametrize("rig", sorted(RIGS))
@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
def test_gpu_matches_the_float64_reference(rig, shading):
    r, ref = gpu(), ReferenceRenderer()
    s = Settings(size=96, shading=shading, filtering="bilinear")  # the reference samples bilinearly
    for pm in mats():
        a = r.render(pm, Scene(RIGS[rig]), SPHERE, s, LOADER)
        b = ref.render(pm, Scene(RIGS[rig]), SPHERE, s, LOADER)
        inner = (a[..., 3] > 0) & (b[..., 3] > 0)  # no MSAA: coverage is all or nothing
        d = np.abs(a - b)[..., :3].max(axis=-1)[inner]
        textured = bool(pm.maps)
        # 8-bit texels and tangent frames differ a little; flat facets meet at edges where the two
        # rasterisers may pick the neighbouring facet
        assert np.percentile(d, 99) <= (0.02 if textured else 2e-3), pm.name
        share = 0.05 if shading == "flat" and textured else 0.03 if shading == "flat" or textured else 0.002
        assert (d > 2 / 255).mean() <= share, pm.name


def test_reference_supersamples_for_msaa():
    ref = ReferenceRenderer()
    pm = PreviewMaterial(Kd=(1, 1, 1), illum=0)
    img = ref.render(pm, Scene(()), SPHERE, Settings(size=32, msaa=4))
    edge = (img[..., 3] > 0) & (img[..., 3] < 1)
    assert edge.any()


# -- hard cases, on both paths -------------------------------------------------------
def zero_normal_mesh():
    m = plane()
    m.normals[:] = 0.0
    return m


def cancelling_normals_mesh():
    m = plane()
    m.normals[:] = [[0, 0, 1], [0, 0, -1], [0, 0, 1], [0, 0, -1]]  # interpolate to 0 in the middle
    return m


SHINY = PreviewMaterial(Ka=(0.1, 0.1, 0.1), Kd=(0.6, 0.5, 0.4), Ks=(1, 1, 1), Ke=(0.01, 0.0, 0.0), Ns=64.0)
HARD = {
    "Ns=0": (PreviewMaterial(Kd=(0.5,) * 3, Ks=(1,) * 3, Ns=0.0), DEFAULT_LIGHTS, SPHERE, {}),
    "Ns=1e5": (PreviewMaterial(Kd=(0.5,) * 3, Ks=(1,) * 3, Ns=1e5), DEFAULT_LIGHTS, SPHERE, {}),
    "light behind": (SHINY, (parse_light("directional:0,0,-1"),), SPHERE, {}),
    "L = -V": (SHINY, (parse_light("directional:0,0,-1"),), plane(), {}),
    "grazing": (SHINY, (parse_light("directional:1,0,0"),), plane(), {}),
    "point on surface kc=0": (SHINY, (parse_light("point:0,0,1:1,1,1:0,0,1"),), SPHERE, {}),
    "zero normals": (SHINY, MIXED, zero_normal_mesh(), {}),
    "normals cancel": (SHINY, MIXED, cancelling_normals_mesh(), {}),
    "scale 1,0.01,1": (SHINY, MIXED, SPHERE, {"scale": (1.0, 0.01, 1.0)}),
    "scale 1,0,1": (SHINY, MIXED, SPHERE, {"scale": (1.0, 0.0, 1.0)}),
    "HDR": (PreviewMaterial(Kd=(4, 2, 1), Ks=(3, 3, 3), Ke=(2, 0, 0), Ns=20),
            (parse_light("directional:1,1,1:10,10,10"),), SPHERE, {}),
    "spot zero cone": (SHINY, (parse_light("spot:0,0,3:0,0,-1:1,1,1:15,15"),), SPHERE, {}),
}


@pytest.mark.parametrize("case", sorted(HARD))
@pytest.mark.parametrize("shading", ["phong", "gouraud", "flat"])
def test_hard_cases_stay_finite_on_both_paths(case, shading):
    mat, lights, mesh, extra = HARD[case]
    s = Settings(size=48, shading=shading, filtering="bilinear", **extra)
    old = np.seterr(all="raise")
    try:
        for renderer in (gpu(), ReferenceRenderer()):
            img = renderer.render(mat, Scene(lights, (0.2, 0.2, 0.2)), mesh, s)
            assert np.isfinite(img).all() and (img >= 0).all(), (case, type(renderer).__name__)
            bound = lg.analytic_max(mat, lights, (0.2, 0.2, 0.2))
            assert (img[..., :3] <= bound * (1 + 1e-4) + 1e-6).all(), case
    finally:
        np.seterr(**old)


def test_hard_case_values():
    r = gpu()
    s = Settings(size=48)
    # a light behind leaves ambient + emissive only: no specular leak
    img = r.render(SHINY, Scene((parse_light("directional:0,0,-1"),), (0.2, 0.2, 0.2)), plane(), s)
    inside = img[img[..., 3] == 1][:, :3]
    assert np.allclose(inside, np.asarray(SHINY.Ke) + np.asarray(SHINY.Ka) * 0.2, atol=1e-6)
    # Ns = 0: spec = 1 wherever N.L > 0 (x^0 = 1), so the lit side gets Ks * Is in full
    img = r.render(PreviewMaterial(Kd=(0, 0, 0), Ks=(0.5, 0.5, 0.5), Ns=0.0),
                   Scene((parse_light("directional:0,0,1"),), (0, 0, 0)), plane(), s)
    assert np.allclose(img[24, 24, :3], 0.5, atol=1e-6)


def test_hdr_is_kept_in_float_output():
    r = gpu()
    mat, lights, mesh, _ = HARD["HDR"]
    img = r.render(mat, Scene(lights), mesh, Settings(size=32))
    assert img[..., :3].max() > 5.0


@hsettings(max_examples=12, deadline=None)
@given(kd=hs.tuples(*[hs.floats(0, 4)] * 3), ks=hs.tuples(*[hs.floats(0, 4)] * 3), ns=hs.floats(0, 1e5),
       lx=hs.floats(-5, 5), ly=hs.floats(-5, 5), lz=hs.floats(-5, 5), kc=hs.floats(0, 2), kq=hs.floats(0, 2),
       shading=hs.sampled_from(["phong", "gouraud", "flat"]), model=hs.sampled_from(["blinn-phong", "phong"]))
def test_property_renders_are_finite_nonnegative_and_bounded(kd, ks, ns, lx, ly, lz, kc, kq, shading, model):
    mat = PreviewMaterial(Ka=(0.1, 0.1, 0.1), Kd=kd, Ks=ks, Ns=ns)
    lights = (parse_light(f"point:{lx},{ly},{lz}:1,1,1:{kc},0,{kq}"), parse_light(f"directional:{ly},{lz},{lx}"))
    s = Settings(size=24, shading=shading, model=model)
    bound = lg.analytic_max(mat, lights, (0.1, 0.1, 0.1))
    for renderer in (gpu(), ReferenceRenderer()):
        img = renderer.render(mat, Scene(lights), SPHERE, s)
        assert np.isfinite(img).all() and (img >= 0).all()
        assert (img[..., :3] <= bound * (1 + 1e-4) + 1e-6).all()


def test_bad_values_are_clamped_with_warnings():
    doc = parse(b"newmtl m\nKd -0.5 0.5 0.5\nNs -3\nillum 7\n")
    pm = preview_material(doc.material("m"))
    assert pm.Kd == (0.0, 0.5, 0.5) and pm.Ns == 0.0 and pm.lighting == 2
    assert len(pm.notes) == 3
    img, warnings = render_material(doc.material("m"), SAMPLES, SPHERE,
                                    Scene((parse_light("point:0,0,2:-1,1,1:-1,0,0"),), (-0.1, 0, 0)),
                                    Settings(size=16), reference=True)
    assert np.isfinite(img).all()
    assert any("negative light colour" in w for w in warnings)
    assert any("ambient" in w for w in warnings)


def test_missing_texture_gives_a_warning_and_the_factor_alone(tmp_path):
    """Kd x map_Kd with the map missing is Kd (as the MTL means it, and as the exported USD's
    fallback shows it), with a warning naming the file."""
    doc = parse(b"newmtl m\nKd 0.25 0.5 1\nmap_Kd nowhere.png\nillum 0\n")
    for reference in (False, True):
        img, warnings = render_material(doc.material("m"), str(tmp_path), plane(), Scene(()),
                                        Settings(size=32, filtering="nearest"), reference=reference)
        assert any("nowhere.png" in w for w in warnings)
        colours = {tuple(np.round(p[:3], 3)) for p in img.reshape(-1, 4) if p[3] == 1}
        assert colours == {(0.25, 0.5, 1.0)}


# -- the contract, against an independent ray-cast of the exact sphere -------------
def raycast_sphere(size, camera, fov, L, Kd, Ks, Ns, Ia, Ka):
    """Exact unit sphere at the origin, camera looking at the origin, +Y up, row 0 on top."""
    eye = np.asarray(camera, np.float64)
    f = -eye / np.linalg.norm(eye)
    s = np.cross(f, [0, 1, 0])
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    t = math.tan(math.radians(fov) / 2)
    j, i = np.mgrid[0:size, 0:size]
    x = ((i + 0.5) / size * 2 - 1) * t
    y = (1 - (j + 0.5) / size * 2) * t
    d = f + x[..., None] * s + y[..., None] * u
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    b = np.einsum("ijk,k->ij", d, eye)
    c = eye @ eye - 1
    disc = b * b - c
    hit = disc > 0
    tt = -b - np.sqrt(np.where(hit, disc, 0))
    P = eye + tt[..., None] * d
    N = P
    V = -d
    Ln = np.asarray(L, np.float64) / np.linalg.norm(L)
    ndl = np.einsum("ijk,k->ij", N, Ln)
    H = Ln + V
    H /= np.linalg.norm(H, axis=-1, keepdims=True)
    spec = np.where(ndl > 0, np.maximum(np.einsum("ijk,ijk->ij", N, H), 0) ** Ns, 0)
    col = np.asarray(Ka) * Ia + np.asarray(Kd) * np.maximum(ndl, 0)[..., None] + np.asarray(Ks) * spec[..., None]
    return np.where(hit[..., None], col, 0.0), hit, disc


@pytest.mark.parametrize("camera, fov, L", [((0, 0, 3), 45, (1, 1, 2)), ((2, 1, 2.5), 30, (-1, 2, 1)),
                                            ((0, 0, 3), 60, (0, 1, 0.2))])
def test_sphere_camera_and_light_conventions_match_an_exact_raycast(camera, fov, L):
    size = 256
    Kd, Ks, Ns, Ka, Ia = (0.7, 0.5, 0.3), (0.4, 0.4, 0.4), 40.0, (0.2, 0.2, 0.2), 0.1
    exact, hit, disc = raycast_sphere(size, camera, fov, L, Kd, Ks, Ns, Ia, Ka)
    mat = PreviewMaterial(Ka=Ka, Kd=Kd, Ks=Ks, Ns=Ns)
    scene = Scene((parse_light("directional:{},{},{}".format(*L)),), (Ia,) * 3, Camera(camera, (0, 0, 0), fov))
    img = gpu().render(mat, scene, SPHERE, Settings(size=size))
    # away from the silhouette: a margin of a few pixels
    interior = disc > 0.05
    err = np.abs(img[..., :3] - exact)[interior]
    assert err.max() <= 1 / 255, err.max()
    assert np.array_equal(img[..., 3] > 0.5, hit) or (np.logical_xor(img[..., 3] > 0.5, hit).sum() < 0.01 * hit.sum())


def test_row_zero_is_the_top_and_x_goes_right():
    r = gpu()
    mat = PreviewMaterial(Kd=(1, 1, 1))
    top = r.render(mat, Scene((parse_light("directional:0,1,0"),), (0, 0, 0)), SPHERE, Settings(size=64))
    assert top[10, 32, 0] > top[54, 32, 0]
    right = r.render(mat, Scene((parse_light("directional:1,0,0"),), (0, 0, 0)), SPHERE, Settings(size=64))
    assert right[32, 54, 0] > right[32, 10, 0]


def test_point_light_attenuation_convention():
    r = gpu()
    mat = PreviewMaterial(Kd=(1, 1, 1))
    near = r.render(mat, Scene((parse_light("point:0,0,2:1,1,1:1,0,0"),), (0, 0, 0)), plane(), Settings(size=32))
    far = r.render(mat, Scene((parse_light("point:0,0,2:1,1,1:1,0,1"),), (0, 0, 0)), plane(), Settings(size=32))
    # the plane's centre is 2 from the light and faces it: 1 / (1 + 4) of the unattenuated value
    assert near[16, 16, 0] == pytest.approx(1.0, abs=0.02)
    assert far[16, 16, 0] == pytest.approx(1.0 / 5.0, abs=0.01)


def test_cube_renders():
    img = gpu().render(SHINY, Scene(DEFAULT_LIGHTS), cube(), Settings(size=32, msaa=4))
    assert (img[..., 3] > 0).mean() > 0.2


def test_mesh_is_fine_enough():
    assert isinstance(SPHERE, Mesh) and len(SPHERE.indices) > 15_000


def test_non_finite_api_inputs_are_clamped_with_warnings():
    pm = PreviewMaterial(Kd=(float("nan"), 0.5, float("inf")), Ks=(-1, 1, 1), Ns=float("nan"), opacity=float("inf"))
    for reference in (False, True):
        img, warnings = render_material(pm, SAMPLES, SPHERE, Scene(DEFAULT_LIGHTS), Settings(size=16),
                                        reference=reference)
        assert np.isfinite(img).all() and len(warnings) == 4


def test_the_renderers_caches_never_hand_a_new_object_a_dead_ones_resources():
    """ObjectCache (preview/caches.py) keys by identity and holds the objects: an id reused by a new
    object finds nothing, and forget() returns everything made for one object."""
    from mtlstudio.preview.caches import ObjectCache

    class Thing:
        pass

    cache = ObjectCache("test")
    a, b, p = Thing(), Thing(), Thing()
    cache.put((p, a), (), "vao-a")
    cache.put((p, b), (), "vao-b")
    cache.put((a,), (True,), "buffers-a")
    assert cache.get((p, a)) == "vao-a" and cache.get((a,), (True,)) == "buffers-a" and cache.get((a,), (False,)) is None
    c = Thing()
    cache._items[(id(p), id(c))] = ((p, a), "stale")  # (as if c had been given a dead object's id)
    assert cache.get((p, c)) is None
    assert sorted(cache.forget(a)) == ["buffers-a", "stale", "vao-a"] and cache.values() == ["vao-b"]
    assert cache.clear() == ["vao-b"] and len(cache) == 0
