"""The one class palette and the pictures: BEV, confusion matrix, IoU by range."""

from __future__ import annotations

import ast
import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import torch

from volmap_ros import cli
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.toy import toy_frames
from volmap_ros.model import save_checkpoint, VolMapNet, VolMapNetConfig
from volmap_ros.range_metrics import max_range, RangeIoU
from volmap_ros.viz import (bev_comparison, CLASS_COLOURS, class_palette, class_rgb_float,
                            confusion_image, legend_entries, OUTSIDE_ROI_COLOUR, packed_rgb,
                            range_iou_image, UNLABELLED_COLOUR)
from volmap_ros.volume import UNLABELLED

REPO = Path(__file__).resolve().parents[2]
NAMES = ('background', 'car', 'van', 'truck', 'pedestrian', 'cyclist')


def test_one_palette_in_three_forms() -> None:
    palette = class_palette(NAMES)
    assert palette.shape == (256, 3) and palette.dtype == np.uint8
    for index, name in enumerate(NAMES):
        assert tuple(palette[index]) == CLASS_COLOURS[name]
    assert tuple(palette[UNLABELLED]) == UNLABELLED_COLOUR
    rgb = class_rgb_float(NAMES)
    assert rgb.shape == (6, 3)
    np.testing.assert_allclose(rgb * 255.0, palette[:6])
    packed = packed_rgb(NAMES)
    assert packed.dtype == np.uint32 and packed.shape == (256,)
    assert packed[1] == (40 << 16) | (120 << 8) | 255
    other = class_palette(('background', 'tram', 'bus'))
    assert tuple(other[1]) != tuple(other[2]) != UNLABELLED_COLOUR


def test_no_other_colour_table_in_the_package() -> None:
    """viz.py is the only module with class colour tables; the node and the marker writer use
    its functions."""
    for path in (REPO / 'volmap_ros').rglob('*.py'):
        if path.name == 'viz.py':
            continue
        text = path.read_text()
        for name in ('CLASS_COLOURS', 'CLASS_COLORS', 'UNLABELLED_COLOUR'):
            assert name not in text, f'{path} defines or uses {name}'
    sources = ''.join(path.read_text() for path in (REPO / 'volmap_ros').rglob('*.py')
                      if path.name != 'viz.py')
    assert 'packed_rgb(config.class_names)' in sources  # the node's rgb cloud
    assert 'class_rgb_float(class_names)' in sources  # the box markers


def test_viz_imports_neither_rclpy_nor_pillow() -> None:
    code = ('import sys, volmap_ros.viz, volmap_ros.range_metrics\n'
            'print(sorted(m for m in ("rclpy", "PIL") if m in sys.modules))')
    done = subprocess.run([sys.executable, '-c', code], cwd=REPO, capture_output=True,
                          text=True, timeout=120, check=True)
    assert ast.literal_eval(done.stdout.strip()) == []


def test_bev_has_axes_roi_legend_and_title() -> None:
    cocoon = load_preset('cocoon')
    frame = toy_frames(cocoon, 1, seed=8, ground_points=300)[0]
    xyz = np.concatenate([frame.points.xyz, [[32.0, 0.0, 0.0]]]).astype(np.float32)
    labels = np.concatenate([frame.labels, [1]]).astype(np.uint8)
    image = bev_comparison(xyz, labels, labels, cocoon.grid, cocoon.class_names,
                           title='bags/drive7 | frame 3\nweights cocoon.pt')
    pixels = np.asarray(image)
    car = class_palette(cocoon.class_names)[1]
    assert (pixels == car).all(axis=2).sum() > 100
    assert (pixels == OUTSIDE_ROI_COLOUR).all(axis=2).sum() >= 2  # the point 2 m past x_max
    # 68 m x 48 m at 10 px/m (ROI + 4 m each side), two panels side by side.
    assert image.size[0] > 2 * 480 and image.size[1] > 680
    white = (pixels == 255).all(axis=2)
    assert white.sum() > 2 * 2 * (600 + 400)  # the two ROI outlines
    names = [name for name, _ in legend_entries(cocoon.class_names)]
    assert names[-2:] == ['unlabelled', 'outside ROI'] and 'not scored' not in names


def test_kitti_bev_draws_the_field_of_view() -> None:
    kitti = load_preset('kitti')
    xyz = np.array([[10.0, 0.0, 0.0], [5.0, 20.0, 0.0]], np.float32)  # in / outside the fov
    labels = np.array([1, UNLABELLED], np.uint8)
    image = bev_comparison(xyz, labels, labels, kitti.grid, kitti.class_names)
    assert image.size[0] > 2 * 448


def test_confusion_and_range_pictures() -> None:
    matrix = np.arange(6 * 7).reshape(6, 7)
    image = confusion_image(matrix, NAMES, title='test')
    assert image.size[0] > 7 * 70 and image.size[1] > 6 * 40
    with pytest.raises(ValueError, match=r'\(6, 5\)'):
        confusion_image(np.zeros((6, 5)), NAMES)
    cocoon = load_preset('cocoon')
    ranges = RangeIoU(NAMES, cocoon.grid)
    assert ranges.count == 4 and max_range(cocoon.grid) == pytest.approx(36.06, abs=0.01)
    xyz = np.array([[5.0, 0, 0], [15.0, 0, 0], [15.0, 1.0, 0], [35.0, 0, 0]], np.float32)
    ranges.update(xyz, np.array([1, 1, 1, 0], np.uint8), np.array([1, 1, 0, 0], np.uint8))
    bins = ranges.to_dict()
    assert [b['range_m'][0] for b in bins] == [0.0, 10.0, 20.0, 30.0]
    assert [b['iou']['car'] for b in bins] == [1.0, 0.5, None, None]
    assert bins[1]['points']['car'] == 2
    chart = range_iou_image(bins, 'car', title='car IoU by range')
    assert chart.size[0] > 4 * 64
    with pytest.raises(ValueError, match='-1'):
        RangeIoU(NAMES, cocoon.grid, bin_m=-1)


def test_evaluate_writes_the_confusion_and_range_pictures(tmp_path: Path) -> None:
    cocoon = load_preset('cocoon')
    torch.manual_seed(0)
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=(4, 8, 8, 8)))
    weights = tmp_path / 'w.pt'
    save_checkpoint(weights, model, class_names=cocoon.class_names, rig=config_to_dict(cocoon))
    confusion, by_range = tmp_path / 'confusion.png', tmp_path / 'range.png'
    out_json, bev = tmp_path / 'r.json', tmp_path / 'bev.png'
    code = cli.main(['evaluate', '--weights', str(weights), '--data', 'toy:3:2',
                     '--confusion-png', str(confusion), '--iou-by-range-png', str(by_range),
                     '--json', str(out_json), '--bev', str(bev), '--threads', '1'])
    assert code == 0
    for png in (confusion, by_range, bev):
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    numbers = json.loads(by_range.with_suffix('.json').read_text())
    assert numbers['class'] == 'car' and numbers['bin_m'] == 10.0 and numbers['frames'] == 2
    assert len(numbers['bins']) == 4
    document = json.loads(out_json.read_text())
    assert document['iou_by_range'] == numbers['bins']
    scored = sum(sum(b['points'].values()) for b in numbers['bins'])
    assert scored == document['points']
    assert cli.main(['evaluate', '--weights', str(weights), '--data', 'toy:3:1',
                     '--iou-by-range-png', str(by_range), '--range-class', 'tram']) == 2
