"""The editor's panels: plain functions of the ``AppState`` (and the editor's transient UI state) that
draw ImGui widgets and never touch GL.

The inspector is built from the statement table: every row with a ``Widget`` gets its widget, in
table order, labelled ``"<keyword>  <label>"``, with the row's tooltip; a new row shows here
with no other change.
"""

from __future__ import annotations

import os

from mtlstudio.app import outside
from mtlstudio.app.colours import TOOLTIP as COLOUR_TOOLTIP
from mtlstudio.app.colours import from_display, rounded, to_display
from mtlstudio.app.state import AppState
from mtlstudio.mtl import statements as st
from mtlstudio.preview.scene import replace_settings



def f32(x) -> float:
    """ImGui edits in float32: keep the shortest decimal that float32 value stands for (0.9, not
    0.8999999761581421), so the saved file reads as the artist typed or dragged it."""
    import numpy as np

    return float(str(np.float32(x)))


def widget_label(row: st.Statement) -> str:
    """``Kd  Diffuse``; a statement the Blinn-Phong preview does not show says so (``Pr  Roughness
    (USD)``, "USD only" in its tooltip): dragging it changes the USD export, not the picture."""
    usd_only = row.widget is not None and not row.widget.preview
    return f"{row.keyword}  {row.label}" + (" (USD)" if usd_only else "")


def inspector_rows(kind: str | None = None) -> list[st.Statement]:
    """The rows the inspector shows (of one widget kind), in table order."""
    return [r for r in st.STATEMENTS if r.widget is not None and (kind is None or r.widget.kind == kind)]


def draw_materials(state: AppState, ui) -> None:
    from imgui_bundle import imgui

    found = state.checked()  # (once a frame: the banner, the outside buttons and the markers share it)
    said = state.banner(found)
    if said:  # (why the list shows less than the file holds: never an empty library without a word)
        imgui.push_text_wrap_pos(0.0)
        imgui.text_colored(imgui.ImVec4(1.0, 0.55, 0.3, 1.0), said)
        imgui.pop_text_wrap_pos()
    if state.outside_said(found):  # maps outside the folder, not previewed: say so, with the two ways out
        if imgui.small_button("Copy them beside the library"):
            ui.copy_outside_maps()
        imgui.same_line()
        if imgui.small_button("Read outside for this library"):
            outside.switch(state, True)
    from mtlstudio.app.layout import button_lines, button_row, labelled_width

    imgui.push_item_width(labelled_width(("search", "name")))
    _, state.search = imgui.input_text("search", state.search)
    flags = state.flags(found)
    colours = {"error": imgui.ImVec4(1.0, 0.35, 0.3, 1.0), "warning": imgui.ImVec4(1.0, 0.8, 0.3, 1.0)}
    shown = state.visible()
    materials = state.materials
    # the list scrolls in a child of its own, above the add / rename / delete row; only the rows in
    # view are made (a library may have thousands of materials)
    buttons = ["add", "duplicate", "rename", "delete"]  # (on as many lines as the panel's width needs)
    lines = len(button_lines(buttons, imgui.get_content_region_avail().x))
    footer = (1 + lines) * imgui.get_frame_height_with_spacing() + imgui.get_style().item_spacing.y
    imgui.begin_child("material list", imgui.ImVec2(0, -footer))
    clipper = imgui.ListClipper()
    clipper.begin(len(shown))
    while clipper.step():
        for i in shown[clipper.display_start:clipper.display_end]:
            _material_row(state, ui, materials[i], i, flags.get(i), colours)
    clipper.end()
    imgui.end_child()
    imgui.separator()
    _, ui.new_name = imgui.input_text("name", ui.new_name)
    imgui.pop_item_width()
    name = ui.new_name.strip()
    clicked = button_row(buttons)
    if clicked == "delete":
        state.delete()
    elif clicked and name:
        {"add": state.add_material, "duplicate": state.duplicate, "rename": state.rename}[clicked](name)


def _material_row(state: AppState, ui, m, i: int, flag, colours) -> None:
    """One row of the material list: its small preview, its name (marked when the check has
    something to say about it)."""
    from imgui_bundle import imgui

    glo = ui.material_thumbnail(i)
    side = 20.0 * imgui.get_style().font_scale_main  # (as the UI scale makes the text)
    if glo is not None:  # a small preview (the list fills them in over frames)
        imgui.image(imgui.ImTextureRef(glo), imgui.ImVec2(side, side), imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))
    else:
        imgui.dummy(imgui.ImVec2(side, side))
    imgui.same_line()
    if flag:  # a marker on the materials the check has something to say about (see Diagnostics)
        imgui.push_style_color(imgui.Col_.text, colours[flag])
    text = f"{'! ' if flag == 'error' else '? ' if flag else ''}{ui.shown_name(m.display_name)}"
    if imgui.selectable(f"{text}##{i}", i == state.selected)[0]:
        state.selected = i
    if imgui.is_item_hovered() and imgui.get_item_rect_max().x < imgui.get_item_rect_min().x + \
            imgui.calc_text_size(text).x:  # (a name cut off at the panel's edge: the whole of it)
        imgui.set_tooltip(ui.shown_name(m.display_name))
    if flag:
        imgui.pop_style_color()
        if imgui.is_item_hovered():
            imgui.set_tooltip(f"this material has {flag}s: see the Diagnostics tab")


def _tooltip(row: st.Statement) -> None:
    from imgui_bundle import imgui

    if imgui.is_item_hovered():
        kind = row.widget.kind if row.widget is not None else None
        extra = f"\n{COLOUR_TOOLTIP}" if kind == "colour" else \
            "\nCtrl+click (or double-click) to type an exact value." if kind in ("slider", "log-slider") else ""
        if kind == "log-slider":
            extra += (" Dragging moves it by 1 % of its value per pixel; hold Shift for a tenth of that (fine), "
                      "Ctrl to snap to round values (as in Blender).")
        imgui.set_tooltip(row.tooltip + extra)


def drag_speed(x: float) -> float:
    """A drag field's speed per pixel: 1 % of the value, a tenth of that with Shift held (Blender's
    fine adjustment; ImGui itself makes Shift 10x faster, which this undoes and inverts)."""
    from imgui_bundle import imgui

    speed = max(0.05, abs(x) * 0.01)
    return speed * 0.01 if imgui.get_io().key_shift else speed


def snapped(x: float) -> float:
    """A dragged value with Ctrl held, snapped as Blender snaps: to 1 below 100, to 10 below 1000,
    to 100 above."""
    step = 1.0 if abs(x) < 100 else 10.0 if abs(x) < 1000 else 100.0
    return round(x / step) * step


def _value_widget(state: AppState, row: st.Statement) -> None:
    """One colour, slider, combo or checkbox for a row, editing the selected material."""
    from imgui_bundle import imgui

    mat, key, w = state.material, row.keyword, row.widget
    v = mat.get(key)
    unset = key not in mat
    if unset:  # not in the file: its default, dimmed (editing it adds the statement; "+" adds it as it is)
        imgui.push_style_var(imgui.StyleVar_.alpha, 0.55)
    activated = False
    if w.kind == "colour":
        changed, value, activated = _colour_fields(row, list(v.rgb) if v is not None else list(row.default))
    elif w.kind == "log-slider":  # (Ns: a drag that moves by 1 % of the value per pixel, so 30 px is
        # about a third more, not the tenfold jump a logarithmic slider over 0..10000 made)
        x = float(v if v is not None else row.default)
        changed, x = imgui.drag_float(widget_label(row), x, drag_speed(x), w.range[0], w.range[1],
                                      "%.4g", imgui.SliderFlags_.always_clamp)
        value = f32(snapped(x) if changed and imgui.get_io().key_ctrl else x)
    elif w.kind == "slider":
        x = v.factor if hasattr(v, "factor") else (v if v is not None else row.default)
        changed, x = imgui.slider_float(widget_label(row), float(x), w.range[0], w.range[1], "%.4g")
        value = f32(x)
    elif w.kind == "combo":
        current = row.default if v is None else v
        models, items = illum_choices(current)
        changed, index = fitted_combo(key, models.index(current), items)
        value = models[index]
    else:  # flag
        changed, value = imgui.checkbox(widget_label(row), bool(row.default if v is None else v))
    dragged = w.kind in ("colour", "slider", "log-slider")
    if dragged and (activated or imgui.is_item_activated()):
        state.snapshot()  # one undo step for a whole drag
    _tooltip(row)
    if unset:
        imgui.pop_style_var()
    if changed:
        state.set_value(key, value, snapshot=not dragged)
    _set_or_unset(state, row, unset)


def roughness_control(state: AppState) -> None:
    """Ns as the roughness the USD export writes for it (its own mapping: Beckmann, or Blender's
    formula for a Blender library), so an artist can think in roughness; dragging it sets Ns."""
    from imgui_bundle import imgui

    from mtlstudio.mtl.semantics import convention
    from mtlstudio.usd.mapping import ns_from_roughness, roughness_from_ns

    mat = state.material
    mode = "blender" if convention(state.library.doc) == "blender" else "beckmann"
    ns = mat.get("Ns")
    shown = roughness_from_ns(float(ns) if ns is not None else 0.0, mode)
    if ns is None:
        imgui.push_style_var(imgui.StyleVar_.alpha, 0.55)
    changed, r = imgui.slider_float("roughness (sets Ns)", shown, 0.0, 1.0, "%.3f")
    if ns is None:
        imgui.pop_style_var()
    if imgui.is_item_activated():
        state.snapshot()
    if imgui.is_item_hovered():
        pr = "  The material has Pr: the export writes Pr as its roughness." if "Pr" in mat else ""
        imgui.set_tooltip(f"The roughness the USD export writes for this Ns ({mode} mapping); dragging it sets Ns "
                          f"through the same mapping.{pr}")
    if changed:
        state.set_value("Ns", f32(round(ns_from_roughness(max(r, 1e-3), mode), 4)), snapshot=False)


def illum_choices(current: int) -> tuple[list, list]:
    """``(values, labels)`` of the illum combo: the spec's models, and the file's own value where it
    is none of them (``illum 42`` shown as "42 (not in the spec)", not as the nearest model)."""
    models = list(st.ILLUM_MODELS)
    items = [f"{k}: {text}" for k, text in st.ILLUM_MODELS.items()]
    if current not in st.ILLUM_MODELS:
        models.append(current)
        items.append(f"{current} (not in the spec)")
    return models, items


def _colour_fields(row: st.Statement, rgb: list) -> tuple[bool, tuple, bool]:
    """``(changed, linear value, a drag began)``: the three numbers as the file holds them (linear),
    then the swatch as the colour looks (sRGB), whose click opens the picker (display terms, hex)."""
    from imgui_bundle import imgui

    label = widget_label(row)
    flags = imgui.ColorEditFlags_.float
    changed, typed = imgui.color_edit3(label, rgb, flags | imgui.ColorEditFlags_.no_small_preview
                                       | imgui.ColorEditFlags_.no_label | imgui.ColorEditFlags_.no_picker
                                       | imgui.ColorEditFlags_.no_options)
    value, activated = tuple(rounded(max(c, 0.0)) for c in typed), imgui.is_item_activated()
    imgui.same_line(0.0, imgui.get_style().item_inner_spacing.x)
    shown = to_display(rgb)
    popup = f"picker##{row.keyword}"
    if imgui.color_button(f"##swatch{row.keyword}", imgui.ImVec4(*[min(c, 1.0) for c in shown], 1.0), flags):
        imgui.open_popup(popup)
    if imgui.begin_popup(popup):
        imgui.text("as it looks on screen (sRGB)")
        picked, shown = imgui.color_picker3(f"##{row.keyword}", shown, flags | imgui.ColorEditFlags_.display_hex)
        activated |= imgui.is_item_activated()
        if picked:
            changed, value = True, from_display(shown)
        imgui.end_popup()
    imgui.same_line(0.0, imgui.get_style().item_inner_spacing.x)
    imgui.text(label.split("##")[0])
    return changed, value, activated


def fitted_combo(label: str, index: int, items: list[str]) -> tuple[bool, int]:
    """``imgui.combo``, its shown choice cut with an ellipsis where the combo is narrower (the
    whole of it in a tooltip; the list itself as wide as its longest choice)."""
    from imgui_bundle import imgui

    from mtlstudio.app.layout import fitted

    room = imgui.calc_item_width() - imgui.get_frame_height() - 2 * imgui.get_style().frame_padding.x
    shown = fitted(items[index], room)
    changed, chosen = False, index
    if imgui.begin_combo(label, shown):
        for k, text in enumerate(items):
            if imgui.selectable(text, k == index)[0]:
                changed, chosen = k != index, k
        imgui.end_combo()
    if shown != items[index] and imgui.is_item_hovered():
        imgui.set_tooltip(items[index])
    return changed, chosen


def _set_or_unset(state: AppState, row: st.Statement, unset: bool) -> None:
    """A small "+" (add the statement with its default) or "x" (remove it from the material)."""
    from imgui_bundle import imgui

    imgui.same_line()
    if unset:
        if imgui.small_button(f"+##{row.keyword}"):
            state.set_value(row.keyword, row.default if row.form != st.COLOR else tuple(row.default))
        if imgui.is_item_hovered():
            imgui.set_tooltip(f"not in the file (shown: its default); add {row.keyword} to the material")
    else:
        if imgui.small_button(f"x##{row.keyword}"):
            state.remove(row.keyword)
        if imgui.is_item_hovered():
            imgui.set_tooltip(f"remove {row.keyword} from the material")


def draw_inspector(state: AppState, ui) -> None:
    """Every statement of the table that has a widget, for the selected material."""
    from imgui_bundle import imgui

    mat = state.material
    if mat is None:
        return
    imgui.text(ui.shown_name(mat.display_name))
    # the widgets leave room for the longest label ("Tf  Transmission filter (USD)", a colour's
    # swatch before it) and the +/x button after it: at 1280 px they were cut off
    from mtlstudio.app.layout import LEAST

    style = imgui.get_style()
    swatch = imgui.get_frame_height() + style.item_inner_spacing.x
    button = imgui.calc_text_size("x").x + 2 * style.frame_padding.x + style.item_spacing.x
    widest = max(imgui.calc_text_size(widget_label(r)).x + (swatch if r.widget.kind == "colour" else 0.0)
                 for r in inspector_rows() if r.widget.kind != "map")
    avail = imgui.get_content_region_avail().x
    imgui.push_item_width(max(LEAST * style.font_scale_main, avail - widest - style.item_inner_spacing.x - button))
    from mtlstudio.app.clipboard import row_menu

    for row in inspector_rows():
        if row.widget.kind != "map":
            imgui.begin_group()
            _value_widget(state, row)
            imgui.end_group()
            row_menu(state, ui, row)  # (right-click: reset to default, copy / paste it or its group)
            if row.keyword == "Ns":
                roughness_control(state)
    imgui.pop_item_width()
    imgui.separator()
    for row in inspector_rows("map"):
        imgui.begin_group()
        texture_slot(state, ui, row)
        imgui.end_group()
        row_menu(state, ui, row)


def texture_slot(state: AppState, ui, row: st.Statement) -> None:
    """One map: its value text (options and file), a file picker, -s / -o / -clamp (and -bm where the
    statement takes it), a thumbnail."""
    from imgui_bundle import imgui

    from mtlstudio.mtl.values import render_value

    key = row.keyword
    tm = state.material.get(key)
    imgui.push_id(key)
    text = "" if tm is None else render_value(row, tm)
    changed, text = imgui.input_text("##text", text, imgui.InputTextFlags_.enter_returns_true)
    if imgui.is_item_hovered():
        ui.hovered_slot = key  # (an image dropped on the window now goes here)
    elif getattr(ui, "hovered_slot", None) == key and not imgui.is_window_hovered():
        ui.hovered_slot = None
    if changed:
        if text.strip():
            state.set_text(key, text.strip())
        else:
            state.remove(key)
    imgui.same_line()
    if imgui.small_button("..."):
        ui.pick_texture(key)  # (the browser: any folder, images with thumbnails)
    imgui.same_line()
    imgui.text(key)
    _tooltip(row)
    if tm is not None:
        _map_options(state, row, tm)
        ui.texture_thumbnail(key, tm)
    imgui.pop_id()


def _map_options(state: AppState, row: st.Statement, tm) -> None:
    from imgui_bundle import imgui

    s, o = tm.option("s"), tm.option("o")
    c1, s2 = imgui.input_float2("-s", [s[0], s[1]])
    c2, o2 = imgui.input_float2("-o", [o[0], o[1]])
    c3, clamp = imgui.checkbox("-clamp", bool(tm.option("clamp")))
    c4, bm = (False, tm.option("bm"))
    if "bm" in row.options:
        imgui.same_line()
        imgui.set_next_item_width(80)
        c4, bm = imgui.input_float("-bm", float(tm.option("bm")))
    changes = {}
    if c1:
        changes["s"] = (f32(s2[0]), f32(s2[1]), s[2])
    if c2:
        changes["o"] = (f32(o2[0]), f32(o2[1]), o[2])
    if c3:
        changes["clamp"] = clamp
    if c4:
        changes["bm"] = f32(bm)
    if changes:
        state.set_value(row.keyword, tm.with_options(**changes))


SETTINGS_LABELS = ("specular model", "shading", "MSAA", "compare", "background", "mesh", "up axis")


def draw_settings(state: AppState, ui=None) -> None:
    from imgui_bundle import imgui

    from mtlstudio.app.layout import labelled_width

    imgui.push_item_width(labelled_width(SETTINGS_LABELS))
    _settings(state)
    imgui.pop_item_width()


def _settings(state: AppState) -> None:
    from imgui_bundle import imgui

    models = ["blinn-phong", "phong", "usdpreviewsurface"]
    model_labels = ["Blinn-Phong specular (N.H)", "Phong specular (R.V)", "UsdPreviewSurface (the exported USD)"]
    c, i = fitted_combo("specular model", models.index(state.view.settings.model), model_labels)
    if c:
        state.view.settings = replace_settings(state.view.settings, model=models[i])
    shadings = ["phong", "gouraud", "flat"]
    # ("Phong" is a specular model and a shading mode: the labels say which is which)
    shading_labels = ["Phong (per-pixel)", "Gouraud (per-vertex)", "flat (per-face)"]
    c, i = fitted_combo("shading", shadings.index(state.view.settings.shading), shading_labels)
    if c:
        state.view.settings = replace_settings(state.view.settings, shading=shadings[i])
    samples = [1, 2, 4, 8]
    c, i = fitted_combo("MSAA", samples.index(state.view.settings.msaa), [str(s) for s in samples])
    if c:
        state.view.settings = replace_settings(state.view.settings, msaa=samples[i])
    _, state.view.split = imgui.checkbox("compare side by side", state.view.split)
    if state.view.split:  # (on a line of its own: beside the box it was cut off at 1280 px)
        others = ["phong", "usdpreviewsurface"]
        c, i = fitted_combo("compare", others.index(state.view.compare_with), ["Blinn-Phong | Phong",
                                                                       "Blinn-Phong | UsdPreviewSurface"])
        if c:
            state.view.compare_with = others[i]
    _, state.view.show_lights = imgui.checkbox("show the lights", state.view.show_lights)
    c, on = imgui.checkbox("read textures outside the folder", state.read_outside)
    if c:
        outside.switch(state, on)
    if imgui.is_item_hovered():
        imgui.set_tooltip("Maps may name files outside the library's folder (../other/wood.jpg). mtlstudio reads "
                          "none unless told to; this library's choice is remembered.")
    backgrounds = ["grey", "checker", "black", "environment"]
    shown = backgrounds.index(state.view.background) if state.view.background in backgrounds else 0
    c, i = fitted_combo("background", shown, ["grey", "checker (shows transparency)", "black",
                                              "environment (what is reflected)"])
    if c:
        state.view.background = backgrounds[i]
    from mtlstudio.geometry.meshes import BUILTIN_MESHES

    meshes = list(BUILTIN_MESHES) + ([state.view.model] if state.view.model else [])
    labels = ["sphere", "cube", "plane", "shader ball"] + ([os.path.basename(state.view.model)] if state.view.model else [])
    c, i = fitted_combo("mesh", meshes.index(state.view.mesh) if state.view.mesh in meshes else 0, labels)
    if c:
        state.view.mesh = meshes[i]
        state.frame()  # (each mesh framed from its default view: zoom and pitch do not carry over)
    if imgui.button("frame / reset view (F)"):
        state.frame()
    if imgui.is_item_hovered():
        imgui.set_tooltip("Back to the mesh's default view (three-quarter from above the front; into an open "
                          "room; the sphere from the front), the whole mesh in view.")
    if state.view.model and state.view.mesh == state.view.model:
        _, state.view.own_materials = imgui.checkbox("each part with its own material", state.view.own_materials)
        if state.view.own_materials:
            _, state.view.highlight = imgui.checkbox("highlight the selected material's parts", state.view.highlight)
        axes = ["Y", "Z"]
        c, i = fitted_combo("up axis", axes.index(state.view.up_axis), ["Y up (OBJ's usual)", "Z up (CAD, 3ds Max)"])
        if c:
            state.view.up_axis = axes[i]
            state.frame()


def draw_text(state: AppState, ui=None) -> None:
    from imgui_bundle import imgui

    imgui.text_unformatted(state.material_text())


def draw_diagnostics(state: AppState, ui=None) -> None:
    from imgui_bundle import imgui

    from mtlstudio.app.layout import fitted

    heads = [m.line for m in state.materials]
    room = imgui.get_content_region_avail().x
    for k, d in enumerate(state.diagnostics()):
        text = f"{d.line}:{d.col}: {d.severity}: {d.message} [{d.code}]"
        shown = fitted(text, room)  # (a long message cut with an ellipsis, the whole of it on hover)
        if imgui.selectable(f"{shown}##{k}", False)[0]:
            owners = [i for i, line in enumerate(heads) if line <= d.line]
            if owners:
                state.selected = owners[-1]
        if shown != text and imgui.is_item_hovered():
            imgui.set_tooltip(text)
    if state.message:
        imgui.push_text_wrap_pos(0.0)
        imgui.text_colored(imgui.ImVec4(1, 0.8, 0.3, 1), state.message)
        imgui.pop_text_wrap_pos()
