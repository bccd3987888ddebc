"""SqueezeSeg (Wu, Wan, Yue and Keutzer, ICRA 2018) as a peer of VolMap.

The network is the published one (the authors' TensorFlow release, ``squeezeSeg.py``): a
spherical range image of five channels (x, y, z, intensity, range) normalised by a stored
per-channel mean and standard deviation; ``conv1`` (3 x 3, stride 2 over the width only) and a
1 x 1 ``conv1_skip``; max-pools 3 x 3 with stride 2 over the width only after conv1, fire3 and
fire5; fire modules fire2 ... fire9 (squeeze 1 x 1, then expand 1 x 1 and 3 x 3, concatenated,
ReLU everywhere, no batch normalisation); fireDeconv10 ... 13 (squeeze, a transposed 1 x 4
convolution doubling the width, initialised bilinear, expand) each added to its skip (fire5,
fire3, conv1, conv1_skip); dropout; ``conv14`` 3 x 3 to the classes; and the recurrent CRF:
``crf_iterations`` rounds of mean-field message passing on a ``crf_window`` (3 x 5) around each
pixel, an angular Gaussian on the pixel offset and a bilateral Gaussian on the normalised xyz
difference, each through a learned class-compatibility (1 x 1) transform initialised to
``(1 - I) * coef``. As in the released code (not the paper's formula) the bilateral message is
the masked, xyz-weighted sum times the angular-weighted sum. ``crf`` False leaves it out.

What the paper's "-mod" (VolMap paper) does not state, chosen here:

* classes: ours (``config.class_names``: background, car, van, truck, pedestrian, cyclist), the
  loss the shared training's weighted cross-entropy on the CRF output, per pixel.
* rows from the laser (``Points.ring``), not from binned elevation: row ``r`` of a sensor's band
  is its layer ``layers - 1 - r`` (top laser first). Where a scan carries its ring (the
  simulator, ``kitti-rings:`` from the scan order) that is the true laser; a real KITTI ``.bin``
  has none, and the sensor front end derives it from the elevation with the HDL-64E's own
  vertical angles (:class:`volmap_ros.fusion.RingTable`), i.e. elevation bins whose boundaries
  are those of the lasers. Uniform elevation bins (26.9 / 64 degrees) would put two of the upper
  block's 0.33-degree lasers into one row and leave rows of the lower block empty.
* columns: azimuth about the sensor, ``fov / cols`` each, left edge first; for KITTI the front
  90 degrees in 512 columns (the paper's 64 x 512).
* the cocoon (five 4-layer sensors, 145 degrees each): one image of five bands stacked by rows,
  one band per sensor in rig order (4 rows each, 20 in all), each over its own sensor's 145
  degrees about its own mounting point and yaw, in 576 columns (the largest multiple of 16 not
  above its 580 native azimuth steps of 0.25 degrees). Each band is then what SqueezeSeg was
  designed for, a sensor's native scan pattern; one image about ``base_link`` would fold the
  overlapping sensors onto the same pixels and lose most points of the overlaps.
* input normalisation: KITTI uses the paper's statistics (``INPUT_MEAN``/``INPUT_STD`` of the
  release, velodyne frame), with x, y, z moved into base_link by the sensor's mounting
  translation; the cocoon's were measured on simulated training drives (see COCOON_INPUT_MEAN).
* initialisation: PyTorch's defaults for the convolutions, bilinear for the transposed ones.
* where several points fall into one pixel the nearest is the pixel's input (the paper's rule),
  and every point of the pixel takes the pixel's class.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, ClassVar, Sequence, TYPE_CHECKING

import numpy as np
import torch
from torch import nn
import torch.nn.functional as F  # noqa: N812

from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points
from volmap_ros.peers.base import PeerNet, Projected
from volmap_ros.volume import UNLABELLED

if TYPE_CHECKING:
    from volmap_ros.config import VolMapConfig

WIDTH_STRIDE = 16
"""The encoder halves the width four times (conv1, pool1, pool3, pool5): cols % 16 == 0."""
CHANNELS = ('x', 'y', 'z', 'intensity', 'range')

KITTI_INPUT_MEAN = (10.88, 0.23, -1.04, 0.21, 12.12)
KITTI_INPUT_STD = (11.47, 6.91, 0.86, 0.16, 12.32)
"""The release's KITTI statistics (x, y, z, intensity, range), LiDAR frame."""
COCOON_INPUT_MEAN = (-1.11, 0.84, 0.41, 0.22, 15.78)
COCOON_INPUT_STD = (18.56, 10.54, 0.27, 0.17, 12.27)
"""Cocoon statistics (base_link) by :func:`input_statistics` over the occupied pixels of 200
frames of the training drives (``sim:1000-1049:4``, the cocoon preset's image; 91 % of the
pixels occupied, every point covered)."""

LARGE_THETA = (0.9, 0.015)
SMALL_THETA = (0.6, 0.01)
"""The release's CRF (theta_a, theta_r): (0.9, 0.015) for background and car, (0.6, 0.01) for
pedestrian and cyclist; van and truck take the car's."""
SMALL_CLASSES = ('pedestrian', 'cyclist')


class SqueezeSegConfigError(VolmapError, ValueError):
    """A SqueezeSeg config field is impossible; the message names it."""


def _floats(value: Any) -> tuple[float, ...]:
    return tuple(float(v) for v in value)


def _ints(value: Any) -> tuple[int, ...]:
    return tuple(int(v) for v in value)


@dataclass(frozen=True)
class SqueezeSegConfig:
    """Shape of the range image and of the network.

    Attributes:
        rows, cols: the image (H, W); rows = sum(band_rows), cols a multiple of 16.
        in_channels: 5 (x, y, z, intensity, range).
        num_classes: C, the rig's class count.
        band_rows: rows of each sensor's band, rig order (its layers).
        band_origin: each band's projection centre in the vehicle frame, flattened (3 per band).
        band_yaw_deg: azimuth (about +x of the vehicle frame) of each band's centre column.
        band_fov_deg: azimuth span of each band (its columns are fov / cols degrees each).
        input_mean, input_std: per-channel normalisation (x, y, z, intensity, range).
        squeeze_width: the squeeze width of fire2 (16 published); every layer scales with it:
            conv1 4w, fire2-3 (w, 4w, 4w), fire4-5 (2w, 8w, 8w), fire6-7 (3w, 12w, 12w),
            fire8-9 (4w, 16w, 16w), fireDeconv10 (4w, 8w, 8w), 11 (2w, 4w, 4w), 12-13 (w, 2w, 2w).
        dropout: before conv14 (the release's keep_prob 0.5).
        crf: the recurrent CRF on (True) or off.
        crf_iterations: mean-field rounds (3 published).
        crf_window: (rows, cols) of the message-passing window, odd (3, 5 published).
        crf_theta_a: per class, std of the angular Gaussian (pixels).
        crf_theta_r: per class, std of the bilateral Gaussian (normalised xyz).
        crf_angular_coef, crf_bilateral_coef: initial off-diagonal compatibilities.
    """

    rows: int = 64
    cols: int = 512
    in_channels: int = 5
    num_classes: int = 6
    band_rows: tuple[int, ...] = (64,)
    band_origin: tuple[float, ...] = (0.0, 0.0, 1.73)
    band_yaw_deg: tuple[float, ...] = (0.0,)
    band_fov_deg: tuple[float, ...] = (90.0,)
    input_mean: tuple[float, ...] = KITTI_INPUT_MEAN
    input_std: tuple[float, ...] = KITTI_INPUT_STD
    squeeze_width: int = 16
    dropout: float = 0.5
    crf: bool = True
    crf_iterations: int = 3
    crf_window: tuple[int, ...] = (3, 5)
    crf_theta_a: tuple[float, ...] = (0.9, 0.9, 0.9, 0.9, 0.6, 0.6)
    crf_theta_r: tuple[float, ...] = (0.015, 0.015, 0.015, 0.015, 0.01, 0.01)
    crf_angular_coef: float = 0.02
    crf_bilateral_coef: float = 0.1

    def __post_init__(self) -> None:
        # Lists (a checkpoint read back, JSON) become tuples, so asdict/(**dict) round-trips.
        for name in ('band_origin', 'band_yaw_deg', 'band_fov_deg', 'input_mean', 'input_std',
                     'crf_theta_a', 'crf_theta_r'):
            object.__setattr__(self, name, _floats(getattr(self, name)))
        for name in ('band_rows', 'crf_window'):
            object.__setattr__(self, name, _ints(getattr(self, name)))
        self._validate()

    def _validate(self) -> None:
        def fail(name: str, why: str) -> None:
            raise SqueezeSegConfigError(f'squeezeseg.{name}: {why}, got {getattr(self, name)!r}')

        if self.cols < WIDTH_STRIDE or self.cols % WIDTH_STRIDE:
            fail('cols', f'must be a positive multiple of {WIDTH_STRIDE}')
        if self.in_channels != len(CHANNELS):
            fail('in_channels', f'must be {len(CHANNELS)} ({", ".join(CHANNELS)})')
        if self.num_classes < 2:
            fail('num_classes', 'must be >= 2')
        bands = len(self.band_rows)
        if bands < 1 or min(self.band_rows) < 1:
            fail('band_rows', 'needs one band of >= 1 row per sensor')
        if sum(self.band_rows) != self.rows:
            fail('rows', f'must be the sum of band_rows ({sum(self.band_rows)})')
        if len(self.band_origin) != 3 * bands:
            fail('band_origin', f'needs 3 values per band ({3 * bands})')
        for name in ('band_yaw_deg', 'band_fov_deg'):
            if len(getattr(self, name)) != bands:
                fail(name, f'needs one value per band ({bands})')
        if not all(0.0 < fov <= 360.0 for fov in self.band_fov_deg):
            fail('band_fov_deg', 'each must be in (0, 360]')
        for name in ('input_mean', 'input_std'):
            if len(getattr(self, name)) != self.in_channels:
                fail(name, f'needs {self.in_channels} values')
        if not all(s > 0 for s in self.input_std):
            fail('input_std', 'each must be > 0')
        if self.squeeze_width < 1:
            fail('squeeze_width', 'must be >= 1')
        if not 0.0 <= self.dropout < 1.0:
            fail('dropout', 'must be in [0, 1)')
        if self.crf_iterations < 1:
            fail('crf_iterations', 'must be >= 1')
        if len(self.crf_window) != 2 or any(k < 1 or k % 2 == 0 for k in self.crf_window):
            fail('crf_window', 'must be two odd sizes (rows, cols)')
        for name in ('crf_theta_a', 'crf_theta_r'):
            values = getattr(self, name)
            if len(values) != self.num_classes or not all(v > 0 for v in values):
                fail(name, f'needs {self.num_classes} positive values (one per class)')

    @property
    def positions(self) -> int:
        """P: output positions (pixels) per frame."""
        return self.rows * self.cols

    @classmethod
    def for_rig(cls, config: 'VolMapConfig', **overrides: Any) -> 'SqueezeSegConfig':
        """The preset's default image and network for a rig (see the module docstring).

        One band per sensor: its layers as rows, its mounting point and yaw as centre, its
        horizontal field of view (at most ``grid.azimuth_fov_deg``) as span; the columns the
        largest multiple of 16 not above the native azimuth steps (KITTI: 90 / 0.1728 -> 512,
        the paper's; cocoon: 145 / 0.25 -> 576). ``overrides`` replace any field.
        """
        sensors = config.sensors
        fov = tuple(min(s.horizontal_fov_deg, config.grid.azimuth_fov_deg) for s in sensors)
        steps = max(f / s.horizontal_resolution_deg for f, s in zip(fov, sensors))
        cols = max(WIDTH_STRIDE, WIDTH_STRIDE * int(steps // WIDTH_STRIDE))
        if config.model.preset == 'kitti':
            shift = np.asarray(sensors[0].translation, np.float64)
            mean = tuple(float(v) for v in np.asarray(KITTI_INPUT_MEAN)
                         + np.concatenate([shift, [0.0, 0.0]]))
            std = KITTI_INPUT_STD
        else:
            mean, std = COCOON_INPUT_MEAN, COCOON_INPUT_STD
        thetas = [SMALL_THETA if name in SMALL_CLASSES else LARGE_THETA
                  for name in config.class_names]
        values: dict[str, Any] = {
            'rows': sum(s.layers for s in sensors), 'cols': cols,
            'num_classes': len(config.class_names),
            'band_rows': tuple(s.layers for s in sensors),
            'band_origin': tuple(float(v) for s in sensors for v in s.translation),
            'band_yaw_deg': tuple(float(s.rotation_rpy_deg[2]) for s in sensors),
            'band_fov_deg': fov, 'input_mean': mean, 'input_std': std,
            'crf_theta_a': tuple(t[0] for t in thetas),
            'crf_theta_r': tuple(t[1] for t in thetas),
        }
        unknown = sorted(set(overrides) - {f.name for f in dataclasses.fields(cls)})
        if unknown:
            raise SqueezeSegConfigError(f'squeezeseg.{unknown[0]}: not a SqueezeSeg field')
        values.update(overrides)
        return cls(**values)


# --------------------------------------------------------------------------- projection

@dataclass
class RangeImage(Projected):
    """A :class:`Projected` range image that also knows, per pixel, the point it shows.

    Attributes:
        kept: (P,) int64 index of the point whose values fill each pixel (the nearest of the
            pixel's points), -1 for an empty pixel.
    """

    kept: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, np.int64))


def pixel_of_points(config: SqueezeSegConfig, points: Points) -> tuple[np.ndarray, np.ndarray]:
    """Each point's pixel and its range from its band's centre.

    Args:
        config: the image layout.
        points: (N) vehicle-frame points; ``sensor`` picks the band, ``ring`` the row.

    Returns:
        pixel (N,) int64 flat ``row * cols + col`` (-1 outside its band's field of view, for a
        sensor index without a band, or at range 0) and range (N,) float64, metres.
    """
    bands = len(config.band_rows)
    sensor = points.sensor.astype(np.int64)
    known = sensor < bands
    band = np.where(known, sensor, 0)
    origin = np.asarray(config.band_origin, np.float64).reshape(bands, 3)[band]
    delta = points.xyz.astype(np.float64) - origin
    distance = np.sqrt(np.einsum('ij,ij->i', delta, delta))
    fov = np.asarray(config.band_fov_deg, np.float64)[band]
    azimuth = np.degrees(np.arctan2(delta[:, 1], delta[:, 0]))
    azimuth = azimuth - np.asarray(config.band_yaw_deg, np.float64)[band]
    azimuth = (azimuth + 180.0) % 360.0 - 180.0                      # (-180, 180]
    col = np.floor((fov / 2 - azimuth) / fov * config.cols).astype(np.int64)
    col = np.where(fov >= 360.0, col % config.cols, col)   # a full turn wraps round
    layers = np.asarray(config.band_rows, np.int64)[band]
    first_row = np.concatenate([[0], np.cumsum(config.band_rows)[:-1]]).astype(np.int64)[band]
    ring = np.minimum(points.ring.astype(np.int64), layers - 1)
    row = first_row + layers - 1 - ring
    covered = known & (col >= 0) & (col < config.cols) & (distance > 0)
    pixel = np.where(covered, row * config.cols + col, -1)
    return pixel, distance


def project_points(config: SqueezeSegConfig, points: Points) -> RangeImage:
    """Fused vehicle-frame points (N) -> the (5, rows, cols) float32 range image.

    Channels x, y, z (vehicle frame), intensity, range of each pixel's nearest point; zeros
    where a pixel holds no point. ``point_index`` (N,) is each point's pixel (-1 not covered).
    """
    pixel, distance = pixel_of_points(config, points)
    positions = config.positions
    covered = np.flatnonzero(pixel >= 0)
    # Nearest first within each pixel: sort by (pixel, range); the first of each run is kept.
    order = covered[np.lexsort((distance[covered], pixel[covered]))]
    first = np.ones(order.size, bool)
    first[1:] = pixel[order[1:]] != pixel[order[:-1]]
    kept_points = order[first]
    kept_pixels = pixel[kept_points]
    image = np.zeros((config.in_channels, positions), np.float32)
    image[0:3, kept_pixels] = points.xyz[kept_points].T
    image[3, kept_pixels] = points.intensity[kept_points]
    image[4, kept_pixels] = distance[kept_points]
    kept = np.full(positions, -1, np.int64)
    kept[kept_pixels] = kept_points
    return RangeImage(inputs=image.reshape(config.in_channels, config.rows, config.cols),
                      point_index=pixel, kept=kept)


Statistics = tuple[tuple[float, ...], tuple[float, ...]]


def input_statistics(images: Sequence[np.ndarray]) -> Statistics:
    """Per-channel mean and std over the occupied pixels (range > 0) of (5, H, W) images:
    how the cocoon's ``input_mean``/``input_std`` were measured."""
    columns = [image.reshape(image.shape[0], -1) for image in images]
    occupied = np.concatenate([c[:, c[4] > 0] for c in columns], axis=1).astype(np.float64)
    if occupied.shape[1] == 0:
        raise SqueezeSegConfigError('input_statistics: the images hold no occupied pixel')
    return (tuple(float(v) for v in occupied.mean(axis=1)),
            tuple(float(max(v, 1e-3)) for v in occupied.std(axis=1)))


# --------------------------------------------------------------------------- network

class Fire(nn.Module):
    """Squeeze 1 x 1 -> expand 1 x 1 and 3 x 3, concatenated; ReLU after each."""

    def __init__(self, cin: int, squeeze: int, expand: int) -> None:
        super().__init__()
        self.squeeze = nn.Conv2d(cin, squeeze, 1)
        self.expand1x1 = nn.Conv2d(squeeze, expand, 1)
        self.expand3x3 = nn.Conv2d(squeeze, expand, 3, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        s = F.relu(self.squeeze(x))
        return torch.cat([F.relu(self.expand1x1(s)), F.relu(self.expand3x3(s))], dim=1)


class FireDeconv(nn.Module):
    """Squeeze 1 x 1 -> transposed 1 x 4 convolution, stride (1, 2) (width x 2) -> expand."""

    def __init__(self, cin: int, squeeze: int, expand: int) -> None:
        super().__init__()
        self.squeeze = nn.Conv2d(cin, squeeze, 1)
        self.deconv = nn.ConvTranspose2d(squeeze, squeeze, (1, 4), stride=(1, 2),
                                         padding=(0, 1))
        self.expand1x1 = nn.Conv2d(squeeze, expand, 1)
        self.expand3x3 = nn.Conv2d(squeeze, expand, 3, padding=1)
        with torch.no_grad():  # bilinear upsampling of each channel, as the release starts
            self.deconv.weight.zero_()
            self.deconv.bias.zero_()
            kernel = torch.tensor([0.25, 0.75, 0.75, 0.25])
            index = torch.arange(squeeze)
            self.deconv.weight[index, index, 0, :] = kernel

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        s = F.relu(self.deconv(F.relu(self.squeeze(x))))
        return torch.cat([F.relu(self.expand1x1(s)), F.relu(self.expand3x3(s))], dim=1)


class RecurrentCRF(nn.Module):
    """SqueezeSeg's CRF as an RNN over the range image.

    Each of ``crf_iterations`` rounds: Q = softmax(logits); over the window's neighbours k
    (centre left out, zero beyond the image) an angular message ``A = sum_k g_k Q_k`` with
    ``g_k = exp(-|offset_k|^2 / (2 theta_a^2))`` per class, and a bilateral message
    ``B = m * A * sum_k m_k Q_k exp(-|p - p_k|^2 / (2 theta_r^2))`` (m the occupied-pixel mask,
    p the normalised xyz); logits <- unary logits - (K_a A + K_b B), K the learned (C, C)
    compatibilities. The neighbours are slices of a padded copy, one per window offset (plain
    slices: exportable to ONNX).
    """

    def __init__(self, config: SqueezeSegConfig) -> None:
        super().__init__()
        c = config.num_classes
        off_diagonal = torch.ones(c, c) - torch.eye(c)
        self.angular_compat = nn.Parameter(off_diagonal * config.crf_angular_coef)
        self.bilateral_compat = nn.Parameter(off_diagonal * config.crf_bilateral_coef)
        self.iterations = config.crf_iterations
        kh, kw = config.crf_window
        self.pad = (kh // 2, kw // 2)
        self.offsets = [(dz, da) for dz in range(kh) for da in range(kw)
                        if (dz, da) != self.pad]
        dz = torch.arange(kh, dtype=torch.float32).reshape(kh, 1) - self.pad[0]
        da = torch.arange(kw, dtype=torch.float32).reshape(1, kw) - self.pad[1]
        theta_a = torch.tensor(config.crf_theta_a).reshape(c, 1, 1)
        kernel = torch.exp(-(dz ** 2 + da ** 2) / (2 * theta_a ** 2))   # (C, kh, kw)
        kernel[:, self.pad[0], self.pad[1]] = 0.0
        self.register_buffer('angular_kernel', kernel.reshape(c, 1, kh, kw), persistent=False)
        inverse = 1.0 / (2 * torch.tensor(config.crf_theta_r) ** 2)
        self.register_buffer('inverse_2theta_r2', inverse.reshape(1, c, 1, 1),
                             persistent=False)

    def _neighbours(self, x: torch.Tensor) -> list[torch.Tensor]:
        """(B, K, H, W) -> one (B, K, H, W) view per window offset (zero beyond the image)."""
        h, w = x.shape[-2:]
        ph, pw = self.pad
        padded = F.pad(x, (pw, pw, ph, ph))
        return [padded[:, :, dz:dz + h, da:da + w] for dz, da in self.offsets]

    def forward(self, logits: torch.Tensor, xyz: torch.Tensor, mask: torch.Tensor
                ) -> torch.Tensor:
        """logits (B, C, H, W), normalised xyz (B, 3, H, W), mask (B, 1, H, W) -> (B, C, H, W).
        """
        # Per offset, the bilateral weight times the neighbour's mask: (B, C, H, W) each.
        # (exp's argument clipped at -80, where it is 0 for float32 anyway: far below, the
        # vectorised exp takes a slow path, 5 x the whole CRF's time.)
        bilateral = [torch.exp(torch.clamp(((xyz - near) ** 2).sum(1, keepdim=True)
                                           * -self.inverse_2theta_r2, min=-80.0)) * near_mask
                     for near, near_mask in zip(self._neighbours(xyz),
                                                self._neighbours(mask))]
        classes = logits.shape[1]
        out = logits
        for _ in range(self.iterations):
            q = torch.softmax(out, dim=1)
            angular = F.conv2d(q, self.angular_kernel, padding=self.pad, groups=classes)
            near_q = self._neighbours(q)
            message = near_q[0] * bilateral[0]
            for near, weight in zip(near_q[1:], bilateral[1:]):
                message = message + near * weight
            bi = message * mask * angular
            pairwise = (torch.einsum('dc,bchw->bdhw', self.angular_compat, angular)
                        + torch.einsum('dc,bchw->bdhw', self.bilateral_compat, bi))
            out = logits - pairwise
        return out


class SqueezeSeg(PeerNet):
    """SqueezeSeg on the rig's range image: (B, 5, H, W) raw channels -> (B, C, H * W)."""

    KIND: ClassVar[str] = 'squeezeseg'
    CONFIG_CLASS: ClassVar[type] = SqueezeSegConfig

    def __init__(self, config: SqueezeSegConfig = SqueezeSegConfig()) -> None:
        super().__init__(config)
        w = config.squeeze_width
        cin = config.in_channels
        self.conv1 = nn.Conv2d(cin, 4 * w, 3, stride=(1, 2), padding=1)
        self.conv1_skip = nn.Conv2d(cin, 4 * w, 1)
        self.pool = nn.MaxPool2d(3, stride=(1, 2), padding=1)
        self.fire2 = Fire(4 * w, w, 4 * w)
        self.fire3 = Fire(8 * w, w, 4 * w)
        self.fire4 = Fire(8 * w, 2 * w, 8 * w)
        self.fire5 = Fire(16 * w, 2 * w, 8 * w)
        self.fire6 = Fire(16 * w, 3 * w, 12 * w)
        self.fire7 = Fire(24 * w, 3 * w, 12 * w)
        self.fire8 = Fire(24 * w, 4 * w, 16 * w)
        self.fire9 = Fire(32 * w, 4 * w, 16 * w)
        self.fire_deconv10 = FireDeconv(32 * w, 4 * w, 8 * w)
        self.fire_deconv11 = FireDeconv(16 * w, 2 * w, 4 * w)
        self.fire_deconv12 = FireDeconv(8 * w, w, 2 * w)
        self.fire_deconv13 = FireDeconv(4 * w, w, 2 * w)
        self.drop = nn.Dropout(config.dropout)
        self.conv14 = nn.Conv2d(4 * w, config.num_classes, 3, padding=1)
        self.crf = RecurrentCRF(config) if config.crf else None
        self.register_buffer('mean', torch.tensor(config.input_mean).reshape(1, -1, 1, 1),
                             persistent=False)
        self.register_buffer('std', torch.tensor(config.input_std).reshape(1, -1, 1, 1),
                             persistent=False)
        # The training loop feeds channels-last batches; oneDNN runs them ~20 % faster when the
        # weights are channels-last too (loading a state dict keeps the layout).
        self.to(memory_format=torch.channels_last)

    # ---------------------------------------------------------------- the peer interface

    def project(self, points: Points, rng: np.random.Generator | None = None) -> RangeImage:
        """Fused vehicle-frame points (N) -> :class:`RangeImage` (deterministic; rng unused)."""
        return project_points(self.config, points)

    def forward(self, inputs: torch.Tensor, **extra: torch.Tensor) -> torch.Tensor:
        """(B, 5, H, W) raw range images (zeros where empty) -> logits (B, C, H * W)."""
        mask = (inputs[:, 4:5] > 0).to(inputs.dtype)
        x = (inputs - self.mean) / self.std
        conv1 = F.relu(self.conv1(x))
        skip = F.relu(self.conv1_skip(x))
        fire3 = self.fire3(self.fire2(self.pool(conv1)))
        fire5 = self.fire5(self.fire4(self.pool(fire3)))
        fire9 = self.fire9(self.fire8(self.fire7(self.fire6(self.pool(fire5)))))
        up = self.fire_deconv10(fire9) + fire5
        up = self.fire_deconv11(up) + fire3
        up = self.fire_deconv12(up) + conv1
        up = self.fire_deconv13(up) + skip
        logits = self.conv14(self.drop(up))
        if self.crf is not None:
            logits = self.crf(logits, x[:, 0:3], mask)
        return logits.flatten(2)

    def position_targets(self, projected: Projected, point_labels: np.ndarray) -> np.ndarray:
        """(N,) uint8 point labels -> (P,) int64: the label of each pixel's kept (nearest)
        point, 255 for an empty pixel or an unlabelled kept point."""
        kept = getattr(projected, 'kept', None)
        if kept is None:
            raise SqueezeSegConfigError('position_targets: needs the RangeImage that '
                                        'SqueezeSeg.project returned (it has no kept points)')
        labels = np.asarray(point_labels)
        if labels.shape[0] != projected.point_index.shape[0]:
            raise SqueezeSegConfigError(f'position_targets: {labels.shape[0]} labels for '
                                        f'{projected.point_index.shape[0]} points')
        target = np.full(kept.shape[0], UNLABELLED, np.int64)
        full = kept >= 0
        target[full] = labels[kept[full]]
        return target
