"""The editor's state: plain data and the edits on it, with no GUI or GL in sight.

Every edit goes through the MTL document model, so a save writes the smallest diff; undo and redo
keep whole-document snapshots (bytes), so they restore exactly what was there.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

from mtlstudio.mtl.check import check_document
from mtlstudio.mtl.document import EditError, parse
from mtlstudio.mtl.resolver import read_input
from mtlstudio.fileio import write_atomic
from mtlstudio.resources import sample_path
from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, MAX_LIGHTS_PER_TYPE, Camera, Light, Settings

SAMPLE = sample_path("studio.mtl")


@dataclass
class AppState:
    path: str
    doc: object = None
    selected: int = 0
    search: str = ""
    undo: list = field(default_factory=list)  # (document bytes, lights, ambient) before each edit
    redo: list = field(default_factory=list)
    saved: bytes = b""  # the bytes on disk as of the last load / save
    mtime: float = 0.0
    lights: list = field(default_factory=lambda: list(DEFAULT_LIGHTS))
    ambient: tuple = DEFAULT_AMBIENT
    settings: Settings = field(default_factory=lambda: Settings(size=512, msaa=1))
    mesh: str = "sphere"
    yaw: float = 0.0  # orbit camera, degrees
    pitch: float = 0.0
    distance: float = 3.0
    split: bool = False  # Blinn-Phong | Phong split-screen comparison
    message: str = ""
    reload_pending: bool = False

    # -- files ------------------------------------------------------------------------
    model: str | None = None  # the OBJ opened with its library, shown in the viewport
    own_materials: bool = True  # the OBJ drawn with each part's own material (else all with the selected one)

    @classmethod
    def open(cls, path: str | None) -> "AppState":
        """Open an MTL library, or an OBJ: then its first mtllib, with the model in the viewport."""
        model = None
        if path and path.lower().endswith(".obj"):
            from mtlstudio.geometry.obj import parse_obj
            from mtlstudio.mtl.library import library_paths

            libs = parse_obj(read_input(path)).mtllibs
            found = [p for _, p, _ in library_paths(path, libs) if p is not None]
            if not found:
                raise FileNotFoundError(f"{path}: it names no material library that exists")
            model, path = os.path.abspath(path), found[0]
        st = cls(path or SAMPLE)
        if model:
            st.model = st.mesh = model
        st.load()
        return st

    def model_parts(self, parts) -> list:
        """The viewport's ``(PreviewMaterial, Mesh)`` list for an OBJ read as ``[(usemtl name, Mesh)]``:
        each part with its own material from the library as edited (the first of a repeated name;
        the default material where the library has none), or, with ``own_materials`` off, every
        part with the selected material."""
        from mtlstudio.preview.material import PreviewMaterial
        from mtlstudio.preview.pipeline import prepare_material

        if not self.own_materials and self.material is not None:
            pm = prepare_material(self.material)[0]
            return [(pm, mesh) for _, mesh in parts]
        by_name: dict = {}
        for m in self.materials:
            by_name.setdefault(m.name, m)
        previews: dict = {}
        out = []
        for name, mesh in parts:
            m = by_name.get(name)
            if m is None:
                out.append((PreviewMaterial(), mesh))
                continue
            if name not in previews:
                previews[name] = prepare_material(m)[0]
            out.append((previews[name], mesh))
        return out

    def load(self):
        data = read_input(self.path)
        self.doc = parse(data)
        self.saved = data
        self.mtime = os.stat(self.path).st_mtime
        self.undo.clear()
        self.redo.clear()
        self.selected = min(self.selected, max(0, len(self.doc.materials) - 1))

    @property
    def dirty(self) -> bool:
        return self.doc.write() != self.saved

    def save(self, path: str | None = None):
        data = self.doc.write()
        write_atomic(path or self.path, data)
        if path is None or path == self.path:
            self.saved = data
            self.mtime = os.stat(self.path).st_mtime
        self.message = f"saved {os.path.basename(path or self.path)}"

    def changed_on_disk(self) -> bool:
        try:
            return os.stat(self.path).st_mtime != self.mtime
        except OSError:
            return False

    # -- selection ------------------------------------------------------------------------
    @property
    def materials(self):
        return self.doc.materials

    @property
    def material(self):
        mats = self.doc.materials
        return mats[self.selected] if mats else None

    def visible(self) -> list[int]:
        q = self.search.lower()
        return [i for i, m in enumerate(self.doc.materials) if q in m.display_name.lower()]

    # -- edits -----------------------------------------------------------------------------
    def _state(self):
        return self.doc.write(), tuple(self.lights), tuple(self.ambient)

    def snapshot(self):
        """Remember the document and the lights before an edit (once per drag: call it when a
        widget activates)."""
        now = self._state()
        if not self.undo or self.undo[-1] != now:
            self.undo.append(now)
            self.redo.clear()

    def _restore(self, saved):
        data, lights, ambient = saved
        if data != self.doc.write():
            self.doc = parse(data)
        self.lights, self.ambient = list(lights), tuple(ambient)
        self.selected = min(self.selected, max(0, len(self.doc.materials) - 1))

    def do_undo(self):
        if self.undo:
            self.redo.append(self._state())
            self._restore(self.undo.pop())

    def do_redo(self):
        if self.redo:
            self.undo.append(self._state())
            self._restore(self.redo.pop())

    def _edit(self, apply, snapshot: bool) -> bool:
        """Apply an edit to the selected material; False (and a message) when it is refused."""
        mat = self.material
        if mat is None:
            return False
        if snapshot:
            self.snapshot()
        try:
            apply(mat)
        except EditError as e:
            self.message = str(e)
            return False
        return True

    def set_value(self, key: str, value, *, snapshot: bool = True) -> bool:
        """Set a statement from a Python value (numbers, colours)."""
        return self._edit(lambda m: m.set(key, value), snapshot)

    def set_text(self, key: str, text: str) -> bool:
        """Set a statement from MTL value text (``-s 2 2 wood.png``)."""
        return self._edit(lambda m: m.set_text(key, text), True)

    def remove(self, key: str):
        if self.material is not None and key in self.material:
            self.snapshot()
            self.material.remove(key)

    def add_material(self, name: str):
        self.snapshot()
        try:
            self.doc.add_material(name)
        except EditError as e:
            self.message = str(e)
            return
        self.selected = len(self.doc.materials) - 1

    def duplicate(self, name: str):
        if self.material is None:
            return
        self.snapshot()
        try:
            new = self.doc.duplicate_material(self.material, name)
        except EditError as e:
            self.message = str(e)
            return
        self.selected = next(i for i, m in enumerate(self.doc.materials) if m == new)

    def rename(self, name: str):
        if self.material is None:
            return
        self.snapshot()
        try:
            self.material.rename(name)
        except EditError as e:
            self.message = str(e)

    def delete(self):
        if self.material is None:
            return
        self.snapshot()
        self.doc.remove_material(self.material)
        self.selected = max(0, min(self.selected, len(self.doc.materials) - 1))

    # -- what the panels show ----------------------------------------------------------------
    def diagnostics(self):
        return check_document(self.doc)

    def material_text(self) -> str:
        """The raw MTL text of the selected material's block."""
        mat = self.material
        if mat is None:
            return ""
        start, end = self.doc.block_range(mat)
        return "".join(ln.raw for ln in self.doc.lines[start:end]).encode("utf-8", "surrogateescape").decode(
            "utf-8", "replace")

    def camera(self) -> Camera:
        import math

        y, p = math.radians(self.yaw), math.radians(max(-89.0, min(89.0, self.pitch)))
        d = self.distance
        return Camera((d * math.sin(y) * math.cos(p), d * math.sin(p), d * math.cos(y) * math.cos(p)))

    def add_light(self, kind: str):
        defaults = {"directional": Light("directional", (1.0, 1.0, 1.0)),
                    "point": Light("point", (2.0, 2.0, 2.0), attenuation=(1.0, 0.0, 0.05)),
                    "spot": Light("spot", (0.0, 3.0, 3.0), spot_dir=(0.0, -1.0, -1.0))}
        if sum(1 for lt in self.lights if lt.type == kind) < MAX_LIGHTS_PER_TYPE:
            self.snapshot()
            self.lights.append(defaults[kind])

    def remove_light(self, index: int):
        self.snapshot()
        self.lights.pop(index)

    def set_light(self, index: int, light, *, snapshot: bool = False):
        if snapshot:
            self.snapshot()
        self.lights[index] = light
