"""OBJ geometry as USD meshes: one Mesh per OBJ object (``o``), its faces in file order per material.

The polygons and shared points are the file's (quads stay quads, each vertex once per mesh).
Normals and ``st`` are written in the fewest values that say exactly the same (``compact``): one
per point (``vertex``) where every corner of a point agrees, one per face (``uniform``, normals of
flat faces), else one per corner (``faceVarying``), ``st`` then indexed (``primvars:st:indices``)
where that halves it.  A mesh with several materials gets a ``GeomSubset`` per material
(``materialBind`` family), each bound with ``MaterialBindingAPI``; a mesh whose faces lie in
several ``g`` groups gets a ``GeomSubset`` per group (``group`` family), named after it.  Faces
before any ``o`` make one mesh, ``mesh``.  Every mesh's arrays are
computed at once with numpy (slices per mesh) and drafted (``draft.py``): the arrays go to the
layer straight from numpy, the rest as text that usd-core parses in one call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtlstudio.geometry.obj_model import sorted_unique_index, unique_inverse
from mtlstudio.mtl.document import display_text
from mtlstudio.usd.draft import Prim, T
from mtlstudio.usd.mapping import FLT_MAX, UsedNames, identifier


@dataclass
class MeshArrays:
    """Every mesh's data, concatenated; mesh ``k`` owns the slices its ``*_at`` bounds give."""

    groups: list  # the object index (into model.objects, an ``o``) of each mesh (-1: none)
    corner_at: np.ndarray  # first corner of each sorted triangle
    face_at: np.ndarray  # first face of each sorted triangle
    starts: list  # first sorted triangle of each mesh
    stops: list
    point_at: np.ndarray  # first point of each mesh
    counts: np.ndarray  # corners of each face
    indices: np.ndarray  # face-vertex indices (per mesh: into its own points)
    face_part: np.ndarray  # the part (material) of each face
    face_group: np.ndarray  # the o / g index (into model.objects) of each face, -1: none
    points: np.ndarray  # float32
    normals: np.ndarray  # float32, face-varying
    uvs: np.ndarray  # float32, face-varying
    uv_known: np.ndarray  # bool, face-varying: whether the corner has a vt (a mesh without any gets no st)


def mesh_arrays(model, report) -> MeshArrays:
    """The meshes of a parsed OBJ.  Every triangle of every part, in part order, then sorted (stably)
    by object / group: a mesh's triangles are its parts' in part order, each part's in file order."""
    parts = model.parts
    tri_group = np.concatenate([p.triangle_group for p in parts]) if parts else np.zeros(0, np.int64)
    tri_part = np.concatenate([np.full(len(p.triangle_group), k) for k, p in enumerate(parts)]) if parts else \
        np.zeros(0, np.int64)
    all_pidx = np.concatenate([p.position_index for p in parts]) if parts else np.zeros(0, np.int64)
    all_start = np.concatenate([p.face_start for p in parts]) if parts else np.zeros(0, bool)
    all_nrm = np.vstack([p.normals for p in parts]) if parts else np.zeros((0, 3))
    all_uv = np.vstack([p.uvs if p.uvs is not None else np.zeros((len(p.positions), 2)) for p in parts]) \
        if parts else np.zeros((0, 2))
    all_known = np.concatenate([np.full(len(p.positions), p.uvs is not None) if p.uv_known is None else p.uv_known
                                for p in parts]) if parts else np.zeros(0, bool)
    owner = np.asarray(model.object_of_group() + [-1], np.int64)  # (index -1 -> the -1 at the end)
    tri_obj = owner[tri_group]
    order = np.argsort(tri_obj, kind="stable")
    groups, starts = sorted_unique_index(tri_obj[order])
    stops = np.r_[starts[1:], len(order)]
    # the OBJ's polygons again, for every mesh at once: a face's fan (0 1 2) (0 2 3) ... gives its
    # first triangle's three corners, then the last corner of each further triangle (a face's
    # triangles are together in file order, and stay so in the stable sort)
    start = all_start[order]
    keep = np.ones((len(order), 3), bool)
    keep[~start, :2] = False
    corners = (order[:, None] * 3 + np.arange(3))[keep]
    corner_at = np.r_[0, np.cumsum(np.where(start, 3, 1))]
    face_at = np.r_[0, np.cumsum(start)]
    counts_all = (np.bincount(np.cumsum(start) - 1, minlength=int(start.sum())) + 2).astype(np.int32)
    face_part = tri_part[order][start]
    face_group = tri_group[order][start]
    # shared points per mesh, as in the file: the vertices its faces use, each once, in file order
    nv = max(len(model.vertices), 1)
    mesh_of_corner = np.repeat(np.arange(len(groups)), np.diff(corner_at[np.r_[starts, len(order)]]))
    keys, fvi_all = unique_inverse(mesh_of_corner * nv + all_pidx[corners])
    point_at = np.searchsorted(keys, np.arange(len(groups) + 1) * nv)
    fvi_all = (fvi_all - point_at[mesh_of_corner]).astype(np.int32)
    P = np.take(model.vertices, keys % nv, axis=0)
    N, UV = np.take(all_nrm, corners, axis=0), np.take(all_uv, corners, axis=0)
    if max(np.abs(P).max(initial=0), np.abs(UV).max(initial=0), np.abs(N).max(initial=0)) > FLT_MAX:
        big = np.abs(P).max(axis=1) > FLT_MAX
        for g in range(len(groups)):  # which meshes, for the report
            if big[point_at[g]:point_at[g + 1]].any() or max(
                    np.abs(a[corner_at[starts[g]]:corner_at[stops[g]]]).max(initial=0) for a in (UV, N)) > FLT_MAX:
                name = model.objects[groups[g]] if groups[g] >= 0 else "mesh"
                report.warnings.append(f"{display_text(name)}: coordinates beyond float32 are written as "
                                       f"+-{FLT_MAX:.7g}")
        P, N, UV = (np.clip(a, -FLT_MAX, FLT_MAX) for a in (P, N, UV))
    P32, N32, UV32 = (np.ascontiguousarray(a, np.float32) for a in (P, N, UV))
    return MeshArrays(groups.tolist(), corner_at, face_at, starts.tolist(), stops.tolist(), point_at, counts_all,
                      fvi_all, face_part, face_group, P32, N32, UV32, np.take(all_known, corners))


def compact(corner_values: np.ndarray, fvi: np.ndarray, face_starts: np.ndarray, n_points: int):
    """Face-varying values (one per corner) in the fewest values that say exactly the same:
    ``(values, interpolation)``, ``vertex`` (one per point) where every corner of a point has the
    same value, ``uniform`` (one per face; ``face_starts``: each face's first corner) where every
    corner of a face has, whichever is shorter, else the corners' own (``faceVarying``).  Values
    are compared bit for bit (lossless), after -0 becomes 0 (a computed face normal's zeros carry
    the cross product's signs).  Column by column: numpy's 1-D gathers are 10x its 2-D ones."""
    corner_values = corner_values + corner_values.dtype.type(0)  # (-0 + 0 = +0; a copy)
    bits = corner_values.view(np.uint32)
    cols = [np.ascontiguousarray(bits[:, j]) for j in range(bits.shape[1])]
    # the shorter first: if it holds, it is the answer
    for how in ("vertex", "uniform") if n_points <= len(face_starts) else ("uniform", "vertex"):
        values = _per_point(cols, fvi, n_points) if how == "vertex" else _per_face(cols, face_starts)
        if values is not None:
            return values.view(corner_values.dtype), how
    return corner_values, "faceVarying"


def _per_point(cols: list, fvi: np.ndarray, n_points: int):
    """The value of each point, (n_points, k) bits, when all its corners agree; else None."""
    index = fvi.astype(np.intp)
    values = [np.zeros(n_points, np.uint32) for _ in cols]
    for v, c in zip(values, cols):
        v[index] = c  # (one corner's value per point: then every corner is compared with it)
    if all(np.array_equal(np.take(v, index), c) for v, c in zip(values, cols)):
        return np.stack(values, axis=1)
    return None


def _per_face(cols: list, face_starts: np.ndarray):
    """The value of each face, (faces, k) bits, when all its corners agree; else None."""
    inner = np.ones(len(cols[0]), bool)
    inner[face_starts] = False  # (corners after their face's first: each must equal the one before)
    if all(not (inner[1:] & (c[1:] != c[:-1])).any() for c in cols):
        return np.stack([np.take(c, face_starts) for c in cols], axis=1)
    return None


def indexed(values: np.ndarray):
    """``(unique values, indices)`` of a face-varying primvar when that is less than half the size
    (``primvars:st:indices``, as usdzconvert writes ``st``), else ``(values, None)``.  The unique
    values keep the order of their first use; bit-exact."""
    key = np.ascontiguousarray(values).view(np.uint64).reshape(-1)  # (two float32 = 8 bytes)
    order = np.argsort(key, kind="stable")
    ks = np.take(key, order)
    new = np.ones(len(ks), bool)
    new[1:] = ks[1:] != ks[:-1]
    first = order[new]  # (each value's first use: the sort is stable)
    if not len(values) or 2 * len(first) > len(values):
        return values, None
    inverse = np.empty(len(key), np.intp)
    inverse[order] = np.cumsum(new) - 1
    rank = np.empty(len(first), np.int32)
    by_use = np.argsort(first, kind="stable")
    rank[by_use] = np.arange(len(first), dtype=np.int32)
    return np.take(values, first[by_use], axis=0), np.take(rank, inverse)


class _MeshWriter:
    """Authors the meshes of one OBJ under ``/<Asset>/Geom``."""

    def __init__(self, model, paths: dict, report, double_sided: bool = True):
        self.model, self.paths, self.report = model, paths, report
        self.double_sided = double_sided

    @staticmethod
    def attr(prim, name, type_name, value, *, uniform=False, interpolation=None):
        a = prim.attr(name, type_name, value, uniform=uniform)
        if interpolation:
            a.info["interpolation"] = interpolation
        return a

    @staticmethod
    def bind(prim, material_path):
        prim.apply("MaterialBindingAPI")
        prim.rel("material:binding", material_path)

    def material_of(self, k):
        mname = self.model.parts[k].material
        if mname in self.paths:
            return self.paths[mname]
        if mname is not None and mname not in self.report.unbound:
            self.report.unbound.append(mname)  # (said by convert_obj: one line when a library was not read)
        return None

    def mesh(self, geom, name: str, arr: MeshArrays, k: int, used: set):
        """Mesh ``k`` of ``arr``: its points, faces, normals, st, and its material bindings."""
        a, b = arr.starts[k], arr.stops[k]
        c0, c1 = int(arr.corner_at[a]), int(arr.corner_at[b])
        f0, f1 = int(arr.face_at[a]), int(arr.face_at[b])
        p0, p1 = int(arr.point_at[k]), int(arr.point_at[k + 1])
        counts, fvi, M = arr.counts[f0:f1], arr.indices[c0:c1], arr.face_part[f0:f1]
        # (per mesh, not per material: a mesh without vt gets no st though its material's other meshes have uvs)
        has_uv = bool(arr.uv_known[c0:c1].any())
        P = arr.points[p0:p1]
        mesh = Prim(geom, identifier(name, used), "Mesh")
        if mesh.name != name:  # (the OBJ's own name, for the way back)
            mesh.info["displayName"] = display_text(name)
        self.attr(mesh, "subdivisionScheme", T.Token, "none", uniform=True)
        if self.double_sided:  # (OBJ has no sides, and real files are wound both ways)
            self.attr(mesh, "doubleSided", T.Bool, True, uniform=True)
        self.attr(mesh, "points", T.Point3fArray, P)
        self.attr(mesh, "faceVertexCounts", T.IntArray, counts)
        self.attr(mesh, "faceVertexIndices", T.IntArray, fvi)
        columns = np.ascontiguousarray(P.T)  # (numpy reduces rows of three slowly)
        self.attr(mesh, "extent", T.Float3Array, np.stack([columns.min(axis=1), columns.max(axis=1)]))
        face_starts = np.cumsum(counts) - counts
        values, how = compact(arr.normals[c0:c1], fvi, face_starts, len(P))
        self.attr(mesh, "normals", T.Normal3fArray, values, interpolation=how)
        if has_uv:
            values, how = compact(arr.uvs[c0:c1], fvi, face_starts, len(P))
            values, index = indexed(values) if how == "faceVarying" else (values, None)
            self.attr(mesh, "primvars:st", T.TexCoord2fArray, values, interpolation=how)
            if index is not None:
                self.attr(mesh, "primvars:st:indices", T.IntArray, index)
        names: set = UsedNames()  # (the subsets' names, both families)
        self.bind_materials(mesh, M, names)
        self.group_subsets(mesh, arr.face_group[f0:f1], names, name)

    def subset(self, mesh, name: str, family: str, faces, names: set):
        sub = Prim(mesh, identifier(name, names), "GeomSubset")
        if sub.name != name:  # (the OBJ's own name, for the way back: USD -> OBJ writes it)
            sub.info["displayName"] = display_text(name)
        self.attr(sub, "elementType", T.Token, "face", uniform=True)
        self.attr(sub, "familyName", T.Token, family, uniform=True)
        self.attr(sub, "indices", T.IntArray, np.flatnonzero(faces).astype(np.int32))
        return sub

    def bind_materials(self, mesh, M, names: set):
        """One material: bound on the mesh; several: a GeomSubset of its faces for each."""
        kinds = list(dict.fromkeys(M.tolist()))
        if len(kinds) == 1:
            m = self.material_of(kinds[0])
            if m is not None:
                self.bind(mesh, m)
            return
        self.attr(mesh, "subsetFamily:materialBind:familyType", T.Token, "nonOverlapping", uniform=True)
        mesh.apply("MaterialBindingAPI")
        for k in kinds:
            sub = self.subset(mesh, self.model.parts[k].material or "unbound", "materialBind", M == k, names)
            m = self.material_of(k)
            if m is not None:
                self.bind(sub, m)

    def group_subsets(self, mesh, G, names: set, mesh_name: str):
        """The mesh's ``g`` groups, a GeomSubset each (``group`` family), when it has two or more."""
        objects, kinds = self.model.objects, self.model.kinds
        groups = [g for g in dict.fromkeys(G.tolist()) if g >= 0 and kinds[g] == "g"]
        # (one group of all the faces is said too, unless it is the mesh's own name: o-less files
        # name their parts with g alone)
        if not groups or (len(groups) == 1 and bool((G == groups[0]).all()) and objects[groups[0]] == mesh_name):
            return
        self.attr(mesh, "subsetFamily:group:familyType", T.Token, "nonOverlapping", uniform=True)
        for g in groups:
            self.subset(mesh, objects[g], "group", G == g, names)


def write_meshes(model, root, paths: dict, report, *, double_sided: bool = True) -> None:
    """Every mesh of ``model`` under ``root``/Geom, bound to the material prims of ``paths``
    (MTL name -> prim path); ``double_sided``: ``doubleSided = true`` on each (an OBJ has no sides)."""
    arr = mesh_arrays(model, report)
    writer = _MeshWriter(model, paths, report, double_sided)
    used: set = UsedNames()
    geom = Prim(root, "Geom", "Scope")
    for k, g in enumerate(arr.groups):
        writer.mesh(geom, model.objects[g] if g >= 0 else "mesh", arr, k, used)
