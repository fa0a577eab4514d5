"""USD -> OBJ + MTL: a USD asset's meshes as one OBJ beside its materials' MTL (``convert X.usdz
--format obj``).

The OBJ holds what a viewer draws (``usd/stage_mesh.py``: the ``defaultPrim``'s tree, instances
expanded, proxy and guide purposes left out), in world space, as polygons (faces stay the
polygons they were: an OBJ face may have any number of corners; ``holeIndices`` faces are left
out, left-handed faces wound right-handed).  An ``o`` per mesh prim (its ``displayName``, else its
name), a ``g`` per ``group`` GeomSubset, a ``usemtl`` per bound material (the MTL's names),
``vt`` from the primvar the material reads, ``vn`` where the mesh has authored normals (else
``s 1``: smooth, as a viewer computes them).  Faces bound to nothing come first; where that cannot
be (an unbound face after a bound one), or where a mesh shows ``displayColor``, they get a
material of their own in the MTL (``displayColor_<rrggbb>``: Kd and d of it).  A Z-up stage says so
in the OBJ's header (``# up axis: Z``), which ``--up auto`` reads."""

from __future__ import annotations

import io
import os

import numpy as np

from mtlstudio.mtl.document import display_text
from mtlstudio.usd.stage_mesh import bindings, corners, drawn_meshes, primvar_corners, reversed_corners, uv_primvar


def _name_bytes(text) -> bytes:
    return text if isinstance(text, bytes) else str(text).encode("utf-8", "surrogateescape")


def _obj_word(text) -> bytes:
    """A name as one OBJ word (a line break or NUL would end or break the statement)."""
    b = _name_bytes(text).replace(b"\r", b"_").replace(b"\n", b"_").replace(b"\0", b"_").strip()
    return b or b"_"


class _Bindings:
    """Each face's material name (as the MTL has it), and the materials made for unbound faces."""

    def __init__(self, names: dict):
        self.names = names  # material prim path -> the MTL name
        self.made: dict = {}  # name -> MTL bytes of a material made for displayColor / unbound faces
        self.varnames: dict = {}

    def of_faces(self, prim, m) -> list:
        whole, subsets = bindings(prim, m)
        out = [self._name(whole, prim, m)] * len(m.face)
        for target, faces in subsets:
            name = self._name(target, prim, m)
            for f in faces.tolist():
                out[f] = name
        return out

    def _name(self, material, prim, m):
        if material and material.GetPath().pathString in self.names:
            path = material.GetPath().pathString
            self.varnames.setdefault(self.names[path], uv_primvar(material))
            return self.names[path]
        c = primvar_corners(prim, "displayColor", m)
        if c is None or c.shape[1] < 3:
            return None  # unbound, and nothing to show but a viewer's grey
        a = primvar_corners(prim, "displayOpacity", m)
        rgb = np.clip(c[:, :3].mean(axis=0), 0.0, 1.0)
        alpha = float(np.clip(a[:, 0].mean(), 0.0, 1.0)) if a is not None else 1.0
        name = "displayColor_" + "".join(f"{round(float(x) * 255):02x}" for x in rgb) + \
            (f"_{round(alpha * 255):02x}" if alpha < 1 else "")
        self.made.setdefault(name, (f"newmtl {name}\n# displayColor of an unbound mesh\nKd {rgb[0]:.6g} "
                                    f"{rgb[1]:.6g} {rgb[2]:.6g}\n" + (f"d {alpha:.6g}\n" if alpha < 1 else ""))
                             .encode())
        return name

    def unbound(self) -> str:
        self.made.setdefault("unbound", b"newmtl unbound\n# faces bound to no material (a viewer's grey)\n"
                                        b"Kd 0.5 0.5 0.5\n")
        return "unbound"


def _groups_of(prim, m) -> list:
    """Each kept face's ``group`` GeomSubset name (None: in none)."""
    from pxr import UsdGeom

    out = [None] * len(m.face)
    where = {int(f): i for i, f in enumerate(m.face.tolist())}
    for subset in UsdGeom.Subset.GetGeomSubsets(UsdGeom.Imageable(prim), UsdGeom.Tokens.face, "group"):
        name = subset.GetPrim().GetDisplayName() or subset.GetPrim().GetName()
        for f in (subset.GetIndicesAttr().Get() or ()):
            if int(f) in where:
                out[where[int(f)]] = name
    return out


class _Writer:
    def __init__(self, out):
        self.out, self.v, self.vt, self.vn = out, 0, 0, 0

    def block(self, word: str, rows: np.ndarray) -> None:
        """``word x y z`` lines: each number the shortest text of its float32 where it is one (as
        USD holds points, normals and st: -0.6, not -0.600000024), else 10 digits."""
        if not len(rows):
            return
        f32 = rows.astype(np.float32)
        text = f32.astype(str) if np.array_equal(f32.astype(np.float64), rows) else \
            np.char.mod("%.10g", rows)
        self.out.write(("\n".join(f"{word} " + " ".join(r) for r in text.tolist()) + "\n").encode())

    def faces(self, vi, ti, ni, counts) -> None:
        """``f`` lines of polygons (1-based indices per corner; ``ti`` / ``ni`` None: not written)."""
        cols = [vi] + [x for x in (ti, ni) if x is not None]
        how = "{}" if len(cols) == 1 else ("{}/{}" if ni is None else "{}//{}" if ti is None else "{}/{}/{}")
        at = 0
        corner = np.stack(cols, axis=1)
        lines = []
        for n in counts.tolist():
            lines.append("f " + " ".join(how.format(*c) for c in corner[at:at + n].tolist()))
            at += n
        self.out.write(("\n".join(lines) + "\n").encode())


def _identity(a: np.ndarray) -> bool:
    return bool(np.array_equal(a, np.eye(3)))


def _mesh(w: _Writer, prim, matrix, m, bind: _Bindings, current: list) -> None:
    """One mesh: its points, st and normals, then its faces per material (unbound ones first)."""
    from mtlstudio.geometry.obj_model import unique_inverse, unit_rows
    from mtlstudio.preview.transforms import normal_matrix

    a = matrix[:3, :3]
    w.out.write(b"o " + _obj_word(prim.GetDisplayName() or prim.GetName()) + b"\n")
    used, vertex = unique_inverse(m.vertex)
    w.block("v", m.points[used] @ a + matrix[3, :3])
    order = np.arange(len(m.vertex))
    if np.linalg.det(a) < 0:  # a mirroring transform: the faces wind the other way round
        order = reversed_corners(m.counts)
    vn = None
    if m.normals is not None:
        n = m.normals if _identity(a) else unit_rows(m.normals @ normal_matrix(a.T).T)
        values, vn = np.unique(n, axis=0, return_inverse=True)
        vn = vn.reshape(-1)
        w.block("vn", values)
    else:
        w.out.write(b"s 1\n")
    names, groups = bind.of_faces(prim, m), _groups_of(prim, m)
    starts = np.cumsum(m.counts) - m.counts
    # unbound faces first (before any usemtl), then faces in no group (before any g), then by group and material
    keys = sorted(range(len(names)), key=lambda i: (names[i] is not None, groups[i] or "", names[i] or ""))
    uv_rows: dict = {}
    chunks: dict = {}
    for i in keys:
        chunks.setdefault((names[i], groups[i]), []).append(i)
    in_group = False
    for (name, group), faces in chunks.items():
        corner = np.concatenate([order[starts[f]:starts[f] + m.counts[f]] for f in faces])
        if name != current[0]:
            if name is None:  # (an unbound face after a bound one: its own material)
                name = bind.unbound()
            if name != current[0]:
                w.out.write(b"usemtl " + _obj_word(name) + b"\n")
                current[0] = name
        if group is not None or in_group:  # (faces in no group after a group's: the object's own again)
            w.out.write(b"g " + _obj_word(group if group is not None else prim.GetDisplayName() or prim.GetName())
                        + b"\n")
            in_group = group is not None
        varname = bind.varnames.get(name, "st")
        if varname not in uv_rows:
            uv = primvar_corners(prim, varname, m)
            uv_rows[varname] = None
            if uv is not None and uv.shape[1] >= 2:
                values, inv = np.unique(uv[:, :2], axis=0, return_inverse=True)
                w.block("vt", values)
                uv_rows[varname] = inv.reshape(-1) + w.vt + 1
                w.vt += len(values)
        ti = uv_rows[varname]
        w.faces(vertex[corner] + w.v + 1, None if ti is None else ti[corner],
                None if vn is None else vn[corner] + w.vn + 1, m.counts[faces])
    w.v += len(used)
    w.vn += 0 if vn is None else int(vn.max(initial=-1)) + 1


def usd_to_obj(usd_path: str, obj_path: str, *, roughness: str | None = None, allow_outside: bool = False,
               convention: str = "auto") -> list[str]:
    """Write a USD asset as ``obj_path`` and its materials as the MTL beside it (same stem;
    textures of a usdz taken out beside them); returns warnings."""
    from pxr import Usd, UsdGeom

    from mtlstudio.fileio import write_atomic
    from mtlstudio.usd.import_checks import mtl_name_of
    from mtlstudio.usd.importer import usd_to_mtl
    from mtlstudio.usd.surface_network import material_prims

    mtl_path = os.path.splitext(obj_path)[0] + ".mtl"
    warnings = usd_to_mtl(usd_path, mtl_path, roughness=roughness, allow_outside=allow_outside,
                          convention=convention)
    stage = Usd.Stage.Open(usd_path)
    names = {}
    for prim in material_prims(stage):
        names.setdefault(prim.GetPath().pathString, mtl_name_of(prim))
    notes: list = []
    bind = _Bindings(names)
    out = io.BytesIO()
    up = str(UsdGeom.GetStageUpAxis(stage))
    out.write(f"# converted from {os.path.basename(usd_path)} by mtlstudio; up axis: {up}; meters per unit: "
              f"{UsdGeom.GetStageMetersPerUnit(stage):g}\n".encode("utf-8", "surrogateescape"))
    out.write(b"mtllib " + _name_bytes(os.path.basename(mtl_path)) + b"\n")
    w, current, seen = _Writer(out), [None], {}
    meshes = drawn_meshes(stage, notes)
    meshes.sort(key=lambda pm: not _all_unbound(pm[0]))  # (unbound meshes first: before any usemtl)
    for prim, matrix in meshes:
        key = prim.GetPrimInPrototype().GetPath() if prim.IsInstanceProxy() else prim.GetPath()
        if key not in seen:
            seen[key] = corners(prim, notes)
        if seen[key] is not None and len(seen[key].counts):
            _mesh(w, prim, matrix, seen[key], bind, current)
    if bind.made:
        with open(mtl_path, "rb") as f:
            data = f.read()
        write_atomic(mtl_path, data + b"".join(b"\n" + v for v in bind.made.values()))
    write_atomic(obj_path, out.getvalue())
    return warnings + [display_text(n) for n in notes]


def _all_unbound(prim) -> bool:
    from pxr import UsdShade

    binding = UsdShade.MaterialBindingAPI(prim)
    return not binding.ComputeBoundMaterial(UsdShade.Tokens.preview)[0] and not binding.GetMaterialBindSubsets()

