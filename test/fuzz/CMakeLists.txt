# libFuzzer targets of the input readers of the ROS-free core (issue 17). Not part of the catkin
# build: scripts/fuzz configures this project with clang++ into .ws_fuzz/build and builds it there.
# Each target links only the core sources its reader needs, all compiled with the fuzzer and
# sanitizer instrumentation.
cmake_minimum_required(VERSION 3.16)
project(splam_mm_fuzz CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "test/fuzz needs clang++ (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(ROOT "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EIGEN REQUIRED eigen3)
pkg_check_modules(YAMLCPP REQUIRED yaml-cpp)
pkg_check_modules(SQLITE REQUIRED sqlite3)
pkg_check_modules(ZLIB REQUIRED zlib)

# Every UBSan report aborts (a finding with an artifact), not just a message.
set(SAN_FLAGS -fno-omit-frame-pointer -fno-sanitize-recover=all)
set(FUZZ_FLAGS -O1 -g ${SAN_FLAGS} -fsanitize=fuzzer,address,undefined)
set(CORE "${ROOT}/src/core")

# Sources shared by every target, compiled once with the instrumentation (fuzzer-no-link: the
# coverage hooks without libFuzzer's main).
add_library(fuzz_base STATIC
  ${CORE}/common/status.cpp ${CORE}/common/input_file.cpp ${CORE}/geometry/pose2d.cpp)
target_compile_options(fuzz_base PUBLIC -O1 -g ${SAN_FLAGS}
  -fsanitize=fuzzer-no-link,address,undefined)
target_include_directories(fuzz_base PUBLIC ${ROOT}/include ${CORE} ${EIGEN_INCLUDE_DIRS})

# fuzz_target(NAME SOURCES... [LIBS libs...]): test/fuzz/fuzz_NAME.cpp plus the core SOURCES.
function(fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cpp ${F_SOURCES})
  target_compile_options(fuzz_${name} PRIVATE ${FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_${name} PRIVATE fuzz_base ${F_LIBS})
endfunction()

fuzz_target(carmen_log SOURCES ${CORE}/laser/carmen_log.cpp LIBS ${ZLIB_LIBRARIES})
fuzz_target(mines_log SOURCES ${CORE}/laser/mines_log.cpp)
fuzz_target(pose_graph SOURCES ${CORE}/optimization/pose_graph_io.cpp
  ${CORE}/optimization/pose_graph.cpp ${CORE}/memory/link.cpp)
fuzz_target(world SOURCES ${CORE}/sim/world_loader.cpp ${CORE}/sim/yaml_reader.cpp
  ${CORE}/sim/world_validate.cpp ${CORE}/sim/world.cpp LIBS ${YAMLCPP_LIBRARIES})

# The database open path: the store's sources (SQLite itself is the system library, not
# instrumented) and a seed writer (not a fuzzer) that scripts/fuzz runs to make the seed database.
find_package(Threads REQUIRED)
pkg_check_modules(LZ4 REQUIRED liblz4)
set(STORE_SOURCES ${CORE}/memory/sqlite_store.cpp ${CORE}/memory/sqlite_store_reads.cpp
  ${CORE}/memory/sqlite_schema.cpp ${CORE}/memory/sqlite_util.cpp ${CORE}/memory/sqlite_checkpointer.cpp
  ${CORE}/memory/blob_codec.cpp ${CORE}/memory/long_term_store.cpp ${CORE}/memory/link.cpp
  ${CORE}/memory/graph.cpp ${CORE}/geometry/rigid3.cpp)
add_library(fuzz_store STATIC ${STORE_SOURCES})
target_link_libraries(fuzz_store PUBLIC fuzz_base ${SQLITE_LIBRARIES} ${LZ4_LIBRARIES} ${ZLIB_LIBRARIES}
  Threads::Threads)
fuzz_target(sqlite_store LIBS fuzz_store)
add_executable(fuzz_sqlite_seed fuzz_sqlite_seed.cpp)
target_include_directories(fuzz_sqlite_seed PRIVATE ${ROOT}/test/unit)
target_link_options(fuzz_sqlite_seed PRIVATE -fsanitize=address,undefined)
target_link_libraries(fuzz_sqlite_seed PRIVATE fuzz_store)

# The ROS input path of the Slam nodelet: ROS-deserialized LaserScan / Image / CameraInfo, the
# bridge's conversions and engine iterations. Instrumented: the bridge conversions and the core
# sources an iteration runs (laser, vision, memory, optimization, engine); OpenCV, FLANN and the
# ROS serialization libraries are the system ones (not instrumented).
pkg_check_modules(ROSSER REQUIRED roscpp_serialization rostime cpp_common)
find_path(FLANN_INCLUDE_DIR flann/flann.hpp REQUIRED)
find_library(FLANN_CPP_LIBRARY flann_cpp REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann)
set(ENGINE_SOURCES ${ROOT}/src/bridge/msg_conversions.cpp ${CORE}/common/heap.cpp
  ${CORE}/engine/engine.cpp ${CORE}/engine/engine_graph.cpp ${CORE}/engine/engine_vision.cpp
  ${CORE}/geometry/rigid3.cpp ${CORE}/geometry/trajectory.cpp
  ${CORE}/laser/correlative_matcher.cpp ${CORE}/laser/icp2d.cpp ${CORE}/laser/occupancy_grid.cpp
  ${CORE}/laser/point_index.cpp ${CORE}/laser/proximity_detection.cpp ${CORE}/laser/scan_filter.cpp
  ${CORE}/memory/graph.cpp ${CORE}/memory/link.cpp ${CORE}/memory/long_term_store.cpp
  ${CORE}/memory/memory.cpp ${CORE}/memory/memory_config.cpp ${CORE}/memory/memory_graph.cpp
  ${CORE}/memory/memory_iteration.cpp ${CORE}/memory/policies.cpp
  ${CORE}/optimization/exact_backend.cpp ${CORE}/optimization/global_guess.cpp ${CORE}/optimization/global_map.cpp
  ${CORE}/optimization/graph_optimizer.cpp ${CORE}/optimization/pose_graph.cpp
  ${CORE}/optimization/toro_backend.cpp
  ${CORE}/vision/bayes_filter.cpp ${CORE}/vision/features.cpp ${CORE}/vision/image.cpp
  ${CORE}/vision/likelihood.cpp ${CORE}/vision/loop_closure.cpp ${CORE}/vision/registration.cpp
  ${CORE}/vision/registration_pnp.cpp ${CORE}/vision/vocabulary.cpp
  ${CORE}/vision/vocabulary_index.cpp ${CORE}/vision/word_index.cpp)
add_library(fuzz_engine STATIC ${ENGINE_SOURCES})
# FLANN's and Eigen's templates without the coverage hooks (coverage_ignorelist.txt says why).
set(IGNORELIST ${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignorelist.txt)
# ccache hashes the list's path, not its contents: a copy named after its digest makes a changed
# list a changed command line (a -D would not do: ccache leaves those out of its hash).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${IGNORELIST})
file(MD5 ${IGNORELIST} IGNORELIST_MD5)
set(IGNORELIST_COPY ${CMAKE_CURRENT_BINARY_DIR}/coverage_ignorelist_${IGNORELIST_MD5}.txt)
configure_file(${IGNORELIST} ${IGNORELIST_COPY} COPYONLY)
set(IGNORE_SYSTEM_COVERAGE -fsanitize-coverage-ignorelist=${IGNORELIST_COPY})
set_source_files_properties(${ENGINE_SOURCES} fuzz_ros_frame.cpp PROPERTIES OBJECT_DEPENDS ${IGNORELIST})
target_compile_options(fuzz_engine PRIVATE -O1 -g ${SAN_FLAGS} -fsanitize=fuzzer-no-link,address,undefined
  ${IGNORE_SYSTEM_COVERAGE})
target_include_directories(fuzz_engine SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${ROSSER_INCLUDE_DIRS})
target_include_directories(fuzz_engine PRIVATE ${FLANN_INCLUDE_DIR})
target_link_libraries(fuzz_engine PUBLIC fuzz_base ${OpenCV_LIBS} ${FLANN_CPP_LIBRARY} ${LZ4_LIBRARIES}
  ${ROSSER_LIBRARIES} Threads::Threads)
fuzz_target(ros_frame LIBS fuzz_engine)
target_compile_options(fuzz_ros_frame PRIVATE ${IGNORE_SYSTEM_COVERAGE})
# Its seed writer (not a fuzzer, not instrumented): the shared rosbag's scans (read by a few
# lines of its own: rosbag's headers need ament's CMake on Debian) and RGB-D frames.
add_executable(fuzz_ros_frame_seed fuzz_ros_frame_seed.cpp)
target_include_directories(fuzz_ros_frame_seed SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS} ${ROSSER_INCLUDE_DIRS})
target_link_libraries(fuzz_ros_frame_seed PRIVATE ${ROSSER_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs)
