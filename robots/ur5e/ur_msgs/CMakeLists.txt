cmake_minimum_required(VERSION 3.16)
project(ur_msgs C CXX)

# Built by pip (scikit-build-core) against the ROS 2 wheels of the build environment: their install prefix is the
# one holding ament_package, and the rosidl generators find their type supports through AMENT_PREFIX_PATH.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c "import ament_package, pathlib; print(pathlib.Path(ament_package.__file__).parents[4])"
  OUTPUT_VARIABLE ROS_WHEELS_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
list(PREPEND CMAKE_PREFIX_PATH "${ROS_WHEELS_PREFIX}")
set(ENV{AMENT_PREFIX_PATH} "${ROS_WHEELS_PREFIX}")
set(BUILD_TESTING OFF)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "msg/Digital.msg" "msg/Analog.msg" "msg/IOStates.msg")
ament_package()
