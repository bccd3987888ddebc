"""The scene knobs: what the seed does not draw (traffic density, clutter, terrain, the sensor
physics), and the KITTI-like scene.

The world they describe: :mod:`volmap_ros.sim.parts` (what can be hit),
:mod:`volmap_ros.sim.objects` (object shapes), :mod:`volmap_ros.sim.ground` (road and ground),
:mod:`volmap_ros.sim.world` (static clutter), :mod:`volmap_ros.sim.traffic` (moving agents); the
LiDARs: :mod:`volmap_ros.sim.lidar`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from volmap_ros.errors import VolmapError
from volmap_ros.sim.lidar import kitti_hdl64e, LidarModel


class SceneConfigError(VolmapError, ValueError):
    """A scene knob is out of its range; the message names it."""


@dataclass(frozen=True)
class SceneConfig:
    """Seed-independent knobs of the simulated drive (the seed draws everything else).

    Attributes:
        density: traffic density, 0 (empty road: no vehicles, parked cars, pedestrians or
            cyclists; clutter stays) to 1 (dense urban, about one vehicle per 14 m of lane).
        ego_speed: the ego's desired speed (m/s); 0 draws it from the seed (7 to 13 m/s).
        clutter: buildings, walls, fences, poles, trees and the rest of the static clutter.
        terrain: a non-flat ground (grade, undulation, camber, curbs); False is the plane z = 0.
        ego_body: the ego's own body occludes its sensors' rays (no points on it).
        segment_mix: weights of urban (façades), suburban (fences, hedges, houses) and rural
            (guard rails, vegetation) road segments.
        vehicles_per_km: moving vehicles per km of traffic lane at density 1.
        pedestrians_per_km: pedestrians per km of sidewalk at density 1.
        cyclists_per_km: cyclists per km of road side at density 1.
        parking_occupancy: share of parking slots taken at density 1.
        frame_period: seconds between frames (10 Hz).
        start_time_ns: stamp of frame 0.
        lidar: the sensor physics.
        street_clutter: near-road structure: trunks, poles, posts and bushes on the sidewalks
            near the curb, per 10 m of road side, and (if > 0) a hedge, low wall or fence
            right behind the curb in 60 % of segments (0: none, the default scene); drawn from
            their own random stream, so the rest of the scene is the same with or without.
        sidewalk_scale: sidewalk widths (2.5 to 5 m) times this, so façades, fences and
            gardens stand nearer the road (1: the default scene).
        ego_hood: () or a box (x_min, x_max, y_min, y_max, z_min, z_max) in base_link that
            occludes rays and gives no points, whatever ``ego_body`` says (KITTI's bonnet in
            front of its roof LiDAR: :data:`KITTI_HOOD`).
    """

    density: float = 0.5
    ego_speed: float = 0.0
    clutter: bool = True
    terrain: bool = True
    ego_body: bool = True
    segment_mix: tuple[float, float, float] = (0.55, 0.30, 0.15)
    vehicles_per_km: float = 70.0
    pedestrians_per_km: float = 120.0
    cyclists_per_km: float = 15.0
    parking_occupancy: float = 0.85
    frame_period: float = 0.1
    start_time_ns: int = 1_700_000_000 * 10**9
    lidar: LidarModel = field(default_factory=LidarModel)
    ego_hood: tuple[float, ...] = ()
    street_clutter: float = 0.0
    sidewalk_scale: float = 1.0

    def validate(self) -> None:
        """Raise SceneConfigError naming the first knob out of range."""
        if not 0.0 <= self.density <= 1.0:
            raise SceneConfigError(f'density: must be in [0, 1], got {self.density}')
        if not 0.0 <= self.ego_speed <= 40.0:
            raise SceneConfigError(f'ego_speed: must be in [0, 40] m/s, got {self.ego_speed}')
        if len(self.segment_mix) != 3 or min(self.segment_mix) < 0 or sum(self.segment_mix) <= 0:
            raise SceneConfigError(f'segment_mix: expected 3 non-negative weights, got '
                                   f'{self.segment_mix}')
        for name in ('vehicles_per_km', 'pedestrians_per_km', 'cyclists_per_km'):
            if getattr(self, name) < 0:
                raise SceneConfigError(f'{name}: must be >= 0, got {getattr(self, name)}')
        if not 0.0 <= self.parking_occupancy <= 1.0:
            raise SceneConfigError(f'parking_occupancy: must be in [0, 1], got '
                                   f'{self.parking_occupancy}')
        if self.frame_period <= 0:
            raise SceneConfigError(f'frame_period: must be > 0, got {self.frame_period}')
        if self.start_time_ns < 0:
            raise SceneConfigError(f'start_time_ns: must be >= 0, got {self.start_time_ns}')
        lidar = self.lidar
        if not 0.0 <= lidar.diffuse <= 1.0:
            raise SceneConfigError(f'lidar.diffuse: must be in [0, 1], got {lidar.diffuse}')
        if lidar.falloff_range <= 0 or lidar.spin_period <= 0:
            raise SceneConfigError('lidar.falloff_range and lidar.spin_period must be > 0')
        if min(lidar.detection_threshold, lidar.intensity_noise,
               lidar.intensity_offset_noise) < 0:
            raise SceneConfigError('lidar.detection_threshold and the intensity noises must be '
                                   '>= 0')
        for name in ('ground_gain', 'clutter_gain', 'object_gain', 'zero_below'):
            if getattr(lidar, name) < 0:
                raise SceneConfigError(f'lidar.{name}: must be >= 0, got {getattr(lidar, name)}')
        if lidar.layer_gains and min(lidar.layer_gains) < 0:
            raise SceneConfigError(f'lidar.layer_gains: must be >= 0, got {lidar.layer_gains}')
        angles, offsets = lidar.vertical_angles_deg, lidar.vertical_offsets_m
        if list(angles) != sorted(angles):
            raise SceneConfigError('lidar.vertical_angles_deg: must be ascending (ring 0 lowest)')
        if offsets and len(offsets) != len(angles):
            raise SceneConfigError(f'lidar.vertical_offsets_m: needs one value per entry of '
                                   f'lidar.vertical_angles_deg ({len(angles)}), got '
                                   f'{len(offsets)}')
        if not 0.0 <= self.street_clutter <= 10.0:
            raise SceneConfigError(f'street_clutter: must be in [0, 10] per 10 m, got '
                                   f'{self.street_clutter}')
        if not 0.1 <= self.sidewalk_scale <= 2.0:
            raise SceneConfigError(f'sidewalk_scale: must be in [0.1, 2], got '
                                   f'{self.sidewalk_scale}')
        hood = self.ego_hood
        if hood and (len(hood) != 6 or hood[0] >= hood[1] or hood[2] >= hood[3]
                     or hood[4] >= hood[5]):
            raise SceneConfigError(f'ego_hood: expected () or (x_min, x_max, y_min, y_max, '
                                   f'z_min, z_max) with each min < max, got {hood}')


KITTI_HOOD = (0.3, 2.05, -0.75, 0.75, 0.3, 0.92)
"""KITTI's bonnet seen from its LiDAR (base_link below the LiDAR): in the real scans the lasers
below -21.5 degrees return nothing within about +-20 degrees of straight ahead."""


def kitti_scene(**options) -> SceneConfig:
    """SceneConfig for a KITTI-like simulation: :func:`volmap_ros.sim.lidar.kitti_hdl64e`, no
    ego body but the bonnet (:data:`KITTI_HOOD`), trunks, poles, bushes, hedges and walls near
    the curb and half-width sidewalks (real KITTI streets have ~20 times the default scene's
    background structure within 10 m); ``options`` override any field."""
    values = {'ego_body': False, 'ego_hood': KITTI_HOOD, 'lidar': kitti_hdl64e(),
              'street_clutter': 1.5, 'sidewalk_scale': 0.5}
    values.update(options)
    return SceneConfig(**values)
