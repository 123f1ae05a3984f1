<?xml version="1.0"?>
<package format="3">
  <name>ur_msgs</name>
  <version>2.1.0</version>
  <description>The three ur_msgs interfaces the auscult runtime reads (the driver's I/O states), built from their
    definitions with the same type hashes as Universal Robots' ur_msgs, so the runtime reads the real driver's
    /io_and_status_controller/io_states.</description>
  <maintainer email="dev@auscult.example.org">auscult developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
