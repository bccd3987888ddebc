"""Knowledge distillation (``volmap train --distill``): the divergence, a student that learns
its teacher's classes, the checks of the teacher and of a resume."""

import numpy as np
import pytest
import torch
import torch.nn.functional as F  # noqa: N812

from helpers import small_train_options, train_refusal
from volmap_ros.config import config_to_dict, load_preset
from volmap_ros.data.dataset import encode_frame
from volmap_ros.data.toy import toy_frames
from volmap_ros.learning.distill import class_divergence, DistillError
from volmap_ros.learning.training import make_model, train, TrainingError
from volmap_ros.model import load_checkpoint, save_checkpoint
from volmap_ros.volume import VolumeEncoder


@pytest.fixture(scope='module')
def cocoon():
    return load_preset('cocoon')


@pytest.fixture(scope='module')
def frames(cocoon):
    return toy_frames(cocoon, 16, seed=1, ground_points=1500)


@pytest.fixture(scope='module')
def teacher(cocoon, tmp_path_factory):
    """An untrained VolMapNet of other widths: its classes are not the labels', so a student
    can only agree with it by learning from it."""
    torch.manual_seed(11)
    network = make_model(cocoon, (6, 8, 12, 16)).eval()
    path = tmp_path_factory.mktemp('teacher') / 'teacher.pt'
    save_checkpoint(path, network, class_names=cocoon.class_names, rig=config_to_dict(cocoon),
                    extra={})
    return path, network


def options(tmp_path, **overrides):
    return small_train_options(tmp_path, **{'epochs': 3, **overrides})


def test_the_divergence_is_the_mean_kl_over_the_cells_times_t_squared():
    generator = torch.Generator().manual_seed(0)
    student, teacher = torch.randn(2, 2, 6, 5, 4, generator=generator)
    cells = torch.rand(2, 5, 4, generator=generator) < 0.5
    for temperature in (1.0, 3.0):
        p = F.softmax(teacher / temperature, 1).permute(0, 2, 3, 1)[cells]
        q = F.softmax(student / temperature, 1).permute(0, 2, 3, 1)[cells]
        expected = (p * (p.log() - q.log())).sum(1).mean() * temperature ** 2
        torch.testing.assert_close(class_divergence(student, teacher, cells, temperature),
                                   expected)
    weights = torch.rand(2, 5, 4, generator=generator)
    p = F.softmax(teacher, 1).permute(0, 2, 3, 1)[cells]
    q = F.softmax(student, 1).permute(0, 2, 3, 1)[cells]
    per_cell = (p * (p.log() - q.log())).sum(1)
    torch.testing.assert_close(class_divergence(student, teacher, cells, 1.0, weights),
                               (per_cell * weights[cells]).sum() / weights[cells].sum())
    assert float(class_divergence(teacher, teacher, cells)) == pytest.approx(0.0, abs=1e-6)
    nothing = class_divergence(student.requires_grad_(), teacher, torch.zeros_like(cells))
    nothing.backward()
    assert float(nothing.detach()) == 0.0 and not student.grad.any()


def agreement(model, reference, cocoon, frames):
    """Share of the occupied cells where ``model``'s class is ``reference``'s."""
    encoder = VolumeEncoder(cocoon.grid)
    volumes = torch.stack([torch.from_numpy(encode_frame(encoder, frame, 6).volume)
                           for frame in frames])
    occupied = volumes.abs().amax(dim=1) > 0
    with torch.no_grad():
        same = model.eval()(volumes).argmax(1) == reference(volumes).argmax(1)
    return float(same[occupied].float().mean())


def test_a_distilled_student_learns_its_teachers_classes(tmp_path, cocoon, frames, teacher):
    path, network = teacher
    plain = train(cocoon, frames, [], options(tmp_path / 'plain'))
    taught = train(cocoon, frames, [], options(tmp_path / 'taught', distill=str(path),
                                               distill_weight=20.0))
    plain_share = agreement(plain.model, network, cocoon, frames)
    taught_share = agreement(taught.model, network, cocoon, frames)
    assert taught_share > plain_share + 0.5, (plain_share, taught_share)
    recorded = load_checkpoint(taught.export_path)['extra']['training']['options']
    assert (recorded['distill'], recorded['distill_weight'],
            recorded['distill_temperature']) == (str(path), 20.0, 2.0)
    assert np.isfinite([h['loss'] for h in taught.history]).all()


def test_a_resume_keeps_its_teacher(tmp_path, cocoon, frames, teacher):
    path, _network = teacher
    first = train(cocoon, frames, [], options(tmp_path, distill=str(path), stop_after=1))
    for other in ({}, {'distill': str(path), 'distill_temperature': 4.0}):
        with pytest.raises(TrainingError, match='--distill'):
            train(cocoon, frames, [], options(tmp_path, resume=str(first.last_path), **other))
    resumed = train(cocoon, frames, [], options(tmp_path, distill=str(path),
                                                resume=str(first.last_path)))
    assert [h['epoch'] for h in resumed.history] == [0, 1, 2]


def test_a_teacher_that_cannot_teach_is_named(tmp_path, cocoon, frames, teacher):
    path, _network = teacher
    kitti = load_preset('kitti')
    with pytest.raises(DistillError, match='--distill .*teacher.pt'):
        train(kitti, toy_frames(kitti, 2, seed=0), [], options(tmp_path, distill=str(path)))
    with pytest.raises(TrainingError, match='--model squeezeseg'):
        train(cocoon, frames, [], options(tmp_path, distill=str(path), model='squeezeseg'))


@pytest.mark.parametrize('argv, match', [
    (['--distill-temperature', '0'], '--distill-temperature'),
    (['--distill-weight', '-1'], '--distill-weight'),
    (['--distill', 'no/such/teacher.pt'], '--distill'),
])
def test_bad_distillation_options_are_named_before_loading(argv, match, tmp_path, capsys):
    line = train_refusal(argv, tmp_path, capsys)
    assert match in line, line
