<launch>
  <!-- mavtrack_node on a Livox driver's stream (docs/ROS.md). The tracker configuration is the
       CLI's YAML: sensor model and mounting, target size, streams. -->
  <arg name="config" default="$(dirname)/../../config/tracker.yaml"/>
  <arg name="input_topic" default="/livox/lidar"/>
  <!-- auto | pointcloud2 (livox_ros_driver2 xfer_format 0) | custommsg (xfer_format 1) -->
  <arg name="input_type" default="auto"/>
  <!-- initial MAV position "x,y,z" in the world frame; auto: search for it; empty: wait for a
       PoseStamped on init_topic -->
  <arg name="init" default=""/>
  <arg name="init_topic" default="/mavtrack/init"/>
  <arg name="frame_id" default="world"/>
  <arg name="queue_size" default="10"/>

  <node pkg="mavtrack" type="mavtrack_node" name="mavtrack_node" output="screen" required="true">
    <param name="config" value="$(arg config)"/>
    <param name="input_topic" value="$(arg input_topic)"/>
    <param name="input_type" value="$(arg input_type)"/>
    <param name="init" value="$(arg init)" type="str"/>
    <param name="init_topic" value="$(arg init_topic)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="queue_size" value="$(arg queue_size)"/>
  </node>
</launch>
