"""VolMapNet on odd sizes, its FLOP count and checkpoints that carry their config."""

import pytest
import torch

from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.model import (load_checkpoint, load_model, save_checkpoint, VolMapNet,
                              VolMapNetConfig, WeightsError)


@pytest.mark.parametrize('height, width', [(150, 100), (160, 112), (37, 23), (9, 1), (1, 1)])
def test_any_size(height, width):
    model = VolMapNet(VolMapNetConfig(in_channels=4, num_classes=6, widths=(4, 8, 8, 16))).eval()
    with torch.no_grad():
        out = model(torch.rand(2, 4, height, width))
    assert out.shape == (2, 6, height, width)


def test_default_width_and_no_transposed_convolution():
    model = VolMapNet()
    assert model.config.widths == (12, 24, 48, 96)  # the shipped weights' (one source)
    kinds = {type(m).__name__ for m in model.modules()}
    assert 'ConvTranspose2d' not in kinds
    # Three downsampling levels: the bottleneck runs at 1/8 resolution.
    features = {}
    model.enc3.register_forward_hook(lambda m, i, o: features.update(bottom=o.shape))
    with torch.no_grad():
        model.eval()(torch.zeros(1, 4, 64, 64))
    assert features['bottom'][-2:] == (8, 8)


def test_gflop_counts_convolutions():
    model = VolMapNet(VolMapNetConfig(in_channels=1, num_classes=2, widths=(1, 1, 1, 1)))
    # Every 3x3 conv at 8x8 with cin=cout=1 is 2*9*64 FLOP; check the magnitude only.
    assert 0 < model.gflop(8, 8) < 1e-4
    wide = VolMapNetConfig(widths=(16, 32, 64, 128))
    assert VolMapNet(wide).gflop(150, 100) == pytest.approx(1.449, rel=0.01)
    assert VolMapNet().gflop(150, 100) == pytest.approx(0.819, rel=0.01)


def test_checkpoint_round_trip(tmp_path):
    torch.manual_seed(0)
    config = load_preset('cocoon')
    model = VolMapNet(VolMapNetConfig(widths=(4, 8, 8, 16))).eval()
    path = tmp_path / 'm.pt'
    save_checkpoint(path, model, class_names=config.class_names, rig=config_to_dict(config),
                    extra={'epoch': 3})
    loaded, checkpoint = load_model(path)
    assert loaded.config == model.config
    assert checkpoint['class_names'] == list(config.class_names)
    assert checkpoint['extra']['epoch'] == 3
    x = torch.rand(1, 4, 20, 30)
    with torch.no_grad():
        assert torch.equal(loaded(x), model(x))


def test_missing_and_corrupt_weights(tmp_path):
    with pytest.raises(WeightsError, match='not found'):
        load_checkpoint(tmp_path / 'none.pt')
    corrupt = tmp_path / 'corrupt.pt'
    corrupt.write_bytes(b'not a checkpoint at all')
    with pytest.raises(WeightsError, match='not a readable checkpoint'):
        load_checkpoint(corrupt)
    foreign = tmp_path / 'foreign.pt'
    torch.save({'weights': 1}, foreign)
    with pytest.raises(WeightsError, match='not a volmap_ros checkpoint'):
        load_checkpoint(foreign)


def test_one_weights_rule_and_the_rig_check(tmp_path) -> None:
    import dataclasses

    from volmap_ros.config import config_to_dict, load_preset
    from volmap_ros.model import (check_fits, load_weights, resolve_weights, shipped_weights_path,
                                  WeightsError)

    cocoon = load_preset('cocoon')
    assert resolve_weights(cocoon) == shipped_weights_path('cocoon')
    with_path = dataclasses.replace(cocoon, model=dataclasses.replace(cocoon.model,
                                                                      weights='a.pt'))
    assert str(resolve_weights(with_path)) == 'a.pt'
    assert str(resolve_weights(with_path, 'b.pt')) == 'b.pt'
    model = VolMapNet()
    path = tmp_path / 'w.pt'
    save_checkpoint(path, model, class_names=cocoon.class_names, rig=config_to_dict(cocoon))
    load_weights(cocoon, path)
    finer = dataclasses.replace(cocoon, grid=dataclasses.replace(cocoon.grid, cell_size=0.2))
    with pytest.raises(WeightsError, match='grid.cell_size = 0.4 but the configuration has 0.2'):
        load_weights(finer, path)
    unchecked = dataclasses.replace(finer, model=dataclasses.replace(finer.model,
                                                                     check_rig=False))
    _model, checkpoint, _path = load_weights(unchecked, path)
    check_fits(model, checkpoint, unchecked, str(path))
