"""PointNet++ SSG for semantic segmentation (Qi et al. 2017), the ``pointnet2_sem_seg`` layout,
in pure PyTorch (no CUDA ops), as a peer of VolMapNet.

The network: four set-abstraction levels (farthest point sampling, ball query with a fixed
neighbour count, relative coordinates concatenated with the features, a shared MLP of 1 x 1
convolutions + BN + ReLU, max pool over the neighbours), four feature-propagation levels
(inverse-squared-distance weighted interpolation from the 3 nearest coarser points, concatenated
with the skip features, a unit PointNet), a per-point head (1 x 1 conv + BN + ReLU, dropout,
1 x 1 conv to the classes). Widths, neighbour counts and sample counts are those of the paper's
SSG segmentation network; the radii are in metres, chosen for LiDAR scans (see
:meth:`PointNet2Config.for_rig` and docs/peers.md (PointNet++)).

The projection: the fused points inside the rig's grid ROI (what VolMap sees) are sampled to a
fixed count P, uniformly at random without replacement, by the caller's generator (training) or
one of a fixed seed (inference: deterministic); fewer than P points are all taken and then
repeated. Each ROI point takes the class of its nearest sampled point (exact 3-D
nearest neighbour, :func:`nearest_index`); points outside the ROI are not covered (255).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
import itertools
from typing import ClassVar, Sequence

import numpy as np
import torch
from torch import nn

from volmap_ros.config import GridConfig, VolMapConfig
from volmap_ros.errors import VolmapError
from volmap_ros.fusion import Points
from volmap_ros.peers.base import PeerNet, Projected
from volmap_ros.volume import UNLABELLED, VolumeEncoder

KITTI_POINTS = 16384
"""P for a 64-layer scan's front view (the PointNet++ KITTI setting of the VolMap paper)."""
COCOON_POINTS = 8192
"""P for the cocoon's ROI (five 4-layer LiDARs: fewer points per frame than one HDL-64E)."""

KITTI_RADII = (1.5, 4.0, 10.0, 25.0)
"""Ball radii (m) for KITTI: about 3 x the median spacing of each level's FPS centroids on
real HDL-64E front views (object 000000: 0.51, 1.23, 3.05, 8.25 m; tracking 0000/000000:
0.65, 1.60, 3.77, 8.99 m), the paper's radius-to-spacing ratio (0.1 m over 1024 centroids of
a 1 m block)."""
COCOON_RADII = (1.0, 3.0, 10.0, 30.0)
"""Ball radii (m) for the cocoon, the same rule on simulated frames (sim:1, about 7600 ROI
points: 0.35, 1.10, 3.60, 10.95 m)."""
SAMPLING_SEED = 0
"""The sampling generator's seed when ``project`` gets none (inference: deterministic, and
distributed as at training time)."""

NN_CELLS_M = (0.15, 0.6, 2.4, 9.6)
"""Voxel sizes (m) of the grid searches of :func:`nearest_index`, finest first; a query whose
nearest candidate is farther than the voxel size goes on to the next, then to brute force."""
NN_MAX_PAIRS = 4_000_000
"""Query-candidate pairs per block of :func:`nearest_index` (bounds its memory)."""


class PointNet2ConfigError(VolmapError, ValueError):
    """A PointNet++ configuration value is invalid; the message names the field."""


class PointNet2ExportError(VolmapError, RuntimeError):
    """PointNet++ cannot be exported to ONNX (it runs on eager PyTorch)."""


@dataclass(frozen=True)
class PointNet2Config:
    """Shape of the PointNet++ SSG network and of its input sampling.

    Attributes:
        num_points: P, sampled points per frame (the network's input and output positions).
        in_channels: 4 = x, y, z (vehicle frame, m) and intensity / intensity_max; 3 = x, y, z.
        num_classes: K.
        npoints: centroids of each set-abstraction level (strictly decreasing, <= num_points).
        radii: ball-query radius of each level, m.
        nsamples: neighbours per centroid of each level.
        sa_mlps: shared-MLP widths of each set-abstraction level.
        fp_mlps: unit-PointNet widths of each feature-propagation level, coarsest first.
        head_width: width of the per-point head's hidden layer.
        dropout: dropout before the classifier.
        x_min, x_max, y_min, y_max, cell_size, azimuth_fov_deg: the rig's grid ROI (a point is
            covered where VolMap's volume has a cell for it).
        intensity_max: the rig's intensity scale (the grid's).
    """

    num_points: int = KITTI_POINTS
    in_channels: int = 4
    num_classes: int = 6
    npoints: tuple[int, ...] = (1024, 256, 64, 16)
    radii: tuple[float, ...] = KITTI_RADII
    nsamples: tuple[int, ...] = (32, 32, 32, 32)
    sa_mlps: tuple[tuple[int, ...], ...] = ((32, 32, 64), (64, 64, 128), (128, 128, 256),
                                            (256, 256, 512))
    fp_mlps: tuple[tuple[int, ...], ...] = ((256, 256), (256, 256), (256, 128),
                                            (128, 128, 128))
    head_width: int = 128
    dropout: float = 0.5
    x_min: float = 0.0
    x_max: float = 64.0
    y_min: float = -22.4
    y_max: float = 22.4
    cell_size: float = 0.4
    azimuth_fov_deg: float = 90.0
    intensity_max: float = 1.0

    def __post_init__(self) -> None:
        # Lists (a checkpoint read back from JSON or YAML) become tuples, so that the config
        # stays hashable and equal to the one it was saved from.
        for name in ('npoints', 'radii', 'nsamples'):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        for name in ('sa_mlps', 'fp_mlps'):
            object.__setattr__(self, name, tuple(tuple(w) for w in getattr(self, name)))
        self._validate()

    def _validate(self) -> None:
        def fail(name: str, why: str) -> None:
            raise PointNet2ConfigError(f'pointnet2.{name}: {why}, got {getattr(self, name)!r}')

        if self.num_points < 1:
            fail('num_points', 'must be >= 1')
        if self.in_channels not in (3, 4):
            fail('in_channels', 'must be 3 (x, y, z) or 4 (x, y, z, intensity)')
        if self.num_classes < 2:
            fail('num_classes', 'must be >= 2')
        levels = len(self.npoints)
        if levels < 1:
            fail('npoints', 'need at least one set-abstraction level')
        for name in ('radii', 'nsamples', 'sa_mlps', 'fp_mlps'):
            if len(getattr(self, name)) != levels:
                fail(name, f'need one entry per level ({levels}, as npoints)')
        if any(n < 1 for n in self.npoints) or any(
                a <= b for a, b in zip(self.npoints, self.npoints[1:])):
            fail('npoints', 'must be positive and strictly decreasing')
        if self.npoints[0] > self.num_points:
            fail('npoints', f'the first level cannot exceed num_points={self.num_points}')
        if any(not r > 0 for r in self.radii):
            fail('radii', 'must be > 0')
        if any(k < 1 for k in self.nsamples):
            fail('nsamples', 'must be >= 1')
        for name in ('sa_mlps', 'fp_mlps'):
            if any(not widths or min(widths) < 1 for widths in getattr(self, name)):
                fail(name, 'each level needs one or more positive widths')
        if self.head_width < 1:
            fail('head_width', 'must be >= 1')
        if not 0.0 <= self.dropout < 1.0:
            fail('dropout', 'must be in [0, 1)')
        if not (self.x_max > self.x_min and self.y_max > self.y_min and self.cell_size > 0):
            raise PointNet2ConfigError(
                'pointnet2.x_min/x_max/y_min/y_max/cell_size: need x_max > x_min, '
                f'y_max > y_min, cell_size > 0, got {self.x_min}, {self.x_max}, {self.y_min}, '
                f'{self.y_max}, {self.cell_size}')
        if not 0.0 < self.azimuth_fov_deg <= 360.0:
            fail('azimuth_fov_deg', 'must be in (0, 360]')
        if not self.intensity_max > 0:
            fail('intensity_max', 'must be > 0')

    @property
    def grid(self) -> GridConfig:
        """The ROI as the rig's :class:`GridConfig` (one channel: only the cells matter)."""
        return GridConfig(self.x_min, self.x_max, self.y_min, self.y_max, self.cell_size, 1,
                          self.azimuth_fov_deg, self.intensity_max)

    @classmethod
    def for_rig(cls, config: VolMapConfig, **overrides) -> 'PointNet2Config':
        """The preset's default: the rig's grid ROI and classes; a rig of 32 or more layers
        (KITTI's HDL-64E) gets P = 16384 and KITTI_RADII, a sparser one (the cocoon) P = 8192
        and COCOON_RADII. ``overrides``: any other field values."""
        g = config.grid
        dense = sum(s.layers for s in config.sensors) >= 32
        values = {'num_points': KITTI_POINTS if dense else COCOON_POINTS,
                  'num_classes': len(config.class_names),
                  'radii': KITTI_RADII if dense else COCOON_RADII,
                  'x_min': g.x_min, 'x_max': g.x_max, 'y_min': g.y_min, 'y_max': g.y_max,
                  'cell_size': g.cell_size, 'azimuth_fov_deg': g.azimuth_fov_deg,
                  'intensity_max': g.intensity_max}
        unknown = set(overrides) - {f.name for f in fields(cls)}
        if unknown:
            raise PointNet2ConfigError(f'pointnet2: unknown option(s) {sorted(unknown)}')
        values.update(overrides)
        return cls(**values)


# --------------------------------------------------------------------------- geometry (torch)

def square_distance(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Squared distances, (B, S, 3) x (B, N, 3) -> (B, S, N), by |a|^2 - 2 a.b + |b|^2 (float32
    rounding: about 1e-7 x the squared coordinate magnitude; centre the points first)."""
    d = torch.baddbmm((a * a).sum(-1, keepdim=True), a, b.transpose(1, 2), alpha=-2.0)
    d += (b * b).sum(-1).unsqueeze(1)
    return d.clamp_min_(0.0)


def index_points(points: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """Gather per batch: points (B, N, C), index (B, *S) int64 -> (B, *S, C)."""
    batch = torch.arange(points.shape[0], device=points.device).view(
        -1, *([1] * (index.dim() - 1)))
    return points[batch, index]


def farthest_point_sample(xyz: torch.Tensor, npoint: int) -> torch.Tensor:
    """Farthest point sampling, batched: (B, N, 3) -> (B, npoint) int64 indices.

    Starts at index 0 of each cloud (the input order is random: see :func:`sample_positions`),
    then repeatedly takes the point farthest from those taken. The loop runs over the npoint
    iterations (inherent to FPS), each a dozen tensor ops over all B x N points, one coordinate
    at a time: a (B, N) operand stays below PyTorch's parallel grain size, so the ops run on the
    calling thread (with a (B, N, 3) operand each op would fork and join the intra-op threads,
    which costs 25 times as much on a loaded 2-core machine: 3.4 s instead of 0.12 s for
    16384 -> 1024 points).
    """
    batch_size, count, _ = xyz.shape
    if npoint > count:
        raise ValueError(f'farthest_point_sample: npoint={npoint} > {count} points')
    x, y, z = (xyz[..., axis].contiguous() for axis in range(3))
    chosen = torch.zeros(batch_size, npoint, dtype=torch.int64, device=xyz.device)
    nearest = torch.full((batch_size, count), float('inf'), dtype=xyz.dtype, device=xyz.device)
    farthest = torch.zeros(batch_size, 1, dtype=torch.int64, device=xyz.device)
    distance = torch.empty_like(nearest)
    scratch = torch.empty_like(nearest)
    for i in range(npoint):
        chosen[:, i:i + 1] = farthest
        torch.sub(x, x.gather(1, farthest), out=distance)
        distance.square_()
        torch.sub(y, y.gather(1, farthest), out=scratch)
        distance.addcmul_(scratch, scratch)
        torch.sub(z, z.gather(1, farthest), out=scratch)
        distance.addcmul_(scratch, scratch)
        torch.minimum(nearest, distance, out=nearest)
        farthest = nearest.argmax(-1, keepdim=True)
    return chosen


def ball_query(radius: float, nsample: int, xyz: torch.Tensor, centres: torch.Tensor
               ) -> torch.Tensor:
    """Neighbours within ``radius`` of each centre: (B, N, 3), (B, S, 3) -> (B, S, nsample)
    int64 indices into N.

    As the reference CUDA op: the first ``nsample`` points within the ball in index order,
    the rest of the slots filled with the first of them (a centre taken from ``xyz`` always
    finds itself).
    """
    count = xyz.shape[1]
    inside = square_distance(centres, xyz) <= radius * radius
    order = torch.arange(count, dtype=torch.float32, device=xyz.device)
    key = torch.where(inside, order, torch.tensor(float(count), device=xyz.device))
    k = min(nsample, count)
    index = key.topk(k, dim=-1, largest=False, sorted=True).values.long()
    first = index[..., :1]
    first = torch.where(first == count, torch.zeros_like(first), first)
    index = torch.where(index == count, first, index)
    if k < nsample:
        index = torch.cat([index, first.expand(*first.shape[:-1], nsample - k)], dim=-1)
    return index


# --------------------------------------------------------------------------- the network

def _mlp(widths: Sequence[int], cin: int, conv: type, norm: type) -> nn.Sequential:
    layers: list[nn.Module] = []
    for width in widths:
        layers += [conv(cin, width, 1, bias=False), norm(width), nn.ReLU(inplace=True)]
        cin = width
    return nn.Sequential(*layers)


class SetAbstraction(nn.Module):
    """FPS centroids, ball-query groups, [relative xyz, features] -> shared MLP -> max pool."""

    def __init__(self, npoint: int, radius: float, nsample: int, in_channels: int,
                 widths: Sequence[int]) -> None:
        super().__init__()
        self.npoint, self.radius, self.nsample = npoint, radius, nsample
        self.mlp = _mlp(widths, in_channels + 3, nn.Conv2d, nn.BatchNorm2d)

    def forward(self, xyz: torch.Tensor, features: torch.Tensor
                ) -> tuple[torch.Tensor, torch.Tensor]:
        """xyz (B, N, 3), features (B, N, D) -> centroids (B, S, 3), features (B, S, D')."""
        with torch.no_grad():
            centres = index_points(xyz, farthest_point_sample(xyz, self.npoint))
            group = ball_query(self.radius, self.nsample, xyz, centres)     # (B, S, K)
        relative = index_points(xyz, group) - centres.unsqueeze(2)          # (B, S, K, 3)
        grouped = torch.cat([relative, index_points(features, group)], -1)  # (B, S, K, 3 + D)
        out = self.mlp(grouped.permute(0, 3, 2, 1))                         # (B, D', K, S)
        return centres, out.amax(2).transpose(1, 2)


class FeaturePropagation(nn.Module):
    """3-NN inverse-squared-distance interpolation to the finer level, skip concat, unit
    PointNet (1 x 1 conv + BN + ReLU)."""

    def __init__(self, in_channels: int, widths: Sequence[int]) -> None:
        super().__init__()
        self.mlp = _mlp(widths, in_channels, nn.Conv1d, nn.BatchNorm1d)

    def forward(self, fine_xyz: torch.Tensor, coarse_xyz: torch.Tensor,
                fine: torch.Tensor | None, coarse: torch.Tensor) -> torch.Tensor:
        """(B, N, 3), (B, S, 3), (B, N, D1) or None, (B, S, D2) -> (B, N, D')."""
        if coarse_xyz.shape[1] == 1:
            interpolated = coarse.expand(-1, fine_xyz.shape[1], -1)
        else:
            with torch.no_grad():
                k = min(3, coarse_xyz.shape[1])
                d2, near = square_distance(fine_xyz, coarse_xyz).topk(k, -1, largest=False)
                weight = 1.0 / (d2 + 1e-8)
                weight /= weight.sum(-1, keepdim=True)                      # (B, N, k)
            interpolated = (index_points(coarse, near) * weight.unsqueeze(-1)).sum(2)
        if fine is not None:
            interpolated = torch.cat([fine, interpolated], -1)
        return self.mlp(interpolated.transpose(1, 2)).transpose(1, 2)


@dataclass
class SampledPoints(Projected):
    """:class:`Projected` with the sampled points' origin (``extra`` stays empty: the network
    needs nothing else, and an unused ONNX input would break the export).

    Attributes:
        source: (P,) int64 index of the fused point at each position (-1 when the ROI is
            empty); positions past the ROI's point count repeat earlier points.
    """

    source: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


class PointNet2(PeerNet):
    """PointNet++ SSG segmentation: (B, C, P) sampled points -> (B, K, P) logits."""

    KIND: ClassVar[str] = 'pointnet2'
    CONFIG_CLASS: ClassVar[type] = PointNet2Config

    def __init__(self, config: PointNet2Config = PointNet2Config()) -> None:
        super().__init__(config)
        self._roi = VolumeEncoder(config.grid)
        self.sa = nn.ModuleList()
        cin, skips = config.in_channels, []
        for npoint, radius, nsample, widths in zip(config.npoints, config.radii,
                                                   config.nsamples, config.sa_mlps):
            skips.append(cin)
            self.sa.append(SetAbstraction(npoint, radius, nsample, cin, widths))
            cin = widths[-1]
        self.fp = nn.ModuleList()
        for level, widths in enumerate(config.fp_mlps):
            # Coarsest first; the finest level (the input points) has no skip features, as in
            # the reference network, whose fp1 takes the interpolated features alone.
            skip = skips[-1 - level] if level < len(skips) - 1 else 0
            self.fp.append(FeaturePropagation(cin + skip, widths))
            cin = widths[-1]
        self.head = nn.Sequential(
            nn.Conv1d(cin, config.head_width, 1, bias=False), nn.BatchNorm1d(config.head_width),
            nn.ReLU(inplace=True), nn.Dropout(config.dropout),
            nn.Conv1d(config.head_width, config.num_classes, 1))

    # ----------------------------------------------------------------------- network

    def forward(self, inputs: torch.Tensor, **extra: torch.Tensor) -> torch.Tensor:
        """(B, C, P) float (x, y, z[, intensity]) -> (B, K, P) logits (no ``extra``)."""
        if torch.onnx.is_in_onnx_export():
            # Traced, FPS would unroll into npoint copies of its loop body (1360 iterations
            # here) and the in-place ops do not translate: fail at once, so the engine falls
            # back to eager without minutes of tracing.
            raise PointNet2ExportError('pointnet2 runs on eager PyTorch only (farthest point '
                                       'sampling is a loop that does not export to ONNX)')
        features = inputs.transpose(1, 2)                                   # (B, P, C)
        # Geometry on centred coordinates (float32 distances stay exact to ~1e-4 m^2); the
        # features keep the vehicle-frame coordinates, as the reference keeps its own.
        xyz = features[..., :3] - features[..., :3].mean(1, keepdim=True)
        levels = [(xyz, features)]
        for layer in self.sa:
            levels.append(layer(*levels[-1]))
        coarse_xyz, coarse = levels[-1]
        for level, layer in enumerate(self.fp):
            fine_xyz, fine = levels[-2 - level]
            coarse = layer(fine_xyz, coarse_xyz, fine if level < len(self.fp) - 1 else None,
                           coarse)
            coarse_xyz = fine_xyz
        return self.head(coarse.transpose(1, 2))

    # ----------------------------------------------------------------------- points

    def covered(self, points: Points) -> np.ndarray:
        """(N,) bool: inside the rig's grid ROI (in the rectangle and the azimuth) and finite
        (a NaN height has no nearest point)."""
        return (self._roi.cell_index(points.xyz) >= 0) & np.isfinite(points.xyz[:, 2])

    def project(self, points: Points, rng: np.random.Generator | None = None
                ) -> SampledPoints:
        """Points (N) -> inputs (C, P) float32, point_index (N,) int64 (nearest sampled
        position, -1 outside the ROI), source (P,) int64 (the fused point at each position,
        -1 when the ROI is empty)."""
        count = self.config.num_points
        inside = np.flatnonzero(self.covered(points))
        source = sample_positions(inside.size, count, rng)
        source = inside[source] if inside.size else np.full(count, -1, np.int64)
        inputs = np.zeros((self.config.in_channels, count), np.float32)
        point_index = np.full(len(points), -1, np.int64)
        if inside.size:
            sampled = points.xyz[source]
            inputs[:3] = sampled.T
            if self.config.in_channels == 4:
                scaled = points.intensity[source].astype(np.float32) / self.config.intensity_max
                inputs[3] = np.clip(np.nan_to_num(scaled, nan=0.0), 0.0, 1.0)
            # A sampled point is its own nearest (the first position holding it); the others
            # search the sampled points.
            position = np.full(len(points), -1, np.int64)
            unique_source, first = np.unique(source, return_index=True)
            position[unique_source] = first
            rest = inside[position[inside] < 0]
            point_index[unique_source] = first
            point_index[rest] = nearest_index(points.xyz[rest], sampled)
        return SampledPoints(inputs, point_index, {}, source)

    def position_targets(self, projected: SampledPoints, point_labels: np.ndarray
                         ) -> np.ndarray:
        """(N,) uint8 -> (P,) int64: each position the label of its own sampled point; a
        repeated point (fewer than P in the ROI) counts once, its repeats are 255."""
        source = projected.source
        target = np.full(source.shape[0], UNLABELLED, np.int64)
        _, first = np.unique(source, return_index=True)
        first = first[source[first] >= 0]
        target[first] = point_labels[source[first]]
        return target


# --------------------------------------------------------------------------- sampling (numpy)

def sample_positions(available: int, count: int, rng: np.random.Generator | None
                     ) -> np.ndarray:
    """Which of ``available`` points fill ``count`` positions: (count,) int64 in
    [0, available) (empty if none are available).

    ``count`` distinct points uniformly at random, in random order; when there are fewer, all of
    them in random order and then random repeats. Without ``rng`` a generator seeded with
    SAMPLING_SEED draws them (deterministic, and the same distribution as at training time:
    the ball query takes the first neighbours in index order, so the order must be random at
    inference too, not the scan order).
    """
    if available == 0:
        return np.zeros(0, np.int64)
    rng = np.random.default_rng(SAMPLING_SEED) if rng is None else rng
    if available >= count:
        return rng.choice(available, count, replace=False).astype(np.int64)
    return np.concatenate([rng.permutation(available),
                           rng.integers(0, available, count - available)]).astype(np.int64)


def nearest_index(query: np.ndarray, reference: np.ndarray,
                  cells: Sequence[float] = NN_CELLS_M) -> np.ndarray:
    """Exact 3-D nearest neighbour: (Q, 3), (P, 3) -> (Q,) int64 index into the reference
    (the lowest index among equally near ones; -1 for all when the reference is empty).

    Voxel-hash search, vectorised: the references are sorted by voxel; each query gathers the
    candidates of its 27 neighbouring voxels. A nearest candidate within the voxel size is the
    true nearest (anything nearer lies in those voxels); the other queries try the next, coarser
    voxel size, and what is left goes to brute force. No loop over points.
    """
    out = np.full(query.shape[0], -1, np.int64)
    if query.shape[0] == 0 or reference.shape[0] == 0:
        return out
    q = np.asarray(query, np.float64)
    r = np.asarray(reference, np.float64)
    todo = np.arange(q.shape[0])
    for cell in cells:
        if todo.size == 0:
            break
        index, d2 = _grid_nearest(q[todo], r, cell)
        done = d2 <= cell * cell
        out[todo[done]] = index[done]
        todo = todo[~done]
    if todo.size:
        out[todo] = _brute_nearest(q[todo], r)
    return out


_OFFSETS = np.array(list(itertools.product((-1, 0, 1), repeat=3)), np.int64)  # (27, 3)


def _grid_nearest(q: np.ndarray, r: np.ndarray, cell: float) -> tuple[np.ndarray, np.ndarray]:
    """Nearest reference among the 27 voxels around each query: (Q,) int64 index (-1 if no
    candidate) and (Q,) float64 squared distance (inf if none)."""
    low = np.minimum(q.min(0), r.min(0))
    q_cell = np.floor((q - low) / cell).astype(np.int64) + 1
    r_cell = np.floor((r - low) / cell).astype(np.int64) + 1
    dims = np.maximum(q_cell.max(0), r_cell.max(0)) + 2
    if float(np.prod(dims.astype(np.float64))) > 2.0 ** 62:  # far-flung points: no hash
        return np.full(q.shape[0], -1, np.int64), np.full(q.shape[0], np.inf)
    stride = np.array([dims[1] * dims[2], dims[2], 1], np.int64)
    r_key = r_cell @ stride
    order = np.argsort(r_key, kind='stable')
    keys, starts, counts = np.unique(r_key[order], return_index=True, return_counts=True)
    # The 27 neighbour voxels are looked up once per distinct query voxel.
    q_keys, q_voxel = np.unique(q_cell @ stride, return_inverse=True)
    wanted = q_keys[:, None] + (_OFFSETS @ stride)[None]                # (U, 27)
    slot = np.minimum(np.searchsorted(keys, wanted), keys.size - 1)
    hit = keys[slot] == wanted
    count = np.where(hit, counts[slot], 0)[q_voxel.reshape(-1)]         # (Q, 27)
    start = np.where(hit, starts[slot], 0)[q_voxel.reshape(-1)]
    best_index = np.full(q.shape[0], -1, np.int64)
    best_d2 = np.full(q.shape[0], np.inf)
    pairs = count.sum(1)
    # Blocks of queries of about NN_MAX_PAIRS candidate pairs each (plus one query's).
    block = (np.cumsum(pairs) - pairs) // NN_MAX_PAIRS
    edges = np.concatenate([[0], np.flatnonzero(np.diff(block)) + 1, [q.shape[0]]])
    for a, b in zip(edges[:-1], edges[1:]):  # blocks of queries, not points
        n = count[a:b].reshape(-1)
        total = int(n.sum())
        if total == 0:
            continue
        within = np.arange(total) - np.repeat(np.cumsum(n) - n, n)
        candidate = order[np.repeat(start[a:b].reshape(-1), n) + within]
        per_query = pairs[a:b]
        owner = np.repeat(np.arange(a, b), per_query)
        d2 = np.square(q[owner] - r[candidate]).sum(1)
        has = per_query > 0
        first = (np.cumsum(per_query) - per_query)[has]
        rows = np.arange(a, b)[has]
        best_d2[rows] = np.minimum.reduceat(d2, first)
        tied = np.where(d2 <= best_d2[owner], candidate, r.shape[0])
        best_index[rows] = np.minimum.reduceat(tied, first)
    return best_index, best_d2


def _brute_nearest(q: np.ndarray, r: np.ndarray, block: int = 256) -> np.ndarray:
    """Nearest reference by all distances, in blocks of queries: (Q,) int64."""
    out = np.empty(q.shape[0], np.int64)
    r_norm = np.square(r).sum(1)
    for a in range(0, q.shape[0], block):  # blocks of queries, not points
        d2 = r_norm[None] - 2.0 * (q[a:a + block] @ r.T)
        out[a:a + block] = d2.argmin(1)
    return out
