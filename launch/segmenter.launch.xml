<?xml version="1.0"?>
<!--
  The VolMap segmenter node (/volmap_segmenter): the rig's LiDAR topics in, /volmap/labels out.

    ros2 launch volmap_ros segmenter.launch.xml
    ros2 launch volmap_ros segmenter.launch.xml rig:=kitti use_sim_time:=true
    ros2 launch volmap_ros segmenter.launch.xml rig:=/path/to/my_rig.yaml weights:=/path/to.pt
    ros2 launch volmap_ros segmenter.launch.xml s1_topic:=/my_car/lidar_fl/points
    ros2 launch volmap_ros segmenter.launch.xml rig:=kitti overrides:=/path/to/threads.yaml

  rig: a preset shipped in share/volmap_ros/config (cocoon, kitti) or a params file path; any
  other value stops the launch (exit status 1) with one line naming the presets.
-->
<launch>
  <arg name="rig" default="cocoon"
       description="preset (cocoon, kitti) or the path of a params file"/>
  <arg name="overrides" default=""
       description="a params file applied after the rig's (e.g. model.threads); empty: none"/>
  <arg name="use_sim_time" default="false"
       description="true: follow /clock (a replayed bag)"/>
  <arg name="weights" default=""
       description="checkpoint path; empty: the weights shipped for the rig's model.preset"/>
  <arg name="namespace" default="" description="ROS namespace of the node"/>
  <arg name="s1_topic" default="/lidar/s1/points" description="cocoon S1 input"/>
  <arg name="s2_topic" default="/lidar/s2/points" description="cocoon S2 input"/>
  <arg name="s3_topic" default="/lidar/s3/points" description="cocoon S3 input"/>
  <arg name="s4_topic" default="/lidar/s4/points" description="cocoon S4 input"/>
  <arg name="s5_topic" default="/lidar/s5/points" description="cocoon S5 input"/>
  <arg name="velodyne_topic" default="/velodyne_points" description="kitti HDL-64E input"/>
  <!-- shared memory sized for large clouds; the drivers of the rig need the profile too -->
  <arg name="dds_profile"
       default="$(find-pkg-share volmap_ros)/config/fastdds_large_clouds.xml"
       description="Fast DDS profile of what this file starts (README: Large clouds over DDS)"/>

  <set_env name="FASTDDS_DEFAULT_PROFILES_FILE" value="$(var dds_profile)"/>
  <set_env name="FASTRTPS_DEFAULT_PROFILES_FILE" value="$(var dds_profile)"/>

  <!-- the params files; a rig that is neither a preset nor a file stops the launch -->
  <let name="params_file"
       value="$(eval 'volmap_ros.ros.launch_args.rig_file(
                     \'$(var rig)\')' 'volmap_ros, volmap_ros.ros.launch_args')"/>
  <let name="overrides_file"
       value="$(eval 'volmap_ros.ros.launch_args.overrides_file(\'$(var overrides)\',
                     \'$(var params_file)\')' 'volmap_ros, volmap_ros.ros.launch_args')"/>

  <node pkg="volmap_ros" exec="segmenter" name="volmap_segmenter"
        namespace="$(var namespace)" output="screen">
    <param from="$(var params_file)"/>
    <!-- after the rig's file, so that it wins; without overrides, the rig's file again -->
    <param from="$(var overrides_file)"/>
    <param name="use_sim_time" value="$(var use_sim_time)"/>
    <!-- quoted, so that an empty path stays a string parameter -->
    <param name="model.weights" value="'$(var weights)'"/>
    <remap from="/lidar/s1/points" to="$(var s1_topic)"/>
    <remap from="/lidar/s2/points" to="$(var s2_topic)"/>
    <remap from="/lidar/s3/points" to="$(var s3_topic)"/>
    <remap from="/lidar/s4/points" to="$(var s4_topic)"/>
    <remap from="/lidar/s5/points" to="$(var s5_topic)"/>
    <remap from="/velodyne_points" to="$(var velodyne_topic)"/>
  </node>
</launch>
