"""The package's one class palette, and its pictures (PNG, Pillow only).

Colours: :data:`CLASS_COLOURS` is the only table of class colours in the package. The segmenter's
``/volmap/labels_rgb`` cloud (:func:`packed_rgb`), the simulator's box markers
(:func:`class_rgb_float`) and the pictures here (:func:`class_palette`) all take theirs from it.

Pictures: a bird's-eye view of prediction beside ground truth (:func:`save_bev`), with axes in
metres, forward marked, the grid's ROI outlined and a legend; a confusion matrix
(:func:`save_confusion_png`); IoU per range bin (:func:`save_range_iou_png`). The BEV is seen from
above with x (forward) up and y (left) to the left; each point is one pixel in its class colour,
objects drawn over background.

Free of rclpy; Pillow is imported only when a picture is drawn.
"""

from __future__ import annotations

import colorsys
import math
import os
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from volmap_ros.config import GridConfig
from volmap_ros.volume import UNLABELLED, VolumeEncoder

CLASS_COLOURS: dict[str, tuple[int, int, int]] = {
    'background': (140, 140, 140),
    'car': (40, 120, 255),
    'van': (0, 210, 210),
    'truck': (255, 150, 0),
    'pedestrian': (255, 40, 40),
    'cyclist': (230, 60, 230),
}
"""RGB (0-255) per class name. Other class names get evenly spread hues (:func:`class_colour`)."""

UNLABELLED_COLOUR = (60, 60, 60)
"""Label 255 inside the ROI: no class (ground truth not scored), and the rgb cloud's 255."""
OUTSIDE_ROI_COLOUR = (105, 85, 60)
"""Points outside the grid's ROI, in the pictures (they have label 255 as well)."""
BACKGROUND_COLOUR = (12, 12, 16)
"""The pictures' canvas."""
TEXT_COLOUR = (230, 230, 230)
AXIS_COLOUR = (170, 170, 170)
ROI_COLOUR = (255, 255, 255)
LABEL_NAMES = {'unlabelled': UNLABELLED_COLOUR, 'outside ROI': OUTSIDE_ROI_COLOUR}
"""Legend entries beside the classes."""

_GOLDEN = 0.618033988749895


# --------------------------------------------------------------------------- the palette

def class_colour(index: int, class_names: Sequence[str]) -> tuple[int, int, int]:
    """RGB (0-255) of label ``index``: the table's colour, a hue for other names, else
    UNLABELLED_COLOUR (label 255, or any index past the classes)."""
    if not 0 <= index < len(class_names):
        return UNLABELLED_COLOUR
    name = class_names[index]
    if name in CLASS_COLOURS:
        return CLASS_COLOURS[name]
    r, g, b = colorsys.hsv_to_rgb((index * _GOLDEN) % 1.0, 0.75, 1.0)
    return int(round(255 * r)), int(round(255 * g)), int(round(255 * b))


def class_palette(class_names: Sequence[str]) -> np.ndarray:
    """(256, 3) uint8 colour per label value; UNLABELLED and values past the classes dark grey."""
    palette = np.tile(np.array(UNLABELLED_COLOUR, np.uint8), (256, 1))
    for index in range(min(len(class_names), 256)):
        palette[index] = class_colour(index, class_names)
    return palette


def class_rgb_float(class_names: Sequence[str]) -> np.ndarray:
    """(K, 3) float64 RGB in [0, 1] per class (``std_msgs/ColorRGBA``, RViz markers)."""
    return class_palette(class_names)[:len(class_names)].astype(np.float64) / 255.0


def packed_rgb(class_names: Sequence[str]) -> np.ndarray:
    """(256,) uint32 0x00RRGGBB per label value (PCL's packed ``rgb`` field, as float32 bits)."""
    palette = class_palette(class_names).astype(np.uint32)
    return (palette[:, 0] << 16) | (palette[:, 1] << 8) | palette[:, 2]


# --------------------------------------------------------------------------- drawing helpers

def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1: the fixed bitmap font
        return ImageFont.load_default()


def _text_size(draw: Any, text: str, font: Any) -> tuple[int, int]:
    left, top, right, bottom = draw.textbbox((0, 0), text, font=font)
    return int(right - left), int(bottom - top)


def _tick_step(span: float, target: int = 6) -> float:
    """A round tick step (1, 2, 5 x 10^n) giving about ``target`` ticks over ``span``."""
    raw = span / max(target, 1)
    power = 10.0 ** math.floor(math.log10(raw)) if raw > 0 else 1.0
    for factor in (1.0, 2.0, 5.0, 10.0):
        if raw <= factor * power:
            return factor * power
    return 10.0 * power


def _ticks(low: float, high: float, step: float) -> list[float]:
    first = math.ceil(low / step - 1e-9) * step
    count = int(math.floor((high - first) / step + 1e-9)) + 1
    return [round(first + i * step, 6) for i in range(max(count, 0))]


def _metres(value: float) -> str:
    return f'{value:g}'


def _write_png(image: Any, path: str | os.PathLike) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    image.save(path, format='PNG')
    return path


# --------------------------------------------------------------------------- bird's-eye view

class BevView:
    """The area a BEV panel shows: the ROI and ``margin`` metres around it, at a scale."""

    def __init__(self, grid: GridConfig, pixels_per_metre: float = 10.0,
                 margin: float = 4.0) -> None:
        if pixels_per_metre <= 0:
            raise ValueError(f'pixels_per_metre must be > 0, got {pixels_per_metre}')
        if margin < 0:
            raise ValueError(f'margin must be >= 0, got {margin}')
        self.grid = grid
        self.scale = pixels_per_metre
        self.x_min, self.x_max = grid.x_min - margin, grid.x_max + margin
        self.y_min, self.y_max = grid.y_min - margin, grid.y_max + margin
        self.height = int(round((self.x_max - self.x_min) * pixels_per_metre))
        self.width = int(round((self.y_max - self.y_min) * pixels_per_metre))

    def pixel(self, x: float, y: float) -> tuple[float, float]:
        """Vehicle-frame (x, y) metres -> (column, row) pixel coordinates in the panel."""
        return (self.y_max - y) * self.scale, (self.x_max - x) * self.scale


def bev_panel(xyz: np.ndarray, labels: np.ndarray, grid: GridConfig, palette: np.ndarray,
              pixels_per_metre: float = 10.0, margin: float = 0.0) -> np.ndarray:
    """Points (N, 3) and labels (N,) -> (rows, cols, 3) uint8 image of the ROI (+ margin).

    Image row 0 is x_max + margin (ahead), column 0 is y_max + margin (left). Points outside
    the ROI are OUTSIDE_ROI_COLOUR whatever their label; inside it, higher class ids are drawn
    last, so objects stay visible over background, and unlabelled points first of all.
    """
    view = BevView(grid, pixels_per_metre, margin)
    image = np.empty((view.height, view.width, 3), np.uint8)
    image[:] = BACKGROUND_COLOUR
    if xyz.shape[0] != labels.shape[0]:
        raise ValueError(f'{xyz.shape[0]} points for {labels.shape[0]} labels')
    with np.errstate(invalid='ignore'):
        rows = np.floor((view.x_max - xyz[:, 0]) * view.scale)
        cols = np.floor((view.y_max - xyz[:, 1]) * view.scale)
        inside = (rows >= 0) & (rows < view.height) & (cols >= 0) & (cols < view.width)
    rows = np.where(inside, rows, 0).astype(np.int64)
    cols = np.where(inside, cols, 0).astype(np.int64)
    in_roi = VolumeEncoder(grid).cell_index(xyz) >= 0
    colours = palette[labels]
    colours[~in_roi] = OUTSIDE_ROI_COLOUR
    rank = np.where(~in_roi, -2, np.where(labels == UNLABELLED, -1, labels.astype(np.int64)))
    order = np.flatnonzero(inside)[np.argsort(rank[inside], kind='stable')]
    image[rows[order], cols[order]] = colours[order]
    return image


def _draw_bev_overlay(draw: Any, origin: tuple[int, int], view: BevView, font: Any) -> None:
    """ROI outline (and field-of-view edges), the ego origin and a forward arrow."""
    g = view.grid
    ox, oy = origin

    def at(x: float, y: float) -> tuple[float, float]:
        col, row = view.pixel(x, y)
        return ox + col, oy + row

    left, top = at(g.x_max, g.y_max)
    right, bottom = at(g.x_min, g.y_min)
    draw.rectangle([left, top, right - 1, bottom - 1], outline=ROI_COLOUR, width=1)
    if g.azimuth_fov_deg < 360.0:  # the wedge's edges, clipped to the rectangle
        half = math.radians(g.azimuth_fov_deg) / 2.0
        reach = math.hypot(max(abs(g.x_min), abs(g.x_max)), max(abs(g.y_min), abs(g.y_max)))
        for side in (-1.0, 1.0):
            steps = 200
            points = []
            for i in range(steps + 1):
                r = reach * i / steps
                x, y = r * math.cos(half), side * r * math.sin(half)
                if g.x_min <= x <= g.x_max and g.y_min <= y <= g.y_max:
                    points.append(at(x, y))
            if len(points) >= 2:
                draw.line([points[0], points[-1]], fill=ROI_COLOUR, width=1)
    cx, cy = at(0.0, 0.0)
    for d in range(-4, 5):  # the ego origin (base_link) as a small cross
        draw.point((cx + d, cy), fill=(255, 255, 255))
        draw.point((cx, cy + d), fill=(255, 255, 255))
    # A forward arrow (+x) from the origin.
    length = min(3.0 * view.scale, 40.0)
    tip = cy - length
    draw.line([(cx, cy - 6), (cx, tip)], fill=(255, 230, 0), width=2)
    draw.polygon([(cx, tip - 6), (cx - 5, tip + 3), (cx + 5, tip + 3)], fill=(255, 230, 0))
    draw.text((cx + 7, tip - 6), 'forward (+x)', fill=(255, 230, 0), font=font)


def _draw_bev_axes(draw: Any, origin: tuple[int, int], view: BevView, font: Any) -> None:
    """Ticks in metres: x (forward) on the panel's left edge, y (left) below it."""
    ox, oy = origin
    step = _tick_step(max(view.x_max - view.x_min, view.y_max - view.y_min), 7)
    for x in _ticks(view.x_min, view.x_max, step):
        _, row = view.pixel(x, 0.0)
        y_pixel = oy + row
        draw.line([(ox - 5, y_pixel), (ox - 1, y_pixel)], fill=AXIS_COLOUR)
        text = _metres(x)
        width, height = _text_size(draw, text, font)
        draw.text((ox - 8 - width, y_pixel - height / 2 - 1), text, fill=AXIS_COLOUR, font=font)
    bottom = oy + view.height
    for y in _ticks(view.y_min, view.y_max, step):
        col, _ = view.pixel(0.0, y)
        x_pixel = ox + col
        draw.line([(x_pixel, bottom + 1), (x_pixel, bottom + 5)], fill=AXIS_COLOUR)
        text = _metres(y)
        width, _ = _text_size(draw, text, font)
        draw.text((x_pixel - width / 2, bottom + 7), text, fill=AXIS_COLOUR, font=font)
    caption = 'y (m, left +)'
    width, _ = _text_size(draw, caption, font)
    draw.text((ox + view.width / 2 - width / 2, bottom + 22), caption, fill=AXIS_COLOUR,
              font=font)


def legend_entries(class_names: Sequence[str]) -> list[tuple[str, tuple[int, int, int]]]:
    """(name, colour) per class, then ``unlabelled`` and ``outside ROI``."""
    return ([(name, class_colour(i, class_names)) for i, name in enumerate(class_names)]
            + list(LABEL_NAMES.items()))


def bev_comparison(xyz: np.ndarray, prediction: np.ndarray, truth: np.ndarray,
                   grid: GridConfig, class_names: Sequence[str], title: str = '',
                   pixels_per_metre: float = 10.0, margin: float = 4.0) -> Any:
    """A PIL image: prediction (left) and ground truth (right), axes in metres, the ROI
    outlined, forward marked, a title above and a legend below.

    Args:
        xyz: (N, 3) vehicle-frame points.
        prediction: (N,) uint8 predicted class, UNLABELLED outside the ROI.
        truth: (N,) uint8 ground truth, UNLABELLED where not counted.
        grid: the ROI to draw.
        class_names: K names, index = label.
        title: the lines above the panels (``\\n`` separates lines), e.g. the bag, the frame
            and the weights (:func:`bev_title`).
        pixels_per_metre: scale.
        margin: metres shown around the ROI (points there are drawn as ``outside ROI``).
    """
    from PIL import Image, ImageDraw

    palette = class_palette(class_names)
    view = BevView(grid, pixels_per_metre, margin)
    panels = [bev_panel(xyz, labels, grid, palette, pixels_per_metre, margin)
              for labels in (prediction, truth)]
    font, big = _font(11), _font(13)
    probe = ImageDraw.Draw(Image.new('RGB', (1, 1)))
    line_height = _text_size(probe, 'Ag', big)[1] + 6
    title_lines = [line for line in title.split('\n') if line]
    left_margin, gap, right_margin = 44, 56, 12
    header = 8 + line_height * len(title_lines) + 22
    axis_below = 40
    legend_rows = _legend_layout(probe, legend_entries(class_names), font,
                                 left_margin + 2 * view.width + gap - 8)
    footer = 8 + 18 * len(legend_rows)
    width = left_margin + 2 * view.width + gap + right_margin
    height = header + view.height + axis_below + footer
    canvas = Image.new('RGB', (width, height), BACKGROUND_COLOUR)
    draw = ImageDraw.Draw(canvas)
    for number, line in enumerate(title_lines):
        draw.text((left_margin, 6 + number * line_height), line, fill=TEXT_COLOUR, font=big)
    for number, (panel, name) in enumerate(zip(panels, ('prediction', 'ground truth'))):
        ox = left_margin + number * (view.width + gap)
        canvas.paste(Image.fromarray(panel), (ox, header))
        draw.text((ox, header - 18), name, fill=TEXT_COLOUR, font=big)
        _draw_bev_overlay(draw, (ox, header), view, font)
        _draw_bev_axes(draw, (ox, header), view, font)
    caption = 'x (m)'
    draw.text((4, header - 18), caption, fill=AXIS_COLOUR, font=font)
    y = header + view.height + axis_below + 4
    for row in legend_rows:
        for x, name, colour in row:
            draw.rectangle([x, y + 2, x + 11, y + 13], fill=colour, outline=AXIS_COLOUR)
            draw.text((x + 16, y + 1), name, fill=TEXT_COLOUR, font=font)
        y += 18
    return canvas


def _legend_layout(draw: Any, entries: Sequence[tuple[str, tuple[int, int, int]]], font: Any,
                   width: int, start: int = 44) -> list[list[tuple[int, str, tuple]]]:
    """Legend entries placed in rows of at most ``width`` pixels: [[(x, name, colour)]]."""
    rows: list[list[tuple[int, str, tuple]]] = [[]]
    x = start
    for name, colour in entries:
        span = 16 + _text_size(draw, name, font)[0] + 18
        if rows[-1] and x + span > width:
            rows.append([])
            x = start
        rows[-1].append((x, name, colour))
        x += span
    return rows


def bev_title(source: str, frame: str, weights: str | os.PathLike, extra: str = '') -> str:
    """The BEV's title: the bag (or data source), the frame and the weights, on two lines."""
    first = f'{source} | frame {frame}'
    second = f'weights {weights}' + (f' | {extra}' if extra else '')
    return f'{first}\n{second}'


def save_bev(path: str | os.PathLike, xyz: np.ndarray, prediction: np.ndarray,
             truth: np.ndarray, grid: GridConfig, class_names: Sequence[str], title: str = '',
             pixels_per_metre: float = 10.0) -> Path:
    """Write :func:`bev_comparison` as a PNG; returns the path."""
    return _write_png(bev_comparison(xyz, prediction, truth, grid, class_names, title,
                                     pixels_per_metre), path)


# --------------------------------------------------------------------------- confusion matrix

def confusion_image(matrix: np.ndarray, class_names: Sequence[str], title: str = '') -> Any:
    """A PIL image of a (K, K) or (K, K + 1) confusion matrix (rows truth, columns prediction;
    column K: points predicted ``outside ROI`` / unlabelled). Each cell shows the share of its
    row in % and the count; its shade is that share."""
    from PIL import Image, ImageDraw

    matrix = np.asarray(matrix, np.int64)
    k = len(class_names)
    if matrix.ndim != 2 or matrix.shape[0] != k or matrix.shape[1] not in (k, k + 1):
        raise ValueError(f'confusion matrix of shape {matrix.shape} for {k} classes '
                         f'{list(class_names)}')
    columns = list(class_names) + (['unlabelled'] if matrix.shape[1] == k + 1 else [])
    font, big = _font(11), _font(13)
    probe = ImageDraw.Draw(Image.new('RGB', (1, 1)))
    label_width = max(_text_size(probe, n, font)[0] for n in [*class_names, 'truth']) + 16
    cell_w, cell_h = 78, 40
    top = 30 + (22 if title else 0) + 20
    left = label_width + 20
    width = left + cell_w * len(columns) + 16
    height = top + cell_h * k + 40
    canvas = Image.new('RGB', (width, height), BACKGROUND_COLOUR)
    draw = ImageDraw.Draw(canvas)
    if title:
        draw.text((8, 6), title, fill=TEXT_COLOUR, font=big)
    draw.text((left, top - 40), 'predicted ->', fill=AXIS_COLOUR, font=font)
    draw.text((8, top - 20), 'truth', fill=AXIS_COLOUR, font=font)
    rows = matrix.sum(axis=1)
    for j, name in enumerate(columns):
        text_w, _ = _text_size(draw, name, font)
        draw.text((left + j * cell_w + (cell_w - text_w) / 2, top - 20), name,
                  fill=class_colour(j, class_names) if j < k else UNLABELLED_COLOUR,
                  font=font)
    for i, name in enumerate(class_names):
        y = top + i * cell_h
        draw.text((8, y + cell_h / 2 - 7), name, fill=class_colour(i, class_names), font=font)
        for j in range(len(columns)):
            count = int(matrix[i, j])
            share = count / rows[i] if rows[i] else 0.0
            shade = int(round(30 + 200 * share))
            if i == j:
                fill = (shade // 3, shade, shade // 2)
            else:
                fill = (shade // 3, shade // 2 + 10, shade)
            x = left + j * cell_w
            draw.rectangle([x, y, x + cell_w - 2, y + cell_h - 2], fill=fill)
            colour = (0, 0, 0) if shade > 150 else TEXT_COLOUR
            for line, offset in ((f'{100 * share:.1f} %', 5), (f'{count:,}', 21)):
                text_w, _ = _text_size(draw, line, font)
                draw.text((x + (cell_w - text_w) / 2, y + offset), line, fill=colour,
                          font=font)
    draw.text((8, height - 30), 'row share in % of the true class; count of points below',
              fill=AXIS_COLOUR, font=font)
    return canvas


def save_confusion_png(path: str | os.PathLike, matrix: np.ndarray,
                       class_names: Sequence[str], title: str = '') -> Path:
    """Write :func:`confusion_image` as a PNG; returns the path."""
    return _write_png(confusion_image(matrix, class_names, title), path)


# --------------------------------------------------------------------------- IoU by range

def range_iou_image(bins: Sequence[Mapping[str, Any]], class_name: str,
                    title: str = '') -> Any:
    """A bar chart of one class's IoU per range bin.

    Args:
        bins: per bin ``{'range_m': [low, high], 'iou': {class: fraction or None},
            'points': {class: int}}`` (:meth:`volmap_ros.range_metrics.RangeIoU.to_dict`).
        class_name: the class to draw.
        title: a line above the chart.
    """
    from PIL import Image, ImageDraw

    if not bins:
        raise ValueError('no range bins to draw')
    font, big = _font(11), _font(13)
    bar_w, gap, plot_h = 64, 18, 240
    left, top = 56, 44 if title else 22
    note = (f'range = horizontal distance from base_link; pts = {class_name} points in the '
            'ground truth')
    probe = ImageDraw.Draw(Image.new('RGB', (1, 1)))
    width = max(left + len(bins) * (bar_w + gap) + gap + 16,
                left + _text_size(probe, note, font)[0] + 16,
                16 + _text_size(probe, title, big)[0] if title else 0)
    height = top + plot_h + 76
    canvas = Image.new('RGB', (width, height), BACKGROUND_COLOUR)
    draw = ImageDraw.Draw(canvas)
    if title:
        draw.text((8, 6), title, fill=TEXT_COLOUR, font=big)
    base = top + plot_h
    for percent in range(0, 101, 20):
        y = base - plot_h * percent / 100
        draw.line([(left - 4, y), (width - 16, y)], fill=(50, 50, 56))
        text = f'{percent}'
        text_w, text_h = _text_size(draw, text, font)
        draw.text((left - 8 - text_w, y - text_h / 2 - 1), text, fill=AXIS_COLOUR, font=font)
    draw.text((8, top - 16), f'{class_name} IoU %', fill=AXIS_COLOUR, font=font)
    colour = CLASS_COLOURS.get(class_name, TEXT_COLOUR)
    for number, entry in enumerate(bins):
        x = left + gap + number * (bar_w + gap)
        value = entry['iou'].get(class_name)
        low, high = entry['range_m']
        if value is None:
            label = 'n/a'
        else:
            top_y = base - plot_h * float(value)
            draw.rectangle([x, top_y, x + bar_w, base], fill=colour)
            label = f'{100 * float(value):.1f}'
            top_y -= 16
        text_w, _ = _text_size(draw, label, font)
        draw.text((x + (bar_w - text_w) / 2, (top_y if value is not None else base - 16)),
                  label, fill=TEXT_COLOUR, font=font)
        for line, offset in ((f'{_metres(low)}-{_metres(high)} m', 6),
                             (f'{int(entry["points"].get(class_name, 0)):,} pts', 22)):
            text_w, _ = _text_size(draw, line, font)
            draw.text((x + (bar_w - text_w) / 2, base + offset), line, fill=AXIS_COLOUR,
                      font=font)
    draw.text((left, height - 22), note, fill=AXIS_COLOUR, font=font)
    return canvas


def save_range_iou_png(path: str | os.PathLike, bins: Sequence[Mapping[str, Any]],
                       class_name: str, title: str = '') -> Path:
    """Write :func:`range_iou_image` as a PNG; returns the path."""
    return _write_png(range_iou_image(bins, class_name, title), path)
