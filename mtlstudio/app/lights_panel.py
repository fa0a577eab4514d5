"""The Lights tab: the ambient colour, the environment, a preset rig, "light follows the camera",
and each light's fields.  Directions are an azimuth and an elevation in degrees (a drag turns
the light, it never jumps to where the field was clicked), positions are dragged at a hundredth
of a unit per pixel; Shift held drags at a tenth of that (fine, as in Blender), Ctrl+click
types a value.  A light's handle can also be dragged in the viewport (``light_handles.py``)."""

from __future__ import annotations

from dataclasses import replace

from mtlstudio.app.light_handles import PRESETS, angles, from_angles
from mtlstudio.app.state import AppState

ENVIRONMENTS = ("studio", "none")
#: every label of the tab (the widgets leave room for the longest: ``layout.labelled_width``)
LABELS = ("ambient", "environment", "turn (deg)", "exposure (EV)", "preset", "direction", "position", "colour",
          "diffuse (Id)", "specular (Is)", "kc kl kq", "aim", "cone (deg)")
DRAG_TIP = "Drag to change (Shift: a tenth of the speed, fine); Ctrl+click to type."


def fine(speed: float) -> float:
    """A drag's speed, a tenth with Shift held (ImGui's own Shift makes it 10x faster: undone)."""
    from imgui_bundle import imgui

    return speed * 0.01 if imgui.get_io().key_shift else speed


def _tip() -> None:
    from imgui_bundle import imgui

    if imgui.is_item_hovered():
        imgui.set_tooltip(DRAG_TIP)


def _direction(label: str, v, what: str) -> tuple[bool, tuple]:
    """A direction as azimuth / elevation drags (degrees); its length kept."""
    import math

    from imgui_bundle import imgui

    az, el = angles(v)
    changed, ae = imgui.drag_float2(label, [az, el], fine(0.5), -360.0, 360.0, "%.1f deg")
    if imgui.is_item_hovered():
        imgui.set_tooltip(f"{what}: azimuth (0 toward +Z, 90 toward +X) and elevation (90 straight up), in "
                          f"degrees. {DRAG_TIP}")
    length = math.sqrt(sum(float(c) * float(c) for c in v)) or 1.0
    return changed, from_angles(ae[0], ae[1], length)


def light_widgets(lt) -> tuple[dict, bool]:
    """The widgets of one light: ``(changed fields, a drag started)``."""
    from imgui_bundle import imgui

    activated = False
    kw = {}

    def edit(field, result):
        nonlocal activated
        activated |= imgui.is_item_activated()
        if result[0]:
            kw[field] = tuple(result[1]) if isinstance(result[1], list) else result[1]

    if lt.type == "directional":
        edit("vector", _direction("direction", lt.vector, "toward the light"))
    else:
        edit("vector", imgui.drag_float3("position", list(lt.vector), fine(0.01), -100.0, 100.0, "%.2f"))
        _tip()
    edit("color", imgui.color_edit3("colour", list(lt.color), imgui.ColorEditFlags_.float))
    edit("diffuse", imgui.drag_float("diffuse (Id)", lt.diffuse, fine(0.01), 0.0, 100.0, "%.2f"))
    _tip()
    edit("specular", imgui.drag_float("specular (Is)", lt.specular, fine(0.01), 0.0, 100.0, "%.2f"))
    _tip()
    if lt.type != "directional":
        edit("attenuation", imgui.drag_float3("kc kl kq", list(lt.attenuation), fine(0.005), 0.0, 10.0, "%.3f"))
        if imgui.is_item_hovered():
            imgui.set_tooltip("attenuation 1 / (kc + kl d + kq d^2). " + DRAG_TIP)
    if lt.type == "spot":
        edit("spot_dir", _direction("aim", lt.spot_dir, "where the spot shines"))
        edit("cone", imgui.drag_float2("cone (deg)", [lt.inner_deg, lt.outer_deg], fine(0.2), 0.0, 90.0, "%.1f"))
        _tip()
    if "cone" in kw:
        inner, outer = kw.pop("cone")
        kw["inner_deg"], kw["outer_deg"] = min(inner, outer), max(inner, outer)
    return kw, activated


def draw_lights(state: AppState, ui=None) -> None:
    from imgui_bundle import imgui

    from mtlstudio.app.layout import labelled_width
    from mtlstudio.app.panels import f32

    imgui.push_item_width(labelled_width(LABELS))  # (every label in view, however narrow the tab)
    changed, amb = imgui.color_edit3("ambient", list(state.view.ambient), imgui.ColorEditFlags_.float)
    if imgui.is_item_activated():
        state.snapshot()
    if changed:
        state.view.ambient = tuple(f32(a) for a in amb)
    draw_environment(state)
    draw_rig(state)
    for i, lt in enumerate(list(state.view.lights)):
        imgui.push_id(i)
        imgui.separator()
        imgui.text(f"{i}: {lt.type}")
        imgui.same_line()
        if imgui.small_button("remove"):
            state.remove_light(i)
            imgui.pop_id()
            break
        if imgui.is_item_hovered():
            imgui.set_tooltip("remove this light (undo gives it back)")
        kw, activated = light_widgets(lt)
        if activated:
            state.snapshot()
        if kw:
            state.set_light(i, replace(lt, **kw))
        imgui.pop_id()
    imgui.pop_item_width()


def draw_rig(state: AppState) -> None:
    """A preset rig, the lights to add, and "light follows the camera"."""
    from imgui_bundle import imgui

    from mtlstudio.app.layout import button_row

    names = list(PRESETS)
    c, i = imgui.combo("preset", 0, ["(choose a rig)"] + names)
    if c and i > 0:
        state.snapshot()
        state.view.lights = list(PRESETS[names[i - 1]])
        state.message = f"lights: the {names[i - 1]} rig"
    if imgui.is_item_hovered():
        imgui.set_tooltip("studio: the command line's key, fill and rim; three-point: key, fill and back; "
                          "top light; a point light. Undo gives the lights back.")
    added = button_row(["+ directional", "+ point", "+ spot"])  # (on two lines where the tab is narrow)
    if added:
        state.add_light(added[2:])
    _, state.view.lights_follow = imgui.checkbox("light follows the camera", state.view.lights_follow)
    if imgui.is_item_hovered():
        imgui.set_tooltip("The rig turns with the orbit, as lights on a camera rig do: the model is lit the same "
                          "way from every side. Off: the lights stay in the world.")


def draw_environment(state: AppState) -> None:
    """The environment light: studio or none, its turn about +Y and its intensity (what metals and
    illum 3-9 reflect, and what lights the UsdPreviewSurface view besides the lights)."""
    from imgui_bundle import imgui

    view = state.view
    c, i = imgui.combo("environment", ENVIRONMENTS.index(view.env) if view.env in ENVIRONMENTS else 0,
                       ["studio", "none"])
    if imgui.is_item_hovered():
        imgui.set_tooltip("studio: softboxes, a dome and a floor. Reflected by metals and by illum 3-9 (Ks x reflection); lights the UsdPreviewSurface "
                          "view (image-based lighting). The command line's --env")
    if c:
        view.env = ENVIRONMENTS[i]
    if view.env != "none":
        c, v = imgui.slider_float("turn (deg)", view.env_rotate, -180.0, 180.0)
        if c:
            view.env_rotate = float(v)
        import math

        ev = math.log2(view.env_intensity) if view.env_intensity > 0 else -8.0
        c, v = imgui.slider_float("exposure (EV)", ev, -8.0, 4.0, "%+.2f")
        if imgui.is_item_hovered():
            imgui.set_tooltip(f"the environment's strength in stops: intensity 2^EV = {view.env_intensity:.3g} "
                              "(the command line's --env-intensity); -8 is off")
        if c:
            view.env_intensity = 0.0 if v <= -8.0 else float(2.0 ** v)
