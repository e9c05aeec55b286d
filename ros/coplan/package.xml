<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>coplan</name>
  <version>0.1.0</version>
  <description>
    Launch files and parameters for coplan's ROS 2 nodes (human-robot joint planning: the
    planner and the simulated world). The nodes are the `coplan` binary, built with cargo from
    the coplan repository; this package only installs the launch file and the parameters.
  </description>
  <maintainer email="coplan@example.org">coplan developers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <exec_depend>launch</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
