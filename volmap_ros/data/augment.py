"""Augmentation of labelled frames before encoding: the ground truth moves with the points."""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from volmap_ros.data.frames import LabelledFrame
from volmap_ros.fusion import Points


@dataclass(frozen=True)
class Augmentation:
    """Random changes to a frame's points before encoding; labels stay with their points.

    Attributes:
        rotate_deg: rotation about z drawn uniformly in +-rotate_deg.
        mirror_p: probability of mirroring y -> -y (the cocoon is left/right symmetric).
        intensity_scale: frame-wide intensity factor drawn in [1 - s, 1 + s].
        intensity_noise: std of the per-point multiplicative intensity noise.
        drop_sensor_p: probability of dropping sensors (1 to n - 1 of them, at least one kept;
            no effect on a single-sensor rig).
        intensity_log_scale: a further frame-wide factor exp(U(-a, a)) (0: none), for
            sensors whose intensity scale is unknown (real data after simulated training).
        scale: a frame-wide scale of the coordinates drawn in [1 - s, 1 + s] (0: none; about
            the sensor's foot point, so the ground stays where it is).
        point_dropout: each frame drops a share U(0, p) of its points at random (0: none).
        ring_dropout: each frame drops a share U(0, r) of each sensor's rings (0: none), as a
            sensor with fewer layers or a dead laser would.
    """

    rotate_deg: float = 10.0
    mirror_p: float = 0.5
    intensity_scale: float = 0.1
    intensity_noise: float = 0.05
    drop_sensor_p: float = 0.25
    intensity_log_scale: float = 0.0
    scale: float = 0.0
    point_dropout: float = 0.0
    ring_dropout: float = 0.0

    def __call__(self, frame: LabelledFrame, rng: np.random.Generator) -> LabelledFrame:
        points, labels = frame.points, frame.labels
        present = np.unique(points.sensor)
        if self.drop_sensor_p > 0 and present.size > 1 and rng.random() < self.drop_sensor_p:
            count = int(rng.integers(1, present.size))
            dropped = rng.choice(present, size=count, replace=False)
            keep = ~np.isin(points.sensor, dropped)
            points, labels = points.select(keep), labels[keep]
        if self.ring_dropout > 0 and len(points):
            share = rng.uniform(0, self.ring_dropout)
            dropped_ring = rng.random((256, int(points.layers.max()) + 1)) < share
            keep = ~dropped_ring[points.sensor, points.ring]
            points, labels = points.select(keep), labels[keep]
        if self.point_dropout > 0 and len(points):
            keep = rng.random(len(points)) >= rng.uniform(0, self.point_dropout)
            points, labels = points.select(keep), labels[keep]
        xyz = points.xyz.copy()
        if self.scale > 0:
            xyz *= np.float32(rng.uniform(1 - self.scale, 1 + self.scale))
        if self.rotate_deg > 0:
            angle = math.radians(rng.uniform(-self.rotate_deg, self.rotate_deg))
            cos, sin = math.cos(angle), math.sin(angle)
            x, y = xyz[:, 0].copy(), xyz[:, 1].copy()
            xyz[:, 0] = cos * x - sin * y
            xyz[:, 1] = sin * x + cos * y
        if rng.random() < self.mirror_p:
            xyz[:, 1] = -xyz[:, 1]
        intensity = points.intensity
        if self.intensity_scale > 0 or self.intensity_noise > 0 or self.intensity_log_scale > 0:
            scale = rng.uniform(1 - self.intensity_scale, 1 + self.intensity_scale)
            if self.intensity_log_scale > 0:
                scale *= math.exp(rng.uniform(-self.intensity_log_scale,
                                              self.intensity_log_scale))
            noise = rng.normal(1.0, self.intensity_noise, intensity.shape[0]) \
                if self.intensity_noise > 0 else 1.0
            intensity = np.maximum(intensity * (scale * noise), 0).astype(np.float32)
        augmented = Points(xyz, intensity, points.ring, points.sensor, points.layers)
        return LabelledFrame(augmented, labels, frame.name)


NO_AUGMENTATION = Augmentation(0.0, 0.0, 0.0, 0.0, 0.0)
