cmake_minimum_required(VERSION 3.16)
project(splam_mm CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

set(SPLAM_ROS_DEPS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs move_base_msgs actionlib actionlib_msgs tf2 tf2_ros tf2_eigen
  tf2_geometry_msgs tf2_sensor_msgs message_filters laser_geometry cv_bridge image_transport
  pcl_conversions rosbag)

find_package(catkin REQUIRED COMPONENTS ${SPLAM_ROS_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann)
find_package(PCL REQUIRED COMPONENTS common kdtree search registration features filters)
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)  # CARMEN .log.gz reader (src/core/laser/carmen_log.cpp)
find_package(octomap REQUIRED)
find_package(Boost REQUIRED COMPONENTS system filesystem)
# FLANN's pkg-config file asks for HDF5/MPI, which its C++ API does not need: link it directly.
find_path(FLANN_INCLUDE_DIRS flann/flann.hpp REQUIRED)
find_library(FLANN_CPP_LIBRARY flann_cpp REQUIRED)
find_library(LZ4_LIBRARY lz4 REQUIRED)
set(FLANN_LIBRARIES ${FLANN_CPP_LIBRARY} ${LZ4_LIBRARY})
# PCL's exported targets drag in VTK and FLANN's HDF5 too; link the few PCL libraries we use by file.
set(SPLAM_PCL_LIBRARIES)
foreach(lib pcl_common pcl_kdtree pcl_search pcl_registration pcl_features pcl_filters)
  find_library(${lib}_FILE ${lib} REQUIRED)
  list(APPEND SPLAM_PCL_LIBRARIES ${${lib}_FILE})
endforeach()

# ---- simulator world files (src/core/sim): YAML parsing with yaml-cpp (Debian libyaml-cpp-dev) ----
find_package(yaml-cpp REQUIRED)

# ---- messages and services (the ROS interface, DESIGN.md §4) ----
file(GLOB SPLAM_MSGS RELATIVE ${PROJECT_SOURCE_DIR}/msg CONFIGURE_DEPENDS msg/*.msg)
file(GLOB SPLAM_SRVS RELATIVE ${PROJECT_SOURCE_DIR}/srv CONFIGURE_DEPENDS srv/*.srv)
if(SPLAM_MSGS)
  add_message_files(FILES ${SPLAM_MSGS})
endif()
if(SPLAM_SRVS)
  add_service_files(FILES ${SPLAM_SRVS})
endif()
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs sensor_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES splam_mm_core
  CATKIN_DEPENDS ${SPLAM_ROS_DEPS} message_runtime
  DEPENDS EIGEN3)

# Where tests and benchmarks find ../shared/data (read in place, never copied).
get_filename_component(SPLAM_REAL_SOURCE_DIR "${PROJECT_SOURCE_DIR}" REALPATH)
set(SPLAM_DATA_DIR "${SPLAM_REAL_SOURCE_DIR}/../shared/data" CACHE PATH "shared evaluation data")

# ---- the ROS-free core: one library (DESIGN.md §3) ----
file(GLOB_RECURSE SPLAM_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(splam_mm_core ${SPLAM_CORE_SOURCES})
target_include_directories(splam_mm_core PUBLIC include ${EIGEN3_INCLUDE_DIR}
  PRIVATE src/core ${FLANN_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(splam_mm_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(splam_mm_core PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(splam_mm_core PRIVATE ${OpenCV_LIBS} ${SPLAM_PCL_LIBRARIES} SQLite::SQLite3
  ${FLANN_LIBRARIES} ${OCTOMAP_LIBRARIES} ZLIB::ZLIB Boost::system Boost::filesystem pthread)
target_link_libraries(splam_mm_core PRIVATE yaml-cpp)  # simulator world loader
set_target_properties(splam_mm_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# ---- ROS adapters: bridge conversions and nodelets (one plugin library) ----
file(GLOB_RECURSE SPLAM_ROS_SOURCES CONFIGURE_DEPENDS src/bridge/*.cpp src/nodelets/*.cpp)
if(SPLAM_ROS_SOURCES)
  add_library(splam_mm_ros ${SPLAM_ROS_SOURCES})
  target_include_directories(splam_mm_ros PUBLIC include ${catkin_INCLUDE_DIRS})
  target_link_libraries(splam_mm_ros splam_mm_core ${catkin_LIBRARIES})
  add_dependencies(splam_mm_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
endif()

# ---- node-mode mains, command-line tools and benchmarks: one executable per file ----
file(GLOB SPLAM_NODE_SOURCES CONFIGURE_DEPENDS src/nodes/*.cpp)
foreach(src ${SPLAM_NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} splam_mm_ros ${catkin_LIBRARIES})
endforeach()
file(GLOB SPLAM_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
foreach(src ${SPLAM_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE SPLAM_DATA_DIR="${SPLAM_DATA_DIR}"
    SPLAM_SOURCE_DIR="${SPLAM_REAL_SOURCE_DIR}")
  target_link_libraries(${name} splam_mm_core ${OpenCV_LIBS} ${catkin_LIBRARIES})
  add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
endforeach()
if(TARGET splam_mm_ros)  # --bag: rosbag through the bridge's conversions
  target_link_libraries(splam_sim_record splam_mm_ros)
endif()

# ---- tests: one gtest binary per folder of test/unit (a core module) and test/bridge ----
if(CATKIN_ENABLE_TESTING)
  file(GLOB SPLAM_UNIT_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS test/unit/*)
  foreach(dir ${SPLAM_UNIT_DIRS})
    file(GLOB test_sources CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(test_sources AND IS_DIRECTORY ${dir})
      get_filename_component(module ${dir} NAME)
      catkin_add_gtest(test_${module} ${test_sources})
      target_include_directories(test_${module} PRIVATE src/core test/unit)
      target_include_directories(test_${module} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
      target_compile_definitions(test_${module} PRIVATE SPLAM_DATA_DIR="${SPLAM_DATA_DIR}")
      target_link_libraries(test_${module} splam_mm_core gtest_main ${OpenCV_LIBS} SQLite::SQLite3 pthread)
    endif()
  endforeach()
  file(GLOB SPLAM_BRIDGE_TESTS CONFIGURE_DEPENDS test/bridge/*.cpp)
  if(SPLAM_BRIDGE_TESTS AND TARGET splam_mm_ros)
    catkin_add_gtest(test_bridge ${SPLAM_BRIDGE_TESTS})
    target_link_libraries(test_bridge splam_mm_ros gtest_main ${catkin_LIBRARIES} yaml-cpp)  # test_config_yaml
    target_compile_definitions(test_bridge PRIVATE SPLAM_SOURCE_DIR="${SPLAM_REAL_SOURCE_DIR}")  # config/*.yaml
  endif()
  find_package(rostest REQUIRED)
  file(GLOB SPLAM_ROSTESTS CONFIGURE_DEPENDS test/integration/*.test)
  foreach(t ${SPLAM_ROSTESTS})
    add_rostest(${t})
  endforeach()
endif()

# ---- install ----
install(DIRECTORY include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(TARGETS splam_mm_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
