"""The lights' handles in the viewport, the rig that follows the camera and the presets (issue 25,
item 10), against float64 math: a handle dragged to a pixel puts its light where its handle is
then drawn at that pixel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mtlstudio.app import light_handles as lh
from mtlstudio.app.state import AppState
from mtlstudio.preview.scene import Camera, Light

CAMERAS = [Camera(), Camera((2.0, 1.5, 2.0)), Camera((0.3, 2.9, 0.4)), Camera((-3.0, -1.0, -0.5), fov_deg=30.0)]


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("x,y", [(256, 256), (120, 130), (400, 330), (256, 40)])
def test_a_directional_handle_lands_under_the_pointer(camera, x, y):
    lt = Light("directional", (1.0, 1.0, 2.0))
    moved = lh.moved_to(lt, camera, 512, x, y)
    assert lh.mark(moved, camera, 512) == pytest.approx((x, y), abs=1e-6)
    assert np.linalg.norm(moved.vector) == pytest.approx(np.linalg.norm(lt.vector))  # (its length kept)


def test_a_directional_handle_outside_its_circle_is_edge_on():
    camera = Camera()
    moved = lh.moved_to(Light("directional", (0.0, 0.0, 1.0)), camera, 512, 511, 256)
    assert moved.vector[2] == pytest.approx(0.0, abs=1e-9) and moved.vector[0] > 0.99  # (toward +X, edge-on)


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("kind", ["point", "spot"])
def test_a_point_handle_moves_in_the_plane_facing_the_camera(camera, kind):
    from mtlstudio.preview.transforms import look_at

    lt = Light(kind, (0.5, 0.8, 0.6))
    view = np.asarray(look_at(camera.position, camera.target))
    depth = (view @ np.append(lt.vector, 1.0))[2]
    for x, y in [(30, 470), (256, 256), (300, 120)]:
        moved = lh.moved_to(lt, camera, 512, x, y)
        assert lh.mark(moved, camera, 512) == pytest.approx((x, y), abs=1e-6)
        assert (view @ np.append(moved.vector, 1.0))[2] == pytest.approx(depth)  # (same distance to the camera plane)
        assert moved.spot_dir == lt.spot_dir and moved.type == kind


def test_the_nearest_handle_within_reach_is_picked():
    camera = Camera()
    lights = [Light("directional", (0.0, 0.0, 1.0)), Light("point", (1.0, 0.0, 0.0))]
    x, y = lh.mark(lights[1], camera, 400)
    assert lh.picked(lights, camera, 400, x + 3, y - 2) == 1
    assert lh.picked(lights, camera, 400, 200, 200) == 0
    assert lh.picked(lights, camera, 400, 5, 5) is None


def test_the_orbit_rotation_takes_the_front_camera_to_the_orbit_camera():
    st = AppState.open(None)
    st.view.yaw, st.view.pitch, st.view.distance = 37.0, -21.0, 3.0
    rot = lh.orbit_rotation(st.view.yaw, st.view.pitch)
    assert rot @ np.array([0.0, 0.0, 3.0]) == pytest.approx(np.array(st.camera().position))
    assert rot @ rot.T == pytest.approx(np.eye(3))


def test_lights_that_follow_the_camera_light_every_side_alike():
    """A rig that follows the camera is where the front view had it, seen from any orbit."""
    st = AppState.open(None)
    def marks():
        return np.array([lh.mark(lt, st.camera(), 256) for lt in st.scene_lights()], np.float64)

    front = marks()
    st.view.lights_follow = True
    st.view.yaw, st.view.pitch = 120.0, 35.0
    assert marks() == pytest.approx(front, abs=1e-6)
    st.view.lights_follow = False
    assert np.abs(marks() - front).max() > 10


def test_the_presets_are_real_rigs():
    assert lh.PRESETS["studio"] == __import__("mtlstudio.preview.scene", fromlist=["x"]).DEFAULT_LIGHTS
    for name, rig in lh.PRESETS.items():
        assert rig and all(lt.diffuse > 0 and math.isfinite(sum(lt.vector)) for lt in rig), name


@pytest.mark.parametrize("v", [(1.0, 1.0, 2.0), (0.0, -1.0, 0.0001), (-3.0, 0.2, -0.1), (0.0, 0.0, 1.0)])
def test_azimuth_and_elevation_give_the_direction_back(v):
    az, el = lh.angles(v)
    back = lh.from_angles(az, el, float(np.linalg.norm(v)))
    assert back == pytest.approx(v, abs=1e-9)
