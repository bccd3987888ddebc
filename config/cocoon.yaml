# VolMap cocoon preset: five SCALA-like 4-layer LiDARs around the vehicle (the paper's setting).
#
# This file is a ROS 2 parameters file: `ros2 run volmap_ros segmenter --ros-args --params-file
# config/cocoon.yaml`. Every leaf's dotted path is a parameter name (grid.cell_size,
# sensors.S1.topic, ...). The segmenter's defaults are this file, so loading it changes nothing.
#
# Vehicle frame base_link (REP 103: x forward, y left, z up) lies on the ground below the rear
# axle; the front bumper is at x = 3.7 m, the rear at x = -1.0 m. Poses are sensor -> base_link:
# translation [x, y, z] in metres, rotation [roll, pitch, yaw] in degrees. Each scanner sees
# 145 degrees around its own x axis, so the five overlap and cover 360 degrees:
#   S1 front-left corner, facing +45 deg     S5 front-right corner, facing -45 deg
#   S2 rear-left side,    facing +135 deg    S4 rear-right side,    facing -135 deg
#   S3 rear centre,       facing 180 deg
#
# Grid: x in [-30, 30] m, y in [-20, 20] m at 0.4 m gives a volume of shape [C, H, W] =
# [4, 150, 100] (H along x, W along y). The paper prints [160, 98, 4] for the same ROI; 160 x 0.4 m
# is 64 m and 98 x 0.4 m is 39.2 m, so its figure does not follow from its own 60 m x 40 m ROI at
# 0.4 m. We keep the stated ROI and cell size, which give 150 x 100.
/**:
  ros__parameters:
    vehicle_frame: base_link
    class_names: [background, car, van, truck, pedestrian, cyclist]
    grid:
      x_min: -30.0
      x_max: 30.0
      y_min: -20.0
      y_max: 20.0
      cell_size: 0.4
      channels: 4
      azimuth_fov_deg: 360.0
      intensity_max: 1.0
    model:
      preset: cocoon
      weights: ''           # empty: the weights shipped in the package for model.preset
      threads: 0            # 0: all cores
      backend: auto         # auto | eager | onnxruntime | openvino | openvino-bf16
      precision: auto       # auto | fp32 | bf16 | int8 (OpenVINO; auto: fastest within fp32's IoU)
      check_rig: true       # refuse weights trained on another grid
      ground_filter: 0.0    # m above the local ground below which labels become background
      point_head: false     # weights with a point head run it; true: require one
    sync:
      tolerance: 0.04       # clouds whose stamps lie within this of a group's first are one cycle
      timeout: 0.06         # run with what came this long after a group's first cloud
      max_age: 1.0          # drop clouds older than this behind the newest cycle
    output:
      topic: /volmap/labels
      colored_topic: /volmap/labels_rgb
      slow_cycle_ms: 50.0   # diagnostics WARN above this latency
      log_period: 5.0       # seconds between throttled status logs
    qos:
      profile: sensor_data  # sensor_data (best effort) | reliable
      depth: 5
    pipeline:
      kernels: auto         # point stages: numba if installed, else numpy (the same bytes)
    sensors:
      names: [S1, S2, S3, S4, S5]
      S1:
        topic: /lidar/s1/points
        frame_id: lidar_s1
        vertical_angles_deg: [-1.6, -0.8, 0.0, 0.8]
        translation: [3.6, 0.8, 0.5]
        rotation_rpy_deg: [0.0, 0.0, 45.0]
        horizontal_fov_deg: 145.0
        horizontal_resolution_deg: 0.25
        min_range: 0.3
        max_range: 80.0
        range_noise_std: 0.02
        dropout: 0.02
        stamp_offset: 0.0
      S2:
        topic: /lidar/s2/points
        frame_id: lidar_s2
        vertical_angles_deg: [-1.6, -0.8, 0.0, 0.8]
        translation: [-0.8, 0.9, 0.5]
        rotation_rpy_deg: [0.0, 0.0, 135.0]
        horizontal_fov_deg: 145.0
        horizontal_resolution_deg: 0.25
        min_range: 0.3
        max_range: 80.0
        range_noise_std: 0.02
        dropout: 0.02
        stamp_offset: 0.004
      S3:
        topic: /lidar/s3/points
        frame_id: lidar_s3
        vertical_angles_deg: [-1.6, -0.8, 0.0, 0.8]
        translation: [-1.0, 0.0, 0.55]
        rotation_rpy_deg: [0.0, 0.0, 180.0]
        horizontal_fov_deg: 145.0
        horizontal_resolution_deg: 0.25
        min_range: 0.3
        max_range: 80.0
        range_noise_std: 0.02
        dropout: 0.02
        stamp_offset: 0.008
      S4:
        topic: /lidar/s4/points
        frame_id: lidar_s4
        vertical_angles_deg: [-1.6, -0.8, 0.0, 0.8]
        translation: [-0.8, -0.9, 0.5]
        rotation_rpy_deg: [0.0, 0.0, -135.0]
        horizontal_fov_deg: 145.0
        horizontal_resolution_deg: 0.25
        min_range: 0.3
        max_range: 80.0
        range_noise_std: 0.02
        dropout: 0.02
        stamp_offset: 0.012
      S5:
        topic: /lidar/s5/points
        frame_id: lidar_s5
        vertical_angles_deg: [-1.6, -0.8, 0.0, 0.8]
        translation: [3.6, -0.8, 0.5]
        rotation_rpy_deg: [0.0, 0.0, -45.0]
        horizontal_fov_deg: 145.0
        horizontal_resolution_deg: 0.25
        min_range: 0.3
        max_range: 80.0
        range_noise_std: 0.02
        dropout: 0.02
        stamp_offset: 0.016
