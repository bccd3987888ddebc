"""The point head: labels per point from the point's own features and the network's at its cell,
the same in the numba and numpy stages, close to the torch head, in every engine; head-less
checkpoints run as before."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import torch

from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.inference import EagerEngine, make_engine
from volmap_ros.model import (load_weights, network_section, save_checkpoint,
                              shipped_weights_path, VolMapNet, VolMapNetConfig, WeightsError,
                              with_point_head, without_point_head)
from volmap_ros.pipeline import VolMapPipeline
from volmap_ros.point_head import cell_ground, POINT_FEATURES, point_features
from volmap_ros.precision import load_check_frames, measure
from volmap_ros.sim.scans import synthetic_clouds
from volmap_ros.volume import UNLABELLED

KITTI = load_preset('kitti')


def with_options(config, **model):
    return dataclasses.replace(config, model=dataclasses.replace(config.model, **model))


def with_kernels(config, kernels: str):
    return dataclasses.replace(config, pipeline=dataclasses.replace(config.pipeline,
                                                                    kernels=kernels))


@pytest.fixture(scope='module')
def headed() -> VolMapNet:
    """The shipped KITTI network with a seeded random head whose logits spread (few ties)."""
    model, _checkpoint, _path = load_weights(KITTI)
    model = with_point_head(model, seed=3).eval()
    with torch.no_grad():
        model.point_head.out.weight.mul_(4.0)
    return model


@pytest.fixture(scope='module')
def clouds() -> dict[str, np.ndarray]:
    return synthetic_clouds(KITTI, 1, seed=5)[0]


def test_shapes_and_the_recorded_config(headed: VolMapNet) -> None:
    c, h, w = 10, 20, 14
    small = with_point_head(VolMapNet(VolMapNetConfig(10, 6, (4, 4, 8, 8))), hidden=5).eval()
    x = torch.rand(2, c, h, w)
    logits, term = small.head_inputs(x)
    assert logits.shape == (2, 6, h, w) and term.shape == (2, h, w, 5)
    m = 50
    cell_logits, point_logits = small(x, point_features=torch.rand(m, len(POINT_FEATURES)),
                                      point_batch=torch.randint(0, 2, (m,)),
                                      point_cell=torch.randint(0, h * w, (m,)))
    assert cell_logits.shape == (2, 6, h, w) and point_logits.shape == (m, 6)
    section = network_section(headed)
    assert section['point_hidden'] == 16 and section['point_features'] == len(POINT_FEATURES)
    bare = network_section(without_point_head(headed))
    assert set(bare) == {'in_channels', 'num_classes', 'widths'}  # as before the head


class FixedHeadEngine:
    """Random cell classes, confidences and cell terms (the network's dtypes) with the head's
    weights, the same every call."""

    def __init__(self, model: VolMapNet) -> None:
        rng = np.random.default_rng(1)
        _c, h, w = KITTI.grid.shape
        self.classes = rng.integers(0, 6, (h, w), dtype=np.uint8)
        self.confidence = rng.random((h, w), dtype=np.float32)
        self.cell_term = rng.standard_normal((h * w, 16), dtype=np.float32)
        self.point_head = EagerEngine(model).point_head

    def point_inputs(self, volume: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.classes, self.confidence, self.cell_term


def test_numba_head_gives_the_numpy_stage_bytes(headed, clouds) -> None:
    pytest.importorskip('numba')
    engine = FixedHeadEngine(headed)
    for ground in (0.0, 0.25):
        config = with_options(KITTI, ground_filter=ground)
        compiled = VolMapPipeline(with_kernels(config, 'numba'), engine).segment_arrays(clouds)
        numpy = VolMapPipeline(with_kernels(config, 'numpy'), engine).segment_arrays(clouds)
        assert compiled.kernels is not None and 'point_head' in compiled.timings_ms
        assert 'backproject' not in compiled.timings_ms
        np.testing.assert_array_equal(compiled.labels, numpy.labels)
        np.testing.assert_array_equal(compiled.confidence, numpy.confidence)


def test_the_pipeline_head_agrees_with_the_torch_head(headed, clouds) -> None:
    config = with_options(KITTI, ground_filter=0.0)  # the head's own labels
    pipeline = VolMapPipeline(config, make_engine(headed, 'eager', KITTI.grid.shape))
    result = pipeline.segment_arrays(clouds)
    points = result.points
    index = np.flatnonzero(result.cell_index >= 0)
    cell = result.cell_index[index]
    lowest, ground = cell_ground(points.xyz[index, 2], cell, KITTI.grid)
    features = point_features(points.xyz[index], points.intensity[index], points.ring[index],
                              points.layers[index], cell, lowest, ground, KITTI.grid)
    volume = pipeline.encoder.encode(points).volume[None]
    with torch.no_grad():
        _, logits = headed(torch.from_numpy(volume), point_features=torch.from_numpy(features),
                           point_batch=torch.zeros(index.size, dtype=torch.int64),
                           point_cell=torch.from_numpy(cell))
    probability, label = torch.softmax(logits, dim=1).max(dim=1)
    assert index.size > 1000 and np.all(result.labels[result.cell_index < 0] == UNLABELLED)
    same = np.mean(result.labels[index] == label.numpy())
    assert same >= 0.999, same
    assert len(np.unique(result.labels[index])) >= 2  # the head labels points, not one class
    np.testing.assert_allclose(result.confidence[index], probability.numpy(), atol=2e-3)


def test_openvino_gives_the_eager_labels_per_point(headed, clouds) -> None:
    pytest.importorskip('openvino')
    eager = VolMapPipeline(KITTI, make_engine(headed, 'eager', KITTI.grid.shape))
    engine = make_engine(headed, 'openvino', KITTI.grid.shape, strict=True, precision='fp32')
    assert engine.name == 'openvino' and engine.point_head is not None
    openvino = VolMapPipeline(KITTI, engine)
    expected, got = eager.segment_arrays(clouds), openvino.segment_arrays(clouds)
    inside = expected.cell_index >= 0
    assert np.mean(got.labels[inside] == expected.labels[inside]) >= 0.999
    np.testing.assert_allclose(got.confidence, expected.confidence, atol=1e-3)


@pytest.mark.parametrize('preset, weights', [('kitti', 'kitti_sim.pt'), ('cocoon', '')])
def test_shipped_head_less_weights_paint_their_cells_as_before(preset: str, weights: str) -> None:
    # kitti.pt carries a head now; kitti_sim.pt and cocoon.pt are head-less, as every
    # checkpoint before the head was.
    config = load_preset(preset)
    path = str(shipped_weights_path(preset).with_name(weights)) if weights else ''
    config = with_options(config, ground_filter=0.0, weights=path)
    model, checkpoint, _path = load_weights(config)
    assert model.point_head is None and 'point_hidden' not in checkpoint['model_config']
    assert network_section(model) == checkpoint['model_config']
    engine = make_engine(model, 'eager', config.grid.shape)
    assert engine.point_head is None
    result = VolMapPipeline(config, engine).segment_arrays(synthetic_clouds(config, 1, 2)[0])
    assert 'point_head' not in result.timings_ms and 'backproject' in result.timings_ms
    inside = result.cell_index >= 0
    np.testing.assert_array_equal(result.labels[inside],
                                  result.cell_classes[result.cell_index[inside]])


def test_a_head_checkpoint_round_trips_and_turns_the_head_on(tmp_path, headed, clouds) -> None:
    path = tmp_path / 'head.pt'
    save_checkpoint(path, headed, class_names=KITTI.class_names, rig=config_to_dict(KITTI))
    config = with_options(KITTI, weights=str(path), backend='eager', point_head=False)
    model, checkpoint, _ = load_weights(config)
    assert checkpoint['model_config']['point_hidden'] == 16
    for name, tensor in headed.state_dict().items():
        assert torch.equal(model.state_dict()[name], tensor), name
    result = VolMapPipeline.from_config(config).segment_arrays(clouds)
    assert 'point_head' in result.timings_ms
    load_weights(with_options(config, point_head=True))  # asks for a head: has one
    with pytest.raises(WeightsError, match='model.point_head is true but the weights'):
        load_weights(with_options(  # kitti_sim.pt: shipped, head-less
            KITTI, point_head=True,
            weights=str(shipped_weights_path('kitti').with_name('kitti_sim.pt'))))


def test_the_precision_check_compares_the_final_labels_of_points(tmp_path) -> None:
    c, h, w = 10, 20, 14
    torch.manual_seed(0)
    headed = with_point_head(VolMapNet(VolMapNetConfig(c, 6, (4, 4, 8, 8)))).eval()
    rng = np.random.default_rng(0)
    volumes = (rng.random((2, c, h, w)) < 0.3).astype(np.float32)
    cells = np.flatnonzero(volumes.max(axis=1).reshape(-1) > 0)
    point_cells = rng.choice(cells, 400)
    features = rng.random((400, len(POINT_FEATURES)), np.float32)
    path = tmp_path / 'head.check.npz'
    np.savez(path, volumes=volumes, cells=cells, labels=np.zeros(cells.size, np.uint8),
             point_features=features.astype(np.float16), point_cells=point_cells,
             point_labels=np.zeros(400, np.uint8), meta=np.array(json.dumps({'shape': [c, h, w]})))
    frames = load_check_frames(path)
    assert frames.has_points and frames.point_features.dtype == np.float32
    other = VolMapNet(headed.config)
    other.load_state_dict(headed.state_dict())
    with torch.no_grad():
        other.point_head.out.bias[1] += 100.0  # every point class 1; the cells as fp32's
    trials = measure({'fp32': EagerEngine(headed, fold_bn=True),
                      'bf16': EagerEngine(other.eval(), fold_bn=True)}, frames, 6, rounds=1,
                     runs=1)
    assert trials[0].agreement == 1.0 and trials[1].agreement < 0.5
    # kitti.pt has a head: its check frames carry points; cocoon.pt paints cells and its don't.
    assert load_check_frames(shipped_weights_path('kitti').with_suffix('.check.npz')).has_points
    cocoon = load_check_frames(shipped_weights_path('cocoon').with_suffix('.check.npz'))
    assert not cocoon.has_points


def test_the_head_variants_of_the_bench() -> None:
    from volmap_ros.learning.bench import point_head_variants

    bare = VolMapNet(VolMapNetConfig(in_channels=10))
    assert point_head_variants(bare, 'auto', 0) == {'off': bare}
    both = point_head_variants(bare, 'both', 0)
    assert both['off'] is bare and both['on'].point_head is not None
    for name, tensor in bare.state_dict().items():
        assert torch.equal(both['on'].state_dict()[name], tensor)
    assert point_head_variants(both['on'], 'off', 0)['off'].point_head is None


def test_a_fresh_head_starts_as_the_painting_of_its_cells() -> None:
    torch.manual_seed(2)
    model = with_point_head(VolMapNet(VolMapNetConfig(10, 6, (12, 8, 8, 8))), seed=2).eval()
    assert model.point_head.start_as_cells(model.head)
    x = torch.rand(1, 10, 20, 14)
    cell = torch.randint(0, 20 * 14, (64,))
    with torch.no_grad():
        logits, point_logits = model(x, point_features=torch.rand(64, len(POINT_FEATURES)),
                                     point_batch=torch.zeros(64, dtype=torch.int64),
                                     point_cell=cell)
    torch.testing.assert_close(point_logits, logits.flatten(2)[0].T[cell], atol=1e-5, rtol=1e-5)
