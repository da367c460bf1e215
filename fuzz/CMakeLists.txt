# libFuzzer targets, one per file parser (issue 20): robot files, missions, eval suites, teleop
# paths, model bundle yaml, a map's database. A project of its own, built with clang (libFuzzer
# comes with clang; the main build may use any compiler): fuzz/run.sh configures it in
# build-fuzz/ and runs each target on a seed corpus made from examples/.
# Only the parser sources each target needs are compiled, instrumented for coverage, with
# AddressSanitizer and UndefinedBehaviorSanitizer.
cmake_minimum_required(VERSION 3.22)
project(gnm_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
# -O1 with line tables: a third quicker to build than -O2 -g, and the fuzzer's speed is the
# parsers' and SQLite's, not the optimiser's.
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Fuzz)
endif()
set(CMAKE_CXX_FLAGS_FUZZ "-O1 -g1")
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer); configure with "
                      "-DCMAKE_CXX_COMPILER=clang++")
endif()

get_filename_component(GNM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)
add_compile_options(${FUZZ_FLAGS})
add_link_options(-fsanitize=fuzzer,address,undefined)
add_compile_definitions(GNM_VERSION="fuzz" GNM_SOURCE_DIR="${GNM_ROOT}")

find_package(yaml-cpp REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)

# The parsers, as small libraries of just the sources they need.
add_library(fuzz_core STATIC ${GNM_ROOT}/core/config_node.cpp ${GNM_ROOT}/core/errors.cpp
                             ${GNM_ROOT}/core/text.cpp ${GNM_ROOT}/core/pose.cpp
                             ${GNM_ROOT}/core/sha256.cpp ${GNM_ROOT}/core/json_writer.cpp)
target_include_directories(fuzz_core PUBLIC ${GNM_ROOT})
target_link_libraries(fuzz_core PUBLIC yaml-cpp Eigen3::Eigen)

# The robot-file loader takes driver and controller names and keys from their registries, so the
# drivers (all but ros, which needs roscpp and has its own entry file) and controllers come too.
file(GLOB robot_parts ${GNM_ROOT}/robots/drivers/*.cpp ${GNM_ROOT}/robots/controllers/*.cpp)
list(FILTER robot_parts EXCLUDE REGEX "/drivers/ros_robot\\.cpp$")
add_library(fuzz_robots STATIC ${GNM_ROOT}/robots/robot_config.cpp
                               ${GNM_ROOT}/robots/teleop/teleop_path.cpp
                               ${GNM_ROOT}/robots/driver_registry.cpp
                               ${GNM_ROOT}/robots/sim/sim_driver_entry.cpp ${robot_parts})
find_package(Threads REQUIRED)
target_link_libraries(fuzz_robots PUBLIC fuzz_core ${OpenCV_LIBS} spdlog::spdlog Threads::Threads)

add_library(fuzz_policy STATIC ${GNM_ROOT}/policy/model_bundle.cpp
                               ${GNM_ROOT}/policy/image_preprocessor.cpp
                               ${GNM_ROOT}/policy/mission.cpp)
target_link_libraries(fuzz_policy PUBLIC fuzz_core ${OpenCV_LIBS})

file(GLOB mapping_sources ${GNM_ROOT}/mapping/map_store.cpp ${GNM_ROOT}/mapping/map_lock.cpp
     ${GNM_ROOT}/mapping/map_checker.cpp ${GNM_ROOT}/mapping/sqlite_db.cpp
     ${GNM_ROOT}/mapping/sqlite_statement.cpp ${GNM_ROOT}/mapping/topo_map.cpp)
add_library(fuzz_mapping STATIC ${mapping_sources})
target_link_libraries(fuzz_mapping PUBLIC fuzz_core SQLite::SQLite3 ${OpenCV_LIBS} spdlog::spdlog)

function(gnm_fuzz_target NAME)
  add_executable(fuzz_${NAME} ${CMAKE_CURRENT_SOURCE_DIR}/${NAME}_fuzz.cpp)
  target_link_libraries(fuzz_${NAME} PRIVATE ${ARGN})
endfunction()

gnm_fuzz_target(robot fuzz_robots)
gnm_fuzz_target(teleop_path fuzz_robots)
gnm_fuzz_target(mission fuzz_policy)
gnm_fuzz_target(model_bundle fuzz_policy)
gnm_fuzz_target(map_database fuzz_mapping)
