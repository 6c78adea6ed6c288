<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>quad_eval</name>
  <version>0.1.0</version>
  <description>Evaluation: objective and metrics, batched rollouts, bag recorder, benchmark orchestrator, bag analysis (tables, plots) and the paper experiments.</description>
  <maintainer email="founders@quad-bench.dev">quad-bench founders</maintainer>
  <license>BSD-3-Clause</license>

  <exec_depend>quad_sim</exec_depend>
  <exec_depend>quad_gc</exec_depend>
  <exec_depend>quad_rl</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-torch</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <!-- Also needs rosbags (rosbag2 read/write) and imageio-ffmpeg (the ffmpeg binary of the MP4
       flight animations; GIF through Pillow without it) from pip: they have no rosdep key.
       See docs/setup.md and requirements.lock. -->

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
