"""Bird's-eye-view pictures (PNG, Pillow only): prediction beside ground truth, class colours.

The view is the grid's ROI seen from above with x (forward) up and y (left) to the left; each
point is one pixel in its class colour, objects drawn over background.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import numpy as np

from volmap_ros.config import GridConfig
from volmap_ros.volume import UNLABELLED

CLASS_COLOURS = {
    'background': (120, 120, 120),
    'car': (40, 120, 255),
    'van': (0, 210, 210),
    'truck': (255, 150, 0),
    'pedestrian': (255, 40, 40),
    'cyclist': (230, 60, 230),
}
"""RGB per class name; other classes get colours from OTHER_COLOURS."""

OTHER_COLOURS = ((120, 220, 60), (255, 230, 0), (150, 90, 40), (255, 255, 255))
UNLABELLED_COLOUR = (60, 60, 60)
BACKGROUND_COLOUR = (12, 12, 16)


def class_palette(class_names: Sequence[str]) -> np.ndarray:
    """(256, 3) uint8 colour per label value; UNLABELLED and unknown values dark grey."""
    palette = np.tile(np.array(UNLABELLED_COLOUR, np.uint8), (256, 1))
    extra = 0
    for index, name in enumerate(class_names):
        if name in CLASS_COLOURS:
            palette[index] = CLASS_COLOURS[name]
        else:
            palette[index] = OTHER_COLOURS[extra % len(OTHER_COLOURS)]
            extra += 1
    return palette


def bev_panel(xyz: np.ndarray, labels: np.ndarray, grid: GridConfig, palette: np.ndarray,
              pixels_per_metre: float = 10.0) -> np.ndarray:
    """Points (N, 3) and labels (N,) -> (rows, cols, 3) uint8 image of the ROI.

    Image row 0 is x_max (ahead), column 0 is y_max (left). Higher class ids are drawn last,
    so objects stay visible over background; unlabelled points first of all.
    """
    height = int(round((grid.x_max - grid.x_min) * pixels_per_metre))
    width = int(round((grid.y_max - grid.y_min) * pixels_per_metre))
    image = np.empty((height, width, 3), np.uint8)
    image[:] = BACKGROUND_COLOUR
    rows = np.floor((grid.x_max - xyz[:, 0]) * pixels_per_metre).astype(np.int64)
    cols = np.floor((grid.y_max - xyz[:, 1]) * pixels_per_metre).astype(np.int64)
    inside = (rows >= 0) & (rows < height) & (cols >= 0) & (cols < width)
    rank = np.where(labels == UNLABELLED, -1, labels.astype(np.int64))
    order = np.flatnonzero(inside)[np.argsort(rank[inside], kind='stable')]
    image[rows[order], cols[order]] = palette[labels[order]]
    # The ego vehicle's origin as a small white cross.
    origin_row = int(round(grid.x_max * pixels_per_metre))
    origin_col = int(round(grid.y_max * pixels_per_metre))
    for d in range(-3, 4):
        for r, c in ((origin_row + d, origin_col), (origin_row, origin_col + d)):
            if 0 <= r < height and 0 <= c < width:
                image[r, c] = (255, 255, 255)
    return image


def bev_comparison(xyz: np.ndarray, prediction: np.ndarray, truth: np.ndarray,
                   grid: GridConfig, class_names: Sequence[str], title: str = '',
                   pixels_per_metre: float = 10.0):
    """A PIL image: prediction (left) and ground truth (right) with a title and a legend.

    Args:
        xyz: (N, 3) vehicle-frame points.
        prediction: (N,) uint8 predicted class, UNLABELLED outside the ROI.
        truth: (N,) uint8 ground truth, UNLABELLED where not counted.
        grid: the ROI to draw.
        class_names: K names, index = label.
        title: a line above the panels.
        pixels_per_metre: scale.
    """
    from PIL import Image, ImageDraw

    palette = class_palette(class_names)
    left = bev_panel(xyz, prediction, grid, palette, pixels_per_metre)
    right = bev_panel(xyz, truth, grid, palette, pixels_per_metre)
    gap, header, footer = 12, 24, 22
    height, width = left.shape[:2]
    canvas = Image.new('RGB', (2 * width + gap, height + header + footer), BACKGROUND_COLOUR)
    canvas.paste(Image.fromarray(left), (0, header))
    canvas.paste(Image.fromarray(right), (width + gap, header))
    draw = ImageDraw.Draw(canvas)
    draw.text((4, 5), f'prediction  {title}', fill=(230, 230, 230))
    draw.text((width + gap + 4, 5), 'ground truth', fill=(230, 230, 230))
    x = 4
    for index, name in enumerate(class_names):
        colour = tuple(int(v) for v in palette[index])
        draw.rectangle([x, height + header + 6, x + 10, height + header + 16], fill=colour)
        draw.text((x + 14, height + header + 5), name, fill=(230, 230, 230))
        x += 14 + 7 * len(name) + 14
    draw.rectangle([x, height + header + 6, x + 10, height + header + 16],
                   fill=UNLABELLED_COLOUR)
    draw.text((x + 14, height + header + 5), 'not scored', fill=(230, 230, 230))
    return canvas


def save_bev(path: str | os.PathLike, xyz: np.ndarray, prediction: np.ndarray,
             truth: np.ndarray, grid: GridConfig, class_names: Sequence[str], title: str = '',
             pixels_per_metre: float = 10.0) -> Path:
    """Write :func:`bev_comparison` as a PNG; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    bev_comparison(xyz, prediction, truth, grid, class_names, title,
                   pixels_per_metre).save(path, format='PNG')
    return path
