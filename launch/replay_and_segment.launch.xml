<?xml version="1.0"?>
<!--
  Play a rosbag2 bag (the package's replay executable, with /clock) into the segmenter under
  simulated time; optionally RViz with share/volmap_ros/rviz/volmap.rviz.

    (a bag from the simulator: see the README, Quick start)
    ros2 launch volmap_ros replay_and_segment.launch.xml bag:=$PWD/bags/drive7 rviz:=true
    ros2 launch volmap_ros replay_and_segment.launch.xml bag:=$PWD/bags/kitti_drive rig:=kitti

  The replay waits (30 s at most) until the segmenter subscribes to each input topic of the rig
  that the bag holds, and to /clock; if it does not, the replay says so, plays nothing and exits
  with status 1 (so it does at once for a bag that holds none of them: a bag of another rig).
-->
<launch>
  <arg name="bag" description="bag folder to play (with metadata.yaml); an absolute path"/>
  <arg name="rig" default="cocoon"
       description="preset (cocoon, kitti) or the path of a params file"/>
  <arg name="overrides" default=""
       description="a params file applied after the rig's; empty: none"/>
  <arg name="weights" default=""
       description="checkpoint path; empty: the weights shipped for the rig's model.preset"/>
  <arg name="rate" default="1.0" description="playback speed factor"/>
  <arg name="wait_topic" default=""
       description="one more topic to wait for (besides the rig's inputs and /clock)"/>
  <arg name="rviz" default="false" description="true: also start RViz with volmap.rviz"/>

  <include file="$(find-pkg-share volmap_ros)/launch/segmenter.launch.xml">
    <arg name="rig" value="$(var rig)"/>
    <arg name="overrides" value="$(var overrides)"/>
    <arg name="weights" value="$(var weights)"/>
    <arg name="use_sim_time" value="true"/>
  </include>

  <let name="rig_topics"
       value="$(eval 'volmap_ros.ros.launch_args.input_topics(
                     \'$(var rig)\')' 'volmap_ros, volmap_ros.ros.launch_args')"/>

  <node pkg="volmap_ros" exec="replay" name="volmap_replay" output="screen"
        args="$(var bag) --rate $(var rate) --wait-for-subscribers 30
              --wait-topics $(var rig_topics) $(var wait_topic) /clock --linger 1.0"/>

  <node pkg="rviz2" exec="rviz2" name="rviz2" if="$(var rviz)"
        args="-d $(find-pkg-share volmap_ros)/rviz/volmap.rviz">
    <param name="use_sim_time" value="true"/>
  </node>
</launch>
