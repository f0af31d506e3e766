cmake_minimum_required(VERSION 3.16)
project(splam_mm CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
# Every binary records only the shared libraries it uses (with the static core below, a tool loads
# what its part of the core needs, not all of OpenCV/PCL/ROS).
add_link_options(-Wl,--as-needed)

set(SPLAM_ROS_DEPS
  roscpp nodelet pluginlib std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs
  visualization_msgs move_base_msgs actionlib actionlib_msgs tf2 tf2_ros tf2_eigen
  tf2_geometry_msgs tf2_sensor_msgs message_filters laser_geometry cv_bridge image_transport
  pcl_conversions rosbag)

find_package(catkin REQUIRED COMPONENTS ${SPLAM_ROS_DEPS} message_generation)
find_package(Eigen3 REQUIRED)
set(SPLAM_OPENCV_COMPONENTS core imgproc imgcodecs features2d calib3d flann)
find_package(OpenCV REQUIRED COMPONENTS ${SPLAM_OPENCV_COMPONENTS})
# SIFT: cv::SIFT from OpenCV 4.4 on; below (Ubuntu 20.04 / Noetic: 4.2) cv::xfeatures2d::SIFT when
# opencv_contrib is found, otherwise ORB becomes the default detector (features.h, SPLAM_HAVE_SIFT).
# SPLAM_SIFT=main|xfeatures2d|none forces one (to test the fallbacks on a newer OpenCV).
set(SPLAM_SIFT "auto" CACHE STRING "SIFT implementation: auto, main, xfeatures2d or none")
set(SPLAM_SIFT_SOURCE "${SPLAM_SIFT}")
if(SPLAM_SIFT_SOURCE STREQUAL "auto")
  if(OpenCV_VERSION VERSION_GREATER_EQUAL 4.4)
    set(SPLAM_SIFT_SOURCE main)
  else()
    find_package(OpenCV QUIET COMPONENTS xfeatures2d)
    if(OpenCV_xfeatures2d_FOUND)
      set(SPLAM_SIFT_SOURCE xfeatures2d)
    else()
      set(SPLAM_SIFT_SOURCE none)
    endif()
  endif()
endif()
if(SPLAM_SIFT_SOURCE STREQUAL "main")
  message(STATUS "splam_mm: OpenCV ${OpenCV_VERSION}: SIFT from cv::SIFT (default detector SIFT)")
elseif(SPLAM_SIFT_SOURCE STREQUAL "xfeatures2d")
  list(APPEND SPLAM_OPENCV_COMPONENTS xfeatures2d)
  message(STATUS "splam_mm: OpenCV ${OpenCV_VERSION} < 4.4: SIFT from opencv_contrib's xfeatures2d "
    "(default detector SIFT; ORB with a warning if that build lacks the nonfree SIFT)")
elseif(SPLAM_SIFT_SOURCE STREQUAL "none")
  message(WARNING "splam_mm: OpenCV ${OpenCV_VERSION} has no SIFT (needs >= 4.4 or opencv_contrib's "
    "xfeatures2d): ORB is the default detector and features/detector SIFT falls back to ORB")
else()
  message(FATAL_ERROR "SPLAM_SIFT must be auto, main, xfeatures2d or none, not '${SPLAM_SIFT}'")
endif()
find_package(OpenCV REQUIRED COMPONENTS ${SPLAM_OPENCV_COMPONENTS})  # OpenCV_LIBS of the final list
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

# Where tests and benchmarks find ../shared/data (read in place, never copied). The checkout is the
# real folder of package.xml: the workspace's src/splam_mm holds links to the checkout's entries.
get_filename_component(SPLAM_REAL_PACKAGE_XML "${PROJECT_SOURCE_DIR}/package.xml" REALPATH)
get_filename_component(SPLAM_REAL_SOURCE_DIR "${SPLAM_REAL_PACKAGE_XML}" DIRECTORY)
set(SPLAM_DATA_DIR "${SPLAM_REAL_SOURCE_DIR}/../shared/data" CACHE PATH "shared evaluation data")
# ... and launch files and rostests: $(env SPLAM_DATA_DIR), set by the workspace's setup.bash.
catkin_add_env_hooks(50.splam_mm SHELLS sh DIRECTORY ${PROJECT_SOURCE_DIR}/env-hooks)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES splam_mm_core
  CATKIN_DEPENDS ${SPLAM_ROS_DEPS} message_runtime
  DEPENDS EIGEN3)


# ---- the ROS-free core: one library (DESIGN.md §3), static and position independent: each program
# and the nodelet library take the parts they use ----
file(GLOB_RECURSE SPLAM_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
add_library(splam_mm_core STATIC ${SPLAM_CORE_SOURCES})
target_include_directories(splam_mm_core PUBLIC include ${EIGEN3_INCLUDE_DIR}
  PRIVATE src/core ${FLANN_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_include_directories(splam_mm_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(splam_mm_core PRIVATE ${PCL_DEFINITIONS})
# SPLAM_HAVE_SIFT defaults to 1 in features.h: the users of the core see it only when it is 0.
if(SPLAM_SIFT_SOURCE STREQUAL "none")
  target_compile_definitions(splam_mm_core PUBLIC SPLAM_HAVE_SIFT=0)
else()
  target_compile_definitions(splam_mm_core PRIVATE SPLAM_HAVE_SIFT=1)
endif()
if(SPLAM_SIFT_SOURCE STREQUAL "xfeatures2d")
  target_compile_definitions(splam_mm_core PRIVATE SPLAM_SIFT_XFEATURES2D)
endif()
target_link_libraries(splam_mm_core PRIVATE ${OpenCV_LIBS} ${SPLAM_PCL_LIBRARIES} SQLite::SQLite3
  ${FLANN_LIBRARIES} ${OCTOMAP_LIBRARIES} ZLIB::ZLIB Boost::system Boost::filesystem pthread)
target_link_libraries(splam_mm_core PRIVATE yaml-cpp)  # simulator world loader
# SuiteSparse's CHOLMOD (libsuitesparse-dev): the exact optimizer's supernodal factorization
# (src/core/optimization/exact_backend.cpp); without it, Eigen's simplicial LDL^T.
find_path(SPLAM_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(SPLAM_CHOLMOD_LIBRARY cholmod)
if(SPLAM_CHOLMOD_INCLUDE_DIR AND SPLAM_CHOLMOD_LIBRARY)
  target_include_directories(splam_mm_core SYSTEM PRIVATE ${SPLAM_CHOLMOD_INCLUDE_DIR})
  target_compile_definitions(splam_mm_core PRIVATE SPLAM_HAVE_CHOLMOD=1)
  target_link_libraries(splam_mm_core PRIVATE ${SPLAM_CHOLMOD_LIBRARY})
else()
  message(WARNING "CHOLMOD (libsuitesparse-dev) not found: the exact optimizer uses Eigen's SimplicialLDLT")
endif()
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
# Only the tools that include ROS headers (rosbag, messages, the bridge) link ROS.
file(GLOB SPLAM_TOOL_SOURCES CONFIGURE_DEPENDS src/tools/*.cpp)
set(SPLAM_PROGRAMS)  # every program of src/nodes and src/tools (installed; scripts/check_programs)
foreach(src ${SPLAM_NODE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  list(APPEND SPLAM_PROGRAMS ${name})
endforeach()
foreach(src ${SPLAM_TOOL_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  list(APPEND SPLAM_PROGRAMS ${name})
  add_executable(${name} ${src})
  target_include_directories(${name} SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE SPLAM_DATA_DIR="${SPLAM_DATA_DIR}"
    SPLAM_SOURCE_DIR="${SPLAM_REAL_SOURCE_DIR}")
  target_link_libraries(${name} splam_mm_core ${OpenCV_LIBS})
  file(STRINGS ${src} ros_includes REGEX "^#include [<\"](ros/|rosbag/|splam_mm/bridge/|[a-z_0-9]+_msgs/)")
  if(ros_includes)
    target_include_directories(${name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
    target_link_libraries(${name} ${catkin_LIBRARIES})
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
  endif()
endforeach()
if(TARGET splam_mm_ros)  # --bag: rosbag through the bridge's conversions
  target_link_libraries(splam_sim_record splam_mm_ros)
endif()

# ---- tests: one gtest binary per folder of test/unit (a core module) and test/bridge, built into
# the build tree (test_bin/), not the package's devel lib folder that rosrun lists ----
if(CATKIN_ENABLE_TESTING)
  set(SPLAM_PACKAGE_RUNTIME_DIR ${CMAKE_RUNTIME_OUTPUT_DIRECTORY})
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/test_bin)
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
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${SPLAM_PACKAGE_RUNTIME_DIR})
  find_package(rostest REQUIRED)
  file(GLOB SPLAM_ROSTESTS CONFIGURE_DEPENDS test/integration/*.test)
  foreach(t ${SPLAM_ROSTESTS})
    add_rostest(${t})
  endforeach()
  # docs/ros_api.md against the code, one rostest: names both ways (ros_api_doc_test.py) and the
  # Config struct defaults (this gtest, which needs a master for its node handle)
  if(TARGET splam_mm_ros)
    add_rostest_gtest(test_ros_api_defaults test/docs/ros_api.test test/docs/test_ros_api_defaults.cpp)
    target_link_libraries(test_ros_api_defaults splam_mm_ros ${catkin_LIBRARIES})
    target_compile_definitions(test_ros_api_defaults PRIVATE SPLAM_SOURCE_DIR="${SPLAM_REAL_SOURCE_DIR}")
  endif()
endif()

# ---- install (catkin_make install; the install space runs rosrun/roslaunch like the devel space) ----
# Folders from the checkout itself: in the workspace they are links, which install would copy as links.
install(DIRECTORY ${SPLAM_REAL_SOURCE_DIR}/include/ DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION})
install(TARGETS splam_mm_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
if(TARGET splam_mm_ros)  # every nodelet (nodelets.xml: lib/libsplam_mm_ros)
  install(TARGETS splam_mm_ros
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
endif()
install(TARGETS ${SPLAM_PROGRAMS} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
# The Python scripts a user runs with rosrun (scripts/splam_workspace.py beside them); setup, test
# and demo work on the checkout and are not installed.
catkin_install_python(PROGRAMS scripts/teleop scripts/patrol_eval scripts/splam_job scripts/report
  scripts/sim_topview scripts/sim_lcd_sequence scripts/make_office_world scripts/rpe_seed_split
  scripts/make_scan_bag
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/splam_workspace.py scripts/sim_covisibility.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# launch files, config/*.yaml, config/worlds, config/splam.rviz
install(DIRECTORY ${SPLAM_REAL_SOURCE_DIR}/launch ${SPLAM_REAL_SOURCE_DIR}/config
  DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
