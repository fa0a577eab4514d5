"""A whole USD asset as the preview draws it: its meshes with their bound materials, its camera and
its lights, placed in the preview's frame (centred, fitted into the unit sphere, Y up).

What is read (docs/usd.md, "Seeing a USD asset"): the composed stage (sublayers, references,
payloads, default variant selections; nothing outside the file's folder unless allowed), its
``defaultPrim`` or the whole stage; meshes as ``usd/stage_mesh.py`` reads them; materials as a USD
reader resolves them, ``UsdShadeMaterialBindingAPI.ComputeBoundMaterial`` with the ``preview``
purpose (direct and collection bindings, binding strength, ``materialBind`` GeomSubsets); the
``st`` primvar each material's ``UsdPrimvarReader_float2`` names; ``displayColor`` /
``displayOpacity`` where nothing is bound (or the material has no UsdPreviewSurface output); the
stage's ``upAxis`` (a Z-up asset is turned upright); its first camera; its lights
(``usd/lights.py``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace

import numpy as np

from mtlstudio.geometry.model import Fit, fitted_parts, merged
from mtlstudio.geometry.obj_model import ObjModel, ObjPart, unit_rows
from mtlstudio.mtl.document import display_text
from mtlstudio.preview.surface import SurfaceInputs
from mtlstudio.usd.stage_mesh import (MAX_CORNERS, TooLarge, bindings, corners, drawn_meshes, fans,
                                      primvar_corners, reversed_corners, uv_primvar)

#: what a viewer shows a mesh without a material or displayColor in (UsdImaging's fallback)
FALLBACK_DISPLAY = (0.5, 0.5, 0.5)


@dataclass
class AssetCamera:
    position: tuple
    target: tuple
    up: tuple
    fov_deg: float
    name: str


@dataclass
class Asset:
    parts: list  # [(SurfaceInputs, Mesh)], in the preview's frame
    fit: Fit
    camera: AssetCamera | None = None  # the stage's first camera, in the preview's frame
    lights: object = None  # usd.lights.StageLights, in the preview's frame
    notes: list = field(default_factory=list)


def readable_surface(surf: SurfaceInputs, path: str, scratch: str, allow_outside: bool) -> tuple:
    """``(SurfaceInputs, notes)`` with textures a preview may read: those inside a usdz package
    taken out into ``scratch``, those outside the file's folder left out (their fallback is shown)
    unless ``allow_outside``."""
    from mtlstudio.usd.importer import unpacked

    root = os.path.realpath(os.path.dirname(os.path.abspath(path)))
    kept, notes = {}, []
    for key, t in surf.textures.items():
        if ".usdz[" in t.path:  # inside the package: taken out into the scratch folder
            kept[key] = replace(t, path=unpacked(t.path, scratch))
        elif os.path.realpath(t.path).startswith(root + os.sep) or allow_outside:
            kept[key] = t
        else:
            notes.append(f"{key} texture '{display_text(t.path)}' leaves the file's folder; it is not read "
                         "(use --allow-outside to read it): its fallback is shown")
            kept[key] = replace(t, path="")  # (as a viewer that cannot read it: the texture's fallback)
    return SurfaceInputs(surf.name, surf.values, kept, surf.notes), notes


class _Materials:
    """Each bound material's ``SurfaceInputs`` and ``st`` primvar, read once."""

    def __init__(self, path: str, scratch: str, allow_outside: bool, notes: list):
        self.path, self.scratch, self.allow_outside, self.notes = path, scratch, allow_outside, notes
        self.seen: dict = {}  # material path -> (SurfaceInputs, st primvar) or None (not one the preview follows)
        self.display: dict = {}  # displayColor key -> SurfaceInputs

    def surface(self, key: str) -> SurfaceInputs:
        return self.display[key] if key in self.display else self.seen[key][0]

    def of(self, material):
        """``(key, SurfaceInputs, st primvar)`` of a bound material, or None to show displayColor."""
        from mtlstudio.usd.import_checks import mtl_name_of
        from mtlstudio.usd.surface_network import read_surface

        key = material.GetPath().pathString
        if key not in self.seen:
            shader = material.ComputeSurfaceSource()[0]
            name = mtl_name_of(material.GetPrim())  # (the MTL's name where the export kept it: the editor maps by it)
            name = name.decode("utf-8", "surrogateescape") if isinstance(name, bytes) else name
            if shader and shader.GetIdAttr().Get() == "UsdPreviewSurface":
                surf, said = read_surface(shader, os.path.dirname(os.path.abspath(self.path)), name), []
                if self.scratch is not None:  # (None: only the meshes are wanted)
                    surf, said = readable_surface(surf, self.path, self.scratch, self.allow_outside)
                self.notes += [f"material '{display_text(name)}': {n}" for n in (*surf.notes, *said)]
                self.seen[key] = (replace(surf, notes=()), uv_primvar(material))
            else:
                self.notes.append(f"material {display_text(key)}: its surface is {_what(material, shader)}, which the "
                                  "preview does not follow; displayColor is shown")
                self.seen[key] = None
        hit = self.seen[key]
        return None if hit is None else (key, *hit)


def _what(material, shader) -> str:
    """The shader a material's surface is, in words: ``ND_standard_surface_surfaceshader (mtlx)``."""
    from pxr import UsdShade

    if shader:
        return f"{shader.GetIdAttr().Get() or shader.GetImplementationSource()} ({shader.GetPath().name})"
    found = []
    for out in material.GetSurfaceOutputs():
        for src in out.GetConnectedSources()[0]:
            s = UsdShade.Shader(src.source.GetPrim())
            ident = s.GetIdAttr().Get() if s else None
            found.append(f"{ident or src.source.GetPrim().GetName()} ({out.GetBaseName().split(':')[0]})")
    return ", ".join(found) or "not connected to any shader"


def _display(prim, m) -> tuple:
    """``(key, SurfaceInputs)`` of a mesh's ``displayColor`` / ``displayOpacity`` (their mean where
    they vary)."""
    c = primvar_corners(prim, "displayColor", m)
    a = primvar_corners(prim, "displayOpacity", m)
    rgb = tuple(float(x) for x in np.clip(c[:, :3].mean(axis=0), 0, None)) if c is not None and c.shape[1] >= 3 \
        else FALLBACK_DISPLAY
    alpha = float(np.clip(a[:, 0].mean(), 0.0, 1.0)) if a is not None else 1.0
    key = f"displayColor {rgb[0]:.4g} {rgb[1]:.4g} {rgb[2]:.4g} {alpha:.4g}"
    return key, SurfaceInputs("displayColor", {**SurfaceInputs().values, "diffuseColor": rgb, "opacity": alpha})


def _face_materials(prim, m, mats: _Materials) -> tuple:
    """``(key of each kept face, {key: (SurfaceInputs, st primvar)})`` of a mesh: its bound material,
    and its ``materialBind`` GeomSubsets' where they bind one (``stage_mesh.bindings``)."""
    table: dict = {}

    def key_of(target):
        got = mats.of(target) if target else None
        if got is None:
            key, surf = _display(prim, m)
            table[key] = (surf, "st")
            mats.display[key] = surf
            return key
        table[got[0]] = got[1:]
        return got[0]

    whole, subsets = bindings(prim, m)
    keys = [key_of(whole)] * len(m.face)
    for target, faces in subsets:
        key = key_of(target)
        for f in faces.tolist():
            keys[f] = key
    return keys, table


def _smooth(m, cache: dict, prim):
    """A mesh's smooth normals at each kept corner, computed in its own space (Storm's rule for a
    mesh without authored normals), each face weighted by its corner angle."""
    from mtlstudio.geometry.normals import angle_weighted

    key = prim.GetPrimInPrototype().GetPath() if prim.IsInstanceProxy() else prim.GetPath()
    if key not in cache:
        tri, _, first = fans(m.counts)
        rows = m.vertex[tri].reshape(-1)
        part = ObjPart(None, m.points[rows], None, None, rows, face_start=first)
        acc = angle_weighted([part], np.ones(len(rows), np.int64), 1.0)
        per_point = np.zeros((len(m.points), 3))
        per_point[rows] = acc
        n = per_point[m.vertex]
        n[~n.any(axis=1)] = (0.0, 0.0, 1.0)
        cache[key] = n
    return cache[key]


class _Parts:
    """Triangles gathered per material key, in world space."""

    def __init__(self):
        self.rows: dict = {}  # key -> [(positions, normals, uvs, position index, face start)]
        self.points: list = []
        self.offset = 0

    def add(self, m, matrix, keys, table, prim, normals_cache):
        from pxr import UsdGeom

        a, t = matrix[:3, :3], matrix[3, :3]
        world = m.points @ a + t
        normals = m.normals if m.normals is not None else _smooth(m, normals_cache, prim)
        from mtlstudio.preview.transforms import normal_matrix

        nrm = unit_rows(normals @ normal_matrix(a.T).T)
        vertex, order = m.vertex, np.arange(len(m.vertex))
        if np.linalg.det(a) < 0:  # a mirroring transform: the faces wind the other way round
            order = reversed_corners(m.counts)
            vertex, nrm = vertex[order], nrm[order]
        uv_of: dict = {}
        tri, face, first = fans(m.counts)
        key_tri = np.asarray(keys, object)[face] if len(face) else np.zeros(0, object)
        single = not UsdGeom.Mesh(prim).GetDoubleSidedAttr().Get()
        for key in dict.fromkeys(keys):
            pick = np.flatnonzero(key_tri == key)
            if not len(pick):
                continue
            varname = table[key][1]
            if varname not in uv_of:
                uv = primvar_corners(prim, varname, m)
                uv_of[varname] = uv[order, :2] if uv is not None and uv.shape[1] >= 2 else None
            rows = tri[pick].reshape(-1)
            uv = uv_of[varname]
            self.rows.setdefault((key, single), []).append((world[vertex[rows]], nrm[rows],
                                                  None if uv is None else uv[rows],
                                                  vertex[rows] + self.offset, first[pick]))
        self.points.append(world)
        self.offset += len(world)

    def model(self) -> ObjModel:
        parts = []
        for key, rows in self.rows.items():
            uvs = None
            if any(r[2] is not None for r in rows):
                uvs = np.vstack([r[2] if r[2] is not None else np.zeros((len(r[0]), 2)) for r in rows])
            parts.append(ObjPart(key, np.vstack([r[0] for r in rows]), uvs, np.vstack([r[1] for r in rows]),
                                 np.concatenate([r[3] for r in rows]), face_start=np.concatenate([r[4] for r in rows])))
        vertices = np.vstack(self.points) if self.points else np.zeros((0, 3))
        return ObjModel([], parts, vertices, [])


def _camera(stage, fit: Fit):
    """The stage's first camera (under its defaultPrim, else anywhere) in the preview's frame."""
    from pxr import Gf, Usd, UsdGeom

    root = stage.GetDefaultPrim() or stage.GetPseudoRoot()
    for prim in (*Usd.PrimRange(root), *(stage.Traverse() if root != stage.GetPseudoRoot() else ())):
        if not prim.IsA(UsdGeom.Camera):
            continue
        cam = UsdGeom.Camera(prim).GetCamera(Usd.TimeCode.Default())
        m = cam.transform
        pos = fit.point(m.Transform(Gf.Vec3d(0, 0, 0)))
        fwd = fit.direction(m.TransformDir(Gf.Vec3d(0, 0, -1)))
        up = fit.direction(m.TransformDir(Gf.Vec3d(0, 1, 0)))
        # a square image shows the whole of the camera's view: the wider of its two angles
        fov = max(cam.GetFieldOfView(Gf.Camera.FOVVertical), cam.GetFieldOfView(Gf.Camera.FOVHorizontal))
        if not (0.0 < fov < 180.0) or not np.isfinite(pos).all():
            continue
        return AssetCamera(pos, tuple(p + f for p, f in zip(pos, fwd)), up, float(fov), prim.GetPath().pathString)
    return None


def placed_lights(stage_lights, fit: Fit):
    """A stage's lights (``usd.lights.StageLights``) in the preview's frame: positions fitted, the
    1/d^2 lights brightened by 1/radius^2 so that what they light looks the same."""
    from mtlstudio.preview.scene import DIRECTIONAL

    out = []
    for lt in stage_lights.lights:
        if lt.type == DIRECTIONAL:
            out.append(replace(lt, vector=fit.direction(lt.vector)))
            continue
        k = 1.0 / fit.radius ** 2 if tuple(lt.attenuation) == (0.0, 0.0, 1.0) else 1.0
        out.append(replace(lt, vector=fit.point(lt.vector), spot_dir=fit.direction(lt.spot_dir),
                           color=tuple(c * k for c in lt.color)))
    return replace(stage_lights, lights=out)


def load_asset(path: str, *, scratch: str | None, allow_outside: bool = False, up: str = "auto", fit: bool = True,
               lights: bool = True) -> Asset:
    """Read a USD asset for the preview (check its composition first:
    ``usd.composition.check_composition``); ``up``: ``auto`` (the stage's upAxis), ``y`` or ``z``;
    textures of a usdz are taken out into ``scratch`` (None: the textures are not wanted).  Raises
    ``TooLarge`` or USD's errors."""
    from pxr import Usd, UsdGeom

    stage = Usd.Stage.Open(path, Usd.Stage.LoadAll)
    notes: list = []
    meshes = drawn_meshes(stage, notes)
    turned = (str(UsdGeom.GetStageUpAxis(stage)) if up == "auto" else up.upper()) == "Z"
    mats, parts, smooth, seen = _Materials(path, scratch, allow_outside, notes), _Parts(), {}, {}
    total = cage = 0
    for prim, matrix in meshes:
        key = prim.GetPrimInPrototype().GetPath() if prim.IsInstanceProxy() else prim.GetPath()
        if key not in seen:
            seen[key] = corners(prim, notes)
        m = seen[key]
        if m is None or not len(m.counts):
            continue
        total += len(m.vertex)
        if total > MAX_CORNERS:
            raise TooLarge(f"{display_text(path)}: more than {MAX_CORNERS:,} face corners to draw; too large to preview")
        cage += m.cage
        keys, table = _face_materials(prim, m, mats)
        parts.add(m, matrix, keys, table, prim, smooth)
    if cage:
        notes.append(f"{cage} subdivision surface(s) drawn as their control cage")
    model = parts.model()
    drawn, placed = fitted_parts(model, os.path.basename(path), fit=fit, turned=turned)
    for (_, single), mesh in drawn:
        mesh.single_sided = single  # (not doubleSided: its back faces are culled, as the schema asks)
    asset = Asset([(mats.surface(key), mesh) for (key, _), mesh in drawn], placed, _camera(stage, placed), None, notes)
    if lights:
        from mtlstudio.usd.lights import stage_lights

        found = stage_lights(path, allow_outside=allow_outside, scratch=scratch, stage=stage)
        asset.lights = placed_lights(found, placed)
        asset.notes += found.notes
    return asset


def asset_mesh(path: str, *, up: str = "auto", allow_outside: bool = False) -> tuple:
    """``(Mesh, AssetCamera or None, notes)``: a USD asset's meshes as one, to draw a material on
    (``render --mesh X.usdz``, the editor); ``CompositionError`` / ``ValueError`` say what is wrong."""
    from mtlstudio.mtl.resolver import read_input
    from mtlstudio.usd.composition import check_composition

    read_input(path)  # (a regular file within the size limit, or a clear OSError)
    check_composition(path, allow_outside=allow_outside)
    asset = load_asset(path, scratch=None, allow_outside=allow_outside, up=up, lights=False)
    if not asset.parts:
        raise ValueError("the stage has no mesh a viewer draws")
    return merged([m for _, m in asset.parts], path), asset.camera, asset.notes
