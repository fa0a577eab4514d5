"""The meshes of a composed USD stage as a viewer draws them, in world space.

``drawn_meshes`` walks the stage from its ``defaultPrim`` (else the whole stage) through instance
proxies (native instancing), leaving out what a viewer leaves out: prims of ``proxy`` or ``guide``
purpose, invisible ones, inactive, abstract and undefined ones, and the prototypes beneath a
``PointInstancer``, which are drawn once per instance instead.  ``corners`` reads one
``UsdGeomMesh``: any face counts (``holeIndices`` faces left out, ``orientation = leftHanded``
turned right-handed), authored normals of any interpolation (Storm's rule: ignored on a
subdivision surface, which is drawn as its control cage), primvars by name, indexed or not.
Everything is plain numpy: ``usd/asset.py`` makes the parts of the preview from it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtlstudio.mtl.document import display_text

#: face-vertex corners of all drawn meshes together (instances counted): a larger asset is refused
MAX_CORNERS = 40_000_000


class TooLarge(ValueError):
    pass


@dataclass
class MeshCorners:
    """One mesh's polygons in its own space: corner ``c`` of the kept faces is point ``vertex[c]``."""

    points: np.ndarray  # (p, 3) float64
    counts: np.ndarray  # (f,) corners of each kept face, >= 3
    vertex: np.ndarray  # (c,) point of each corner, face by face, right-handed winding
    face: np.ndarray  # (f,) the face's index in the mesh (GeomSubset indices name these)
    order: np.ndarray  # (c,) each corner's index into the mesh's faceVertexIndices
    normals: np.ndarray | None  # (c, 3) authored normals per corner, or None (computed: smooth)
    cage: bool  # a subdivision surface (drawn as its control cage)
    n_faces: int = 0  # faces and face-vertex entries of the mesh as authored (uniform and faceVarying sizes)
    n_corners: int = 0


def _array(attr, dtype, shape=None):
    v = attr.Get() if attr else None
    a = np.asarray(v if v is not None else [], dtype)
    return a.reshape(shape) if shape is not None and a.size % shape[1] == 0 else a


def per_corner(values, how: str, m: MeshCorners, n_faces: int, n_corners: int) -> np.ndarray | None:
    """Values of one interpolation (``vertex``, ``varying``, ``faceVarying``, ``uniform``,
    ``constant``; flattened: a primvar's ``indices`` applied) at each kept corner, or None where
    there are none or the wrong number of them for the interpolation."""
    if values is None:
        return None
    v = np.asarray(values, np.float64)
    v = v[:, None] if v.ndim == 1 else v  # (a float primvar: one column)
    if v.ndim != 2 or not len(v) or not np.isfinite(v).all():
        return None
    if how in ("vertex", "varying"):
        return v[m.vertex] if len(v) >= len(m.points) else None
    if how == "faceVarying":
        return v[m.order] if len(v) == n_corners else None
    if how == "uniform":
        return np.repeat(v[m.face], m.counts, axis=0) if len(v) == n_faces else None
    return np.repeat(v[:1], len(m.vertex), axis=0)  # constant


def primvar_corners(prim, name: str, m: MeshCorners) -> np.ndarray | None:
    """The primvar ``name`` of a mesh at each kept corner (None: not there, or not well formed)."""
    from pxr import UsdGeom

    pv = UsdGeom.PrimvarsAPI(prim).GetPrimvar(name)
    if not pv or not pv.HasValue():
        return None
    return per_corner(pv.ComputeFlattened(), str(pv.GetInterpolation()), m, m.n_faces, m.n_corners)


def corners(prim, notes: list) -> MeshCorners | None:
    """A ``UsdGeomMesh`` as ``MeshCorners``; None (with a note) where its topology does not hold."""
    from pxr import UsdGeom

    mesh = UsdGeom.Mesh(prim)
    name = display_text(prim.GetPath().pathString)
    points = _array(mesh.GetPointsAttr(), np.float64, (-1, 3))
    counts = _array(mesh.GetFaceVertexCountsAttr(), np.int64)
    fvi = _array(mesh.GetFaceVertexIndicesAttr(), np.int64)
    if points.ndim != 2 or (len(fvi) and (fvi.min() < 0 or fvi.max() >= len(points))) or \
            (len(counts) and counts.min() < 0) or int(counts.sum()) != len(fvi):
        notes.append(f"mesh {name}: its faceVertexCounts and faceVertexIndices do not agree with its "
                     f"{len(points)} points; not drawn")
        return None
    if not np.isfinite(points).all():
        points = np.where(np.isfinite(points), points, 0.0)
        notes.append(f"mesh {name}: points that are not finite drawn at 0")
    keep = counts >= 3
    holes = _array(mesh.GetHoleIndicesAttr(), np.int64)
    keep[holes[(holes >= 0) & (holes < len(counts))]] = False
    starts = np.cumsum(counts) - counts
    kept = counts[keep]
    k = np.arange(int(kept.sum())) - np.repeat(np.cumsum(kept) - kept, kept)  # corner within its face
    if mesh.GetOrientationAttr().Get() == UsdGeom.Tokens.leftHanded:
        k = np.where(k == 0, 0, np.repeat(kept, kept) - k)  # (0, n-1, ..., 1): the other way round
    order = np.repeat(starts[keep], kept) + k
    scheme = mesh.GetSubdivisionSchemeAttr().Get()
    m = MeshCorners(points, kept, fvi[order], np.flatnonzero(keep), order, None, scheme != UsdGeom.Tokens.none,
                    len(counts), len(fvi))
    if not m.cage:  # (authored normals: primvars:normals first, as the schema says)
        n = primvar_corners(prim, "normals", m)
        if n is None and mesh.GetNormalsAttr().HasValue():
            n = per_corner(mesh.GetNormalsAttr().Get(), str(mesh.GetNormalsInterpolation()), m, len(counts), len(fvi))
        m.normals = n if n is not None and n.shape[1] == 3 else None
    return m


def fans(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(triangles (t, 3) of corner rows, face of each triangle, first of its face)``: each face of
    ``counts`` corners as its fan (0 1 2) (0 2 3) ...; ``geometry.triangulate`` ear-clips the
    concave ones."""
    n_tri = counts - 2
    face = np.repeat(np.arange(len(counts)), n_tri)
    j = np.arange(int(n_tri.sum())) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri)
    s = (np.cumsum(counts) - counts)[face]
    return np.stack([s, s + j + 1, s + j + 2], axis=1), face, j == 0


def reversed_corners(counts: np.ndarray) -> np.ndarray:
    """The corner order that winds every face the other way: (0, n-1, ..., 1)."""
    k = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
    return np.repeat(np.cumsum(counts) - counts, counts) + np.where(k == 0, 0, np.repeat(counts, counts) - k)


def _matrix(gf) -> np.ndarray:
    return np.array(gf, np.float64).reshape(4, 4)


def drawn_meshes(stage, notes: list) -> list:
    """``[(mesh prim, world matrix (4, 4), row vectors: p' = p M)]`` of every mesh a viewer draws
    (a ``PointInstancer``'s prototypes once per instance)."""
    from pxr import Usd, UsdGeom

    root = stage.GetDefaultPrim() or stage.GetPseudoRoot()
    cache = UsdGeom.XformCache(Usd.TimeCode.Default())
    out, other = [], {}
    it = iter(Usd.PrimRange(root, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)))
    for prim in it:
        if prim.IsA(UsdGeom.Imageable):
            img = UsdGeom.Imageable(prim)
            if img.GetPurposeAttr().Get() in (UsdGeom.Tokens.proxy, UsdGeom.Tokens.guide) or \
                    img.GetVisibilityAttr().Get() == UsdGeom.Tokens.invisible:
                it.PruneChildren()
                continue
        if prim.IsA(UsdGeom.PointInstancer):
            it.PruneChildren()
            out += _instances(prim, cache, notes)
        elif prim.IsA(UsdGeom.Mesh):
            out.append((prim, _matrix(cache.GetLocalToWorldTransform(prim))))
        elif prim.IsA(UsdGeom.Gprim):
            other[prim.GetTypeName()] = other.get(prim.GetTypeName(), 0) + 1
    if other:
        kinds = ", ".join(f"{n} {k}" for k, n in sorted(other.items()))
        notes.append(f"{kinds} prim(s) not drawn: the preview draws meshes (UsdGeomMesh) only")
    return out


def _instances(prim, cache, notes: list) -> list:
    """The meshes of a ``PointInstancer``'s prototypes, once per instance (nested instancers left out)."""
    from pxr import Usd, UsdGeom

    pi = UsdGeom.PointInstancer(prim)
    name = display_text(prim.GetPath().pathString)
    xforms = pi.ComputeInstanceTransformsAtTime(Usd.TimeCode.Default(), Usd.TimeCode.Default())
    protos = pi.GetPrototypesRel().GetForwardedTargets()
    index = _array(pi.GetProtoIndicesAttr(), np.int64)
    if xforms is None or len(xforms) != len(index):
        notes.append(f"PointInstancer {name}: its instances cannot be computed; not drawn")
        return []
    world = _matrix(cache.GetLocalToWorldTransform(prim))
    stage, out = prim.GetStage(), []
    for p, path in enumerate(protos):
        proto = stage.GetPrimAtPath(path)
        which = np.flatnonzero(index == p)
        if not proto or not len(which):
            continue
        meshes = []
        for q in Usd.PrimRange(proto, Usd.TraverseInstanceProxies(Usd.PrimDefaultPredicate)):
            if q.IsA(UsdGeom.PointInstancer) and q != prim:
                notes.append(f"PointInstancer {display_text(q.GetPath().pathString)}: nested in {name}; not drawn")
            elif q.IsA(UsdGeom.Mesh):
                meshes.append((q, _matrix(cache.ComputeRelativeTransform(q, proto)[0])))
        for i in which.tolist():
            inst = _matrix(xforms[i]) @ world
            out += [(q, rel @ inst) for q, rel in meshes]
    return out


def bindings(prim, m: MeshCorners) -> tuple:
    """``(the mesh's bound material, [(a materialBind GeomSubset's material, the kept faces it
    holds (indices into m.face))])``, as ``ComputeBoundMaterial`` resolves them with the
    ``preview`` purpose (direct and collection bindings, strength); materials may be invalid (unbound)."""
    from pxr import UsdShade

    binding = UsdShade.MaterialBindingAPI(prim)
    whole = binding.ComputeBoundMaterial(UsdShade.Tokens.preview)[0]
    where = np.full(int(m.face.max(initial=-1)) + 1, -1, np.int64)  # mesh face -> kept face
    where[m.face] = np.arange(len(m.face))
    subsets = []
    for subset in binding.GetMaterialBindSubsets():
        target = UsdShade.MaterialBindingAPI(subset.GetPrim()).ComputeBoundMaterial(UsdShade.Tokens.preview)[0]
        if not target:
            continue
        idx = np.asarray(subset.GetIndicesAttr().Get() or [], np.int64)
        idx = where[idx[(idx >= 0) & (idx < len(where))]]
        subsets.append((target, idx[idx >= 0]))
    return whole, subsets


def uv_primvar(material) -> str:
    """The primvar a material's textures read ``st`` from: the ``varname`` of its first
    ``UsdPrimvarReader_float2`` (followed through connections to the material's own inputs, as
    ``inputs:frame:stPrimvarName`` is written), else ``st``."""
    from pxr import Usd, UsdShade

    for prim in Usd.PrimRange(material.GetPrim()):
        shader = UsdShade.Shader(prim)
        if not shader or shader.GetIdAttr().Get() != "UsdPrimvarReader_float2":
            continue
        inp = shader.GetInput("varname")
        if not inp:
            continue
        for attr in inp.GetValueProducingAttributes():
            v = attr.Get()
            if v:
                return str(v)
    return "st"
