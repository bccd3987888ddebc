# VolMap KITTI preset: one Velodyne HDL-64E, the front 90 degree view (the paper's KITTI setting).
#
# A ROS 2 parameters file like cocoon.yaml (see there for the vocabulary). base_link lies on the
# ground below the LiDAR, which KITTI mounts 1.73 m up; KITTI .bin scans are in the LiDAR frame
# (velodyne) and are moved to base_link by the extrinsic below.
#
# Grid: x in [0, 64] m, y in [-22.4, 22.4] m at 0.4 m with 10 channels gives [C, H, W] =
# [10, 160, 112], the paper's [160, 112, 10]; only points within +-45 degrees of azimuth count.
# The 64 rings are binned in proportion into the 10 channels (channel = ring * 10 // 64).
# The vertical angles are the HDL-64E's two blocks of 32 lasers (+2.0 to -8.33 degrees and
# -8.83 to -24.8 degrees), evenly spaced within each block.
/**:
  ros__parameters:
    vehicle_frame: base_link
    class_names: [background, car, van, truck, pedestrian, cyclist]
    grid:
      x_min: 0.0
      x_max: 64.0
      y_min: -22.4
      y_max: 22.4
      cell_size: 0.4
      channels: 10
      azimuth_fov_deg: 90.0
      intensity_max: 1.0
    model:
      preset: kitti
      weights: ''
      threads: 0
      backend: auto
      precision: auto
      check_rig: true
      ground_filter: 0.25   # m: labelled points this near the local ground become background
      point_head: false     # weights with a point head run it; true: require one
    sync:
      tolerance: 0.04
      timeout: 0.06
      max_age: 1.0
    output:
      topic: /volmap/labels
      colored_topic: /volmap/labels_rgb
      slow_cycle_ms: 50.0
      log_period: 5.0
    qos:
      profile: sensor_data
      depth: 5
    pipeline:
      kernels: auto   # point stages: numba if installed, else numpy (the same bytes)
    sensors:
      names: [velodyne]
      velodyne:
        topic: /velodyne_points
        frame_id: velodyne
        vertical_angles_deg: [
          -24.800, -24.285, -23.770, -23.255, -22.739, -22.224, -21.709, -21.194,
          -20.679, -20.164, -19.648, -19.133, -18.618, -18.103, -17.588, -17.073,
          -16.557, -16.042, -15.527, -15.012, -14.497, -13.982, -13.466, -12.951,
          -12.436, -11.921, -11.406, -10.891, -10.375, -9.860, -9.345, -8.830, -8.330,
          -7.997, -7.664, -7.330, -6.997, -6.664, -6.331, -5.997, -5.664, -5.331,
          -4.998, -4.665, -4.331, -3.998, -3.665, -3.332, -2.998, -2.665, -2.332,
          -1.999, -1.665, -1.332, -0.999, -0.666, -0.333, 0.001, 0.334, 0.667, 1.000,
          1.334, 1.667, 2.000]
        translation: [0.0, 0.0, 1.73]
        rotation_rpy_deg: [0.0, 0.0, 0.0]
        horizontal_fov_deg: 360.0
        horizontal_resolution_deg: 0.1728
        min_range: 0.9
        max_range: 120.0
        range_noise_std: 0.02
        dropout: 0.05
        stamp_offset: 0.0
