"""The lights in the viewport, as plain math (no GL, no window): where each light's handle is
drawn over the picture, where a handle dragged to a pixel puts its light, the rig that follows
the camera, and the presets.

A directional light's handle sits at its direction seen from the camera, 0.9 of the way from
the picture's centre to its edge (a light straight at the viewer is the centre); dragging it
turns the light so that its direction is seen under the pointer (in front of the model inside
that circle, edge-on outside it).  A point or spot light's handle is its position projected;
dragging it moves the light in the plane through it that faces the camera, so its distance to
the camera's plane stays.  With "light follows the camera" the rig is given in the front view's
frame and turned with the orbit (``orbit_rotation``), as a light on a camera rig is."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from mtlstudio.preview.scene import DEFAULT_LIGHTS, DIRECTIONAL, Light

HANDLE_PX = 9.0  # how close to a handle a press picks it up
EDGE = 0.9  # a directional handle's circle, of the picture's half size

#: the rigs the Lights tab offers; "studio" is the command line's default
PRESETS: dict[str, tuple[Light, ...]] = {
    "studio": DEFAULT_LIGHTS,
    "three-point": (
        Light(DIRECTIONAL, (1.0, 1.2, 1.6), (1.0, 0.96, 0.9), diffuse=1.0, specular=1.0),  # key
        Light(DIRECTIONAL, (-1.6, 0.3, 1.0), (0.85, 0.9, 1.0), diffuse=0.35, specular=0.1),  # fill
        Light(DIRECTIONAL, (-0.4, 1.0, -2.0), (1.0, 1.0, 1.0), diffuse=0.6, specular=0.8),  # back
    ),
    "top light": (Light(DIRECTIONAL, (0.0, 1.0, 0.15), diffuse=1.0, specular=1.0),),
    "point light": (Light("point", (1.5, 1.5, 2.0), attenuation=(1.0, 0.0, 0.05), diffuse=1.2),),
}


def orbit_rotation(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    """The turn that takes the front view (camera on +Z) to the orbit camera: Ry(yaw) Rx(-pitch)."""
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    ry = np.array([[math.cos(y), 0.0, math.sin(y)], [0.0, 1.0, 0.0], [-math.sin(y), 0.0, math.cos(y)]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(p), math.sin(p)], [0.0, -math.sin(p), math.cos(p)]])  # Rx(-pitch)
    return ry @ rx


def turned(light: Light, rot: np.ndarray) -> Light:
    """``light`` turned by ``rot`` (its direction or position, and a spot's aim)."""
    def t(v):
        return tuple(float(x) for x in rot @ np.asarray(v, np.float64))

    return replace(light, vector=t(light.vector), spot_dir=t(light.spot_dir))


def followed(lights, yaw: float, pitch: float) -> tuple[Light, ...]:
    """The rig as the scene sees it when it follows the camera."""
    rot = orbit_rotation(yaw, pitch)
    return tuple(turned(lt, rot) for lt in lights)


def _view(camera) -> np.ndarray:
    from mtlstudio.preview.transforms import look_at

    return np.asarray(look_at(camera.position, camera.target), np.float64)


def mark(light: Light, camera, size: int) -> tuple[float, float] | None:
    """Where ``light``'s handle is in the picture's pixels (y down), or None (behind the camera)."""
    from mtlstudio.preview.transforms import perspective, safe_unit

    view = _view(camera)
    if light.type == DIRECTIONAL:
        d = view[:3, :3] @ np.asarray(safe_unit(light.vector), np.float64)
        return size / 2 * (1 + EDGE * d[0]), size / 2 * (1 - EDGE * d[1])
    clip = np.asarray(perspective(camera.fov_deg), np.float64) @ view @ np.append(np.asarray(light.vector, np.float64),
                                                                                   1.0)
    if clip[3] <= 1e-9:
        return None
    ndc = clip[:2] / clip[3]
    return size / 2 * (1 + ndc[0]), size / 2 * (1 - ndc[1])


def moved_to(light: Light, camera, size: int, x: float, y: float) -> Light:
    """``light`` with its handle dragged to pixel ``(x, y)`` (see the module's rule)."""
    view = _view(camera)
    rot = view[:3, :3]
    if light.type == DIRECTIONAL:
        dx, dy = (2.0 * x / size - 1.0) / EDGE, (1.0 - 2.0 * y / size) / EDGE
        r2 = dx * dx + dy * dy
        if r2 > 1.0:
            dx, dy, dz = dx / math.sqrt(r2), dy / math.sqrt(r2), 0.0
        else:
            dz = math.sqrt(1.0 - r2)
        length = float(np.linalg.norm(light.vector)) or 1.0  # (its length as it was)
        world = rot.T @ np.array([dx, dy, dz]) * length
        return replace(light, vector=tuple(float(v) for v in world))
    eye = view @ np.append(np.asarray(light.vector, np.float64), 1.0)
    depth = -eye[2] if eye[2] < -1e-6 else 1.0  # (a light behind the camera comes in front of it)
    half = math.tan(math.radians(camera.fov_deg) / 2.0)
    ndc_x, ndc_y = 2.0 * x / size - 1.0, 1.0 - 2.0 * y / size
    point = np.array([ndc_x * half * depth, ndc_y * half * depth, -depth])
    world = rot.T @ (point - view[:3, 3])
    return replace(light, vector=tuple(float(v) for v in world))


def picked(lights, camera, size: int, x: float, y: float) -> int | None:
    """The light whose handle is nearest pixel ``(x, y)``, within ``HANDLE_PX``."""
    best, index = HANDLE_PX, None
    for i, lt in enumerate(lights):
        m = mark(lt, camera, size)
        if m is not None:
            d = math.hypot(m[0] - x, m[1] - y)
            if d <= best:
                best, index = d, i
    return index


def angles(v) -> tuple[float, float]:
    """``(azimuth, elevation)`` in degrees of a direction (azimuth 0 toward +Z, 90 toward +X)."""
    x, y, z = (float(c) for c in v)
    r = math.sqrt(x * x + y * y + z * z) or 1.0
    return math.degrees(math.atan2(x, z)), math.degrees(math.asin(max(-1.0, min(1.0, y / r))))


def from_angles(azimuth: float, elevation: float, length: float = 1.0) -> tuple[float, float, float]:
    a, e = math.radians(azimuth), math.radians(max(-90.0, min(90.0, elevation)))
    return (length * math.cos(e) * math.sin(a), length * math.sin(e), length * math.cos(e) * math.cos(a))


__all__ = ["HANDLE_PX", "PRESETS", "angles", "followed", "from_angles", "mark", "moved_to", "orbit_rotation",
           "picked", "turned"]
