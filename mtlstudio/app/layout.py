"""Widths that keep every label in view, whatever the panel's width and the UI scale: ImGui puts
a widget's label right of it and cuts what runs past the panel's edge ("diffuse inter", the
delete button at 1280 px).  A panel asks for the widget width that leaves room for its longest
label (``labelled_width``), lays a row of buttons out on as many lines as it needs
(``button_row``), and shows a text that does not fit cut with an ellipsis, the whole of it in a
tooltip (``fitted``)."""

from __future__ import annotations

LEAST = 56.0  # the narrowest a widget is made, in pixels at 100 %


def labelled_width(labels, extra: float = 0.0) -> float:
    """The widget width that leaves room for the longest of ``labels`` (and ``extra`` pixels
    after it: a +/x button), never under ``LEAST`` (times the UI scale)."""
    from imgui_bundle import imgui

    style = imgui.get_style()
    avail = imgui.get_content_region_avail().x
    longest = max((imgui.calc_text_size(text).x for text in labels), default=0.0)
    return max(LEAST * style.font_scale_main, avail - longest - style.item_inner_spacing.x - extra)


def _button_width(label: str) -> float:
    from imgui_bundle import imgui

    return imgui.calc_text_size(label).x + 2 * imgui.get_style().frame_padding.x


def button_lines(labels, avail: float) -> list[list[str]]:
    """``labels`` laid out as buttons on lines no wider than ``avail``."""
    from imgui_bundle import imgui

    spacing = imgui.get_style().item_spacing.x
    lines, width = [[]], 0.0
    for label in labels:
        w = _button_width(label)
        if lines[-1] and width + spacing + w > avail:
            lines.append([])
            width = 0.0
        width += (spacing if lines[-1] else 0.0) + w
        lines[-1].append(label)
    return lines


def button_row(labels) -> str | None:
    """Buttons for ``labels``, wrapped onto more lines where the panel is narrow; the one clicked."""
    from imgui_bundle import imgui

    clicked = None
    for line in button_lines(labels, imgui.get_content_region_avail().x):
        for k, label in enumerate(line):
            if k:
                imgui.same_line()
            if imgui.button(label):
                clicked = label
    return clicked


def fitted(text: str, width: float) -> str:
    """``text``, or as much of it as fits ``width`` pixels followed by an ellipsis."""
    from imgui_bundle import imgui

    if imgui.calc_text_size(text).x <= width:
        return text
    lo, hi = 0, len(text)
    while lo < hi:  # the longest prefix that fits with the ellipsis
        mid = (lo + hi + 1) // 2
        if imgui.calc_text_size(text[:mid] + "...").x <= width:
            lo = mid
        else:
            hi = mid - 1
    return text[:lo].rstrip() + "..."


__all__ = ["LEAST", "button_lines", "button_row", "fitted", "labelled_width"]
