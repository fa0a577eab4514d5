"""What the GL renderer keeps between draws, one typed cache per kind of resource.

``ObjectCache`` keys a resource by the Python objects it was made for (a mesh, a program, a
decoded image) and by plain extra parts (``srgb``, ``clamp``...).  It holds the objects, so
that an id cannot be reused by another object while its entry lives, and it checks identity on
every look-up: a new mesh that happens to get a dead mesh's id never draws the dead one's
buffers.  ``forget(obj)`` hands back everything made for one object, to release."""

from __future__ import annotations

from typing import Generic, TypeVar

V = TypeVar("V")


class ObjectCache(Generic[V]):
    def __init__(self, name: str):
        self.name = name
        self._items: dict[tuple, tuple[tuple, V]] = {}

    @staticmethod
    def _key(objects: tuple, extra: tuple) -> tuple:
        return tuple(id(o) for o in objects) + tuple(extra)

    def get(self, objects: tuple, extra: tuple = ()) -> V | None:
        hit = self._items.get(self._key(objects, extra))
        if hit is None or any(a is not b for a, b in zip(hit[0], objects)):
            return None
        return hit[1]

    def put(self, objects: tuple, extra: tuple, value: V) -> V:
        self._items[self._key(objects, extra)] = (objects, value)
        return value

    def forget(self, obj) -> list[V]:
        """Remove and return every resource made for ``obj`` (alone or with other objects)."""
        gone = [k for k, (objects, _) in self._items.items() if any(o is obj for o in objects)]
        return [self._items.pop(k)[1] for k in gone]

    def values(self) -> list[V]:
        return [v for _, v in self._items.values()]

    def clear(self) -> list[V]:
        """Remove and return everything."""
        out = self.values()
        self._items.clear()
        return out

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"ObjectCache({self.name!r}, {len(self)} entries)"
