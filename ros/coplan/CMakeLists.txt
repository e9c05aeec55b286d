cmake_minimum_required(VERSION 3.8)
project(coplan NONE)
find_package(ament_cmake REQUIRED)
# The nodes are the `coplan` binary (cargo install --path crates/cli); this package carries the
# launch file and the parameters so `ros2 launch coplan coplan.launch.py` finds them.
install(DIRECTORY launch config DESTINATION share/${PROJECT_NAME})
ament_package()
