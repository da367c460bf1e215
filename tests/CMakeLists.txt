# One GoogleTest executable per folder: unit tests mirror the rooms (label "unit"); e2e/ runs the
# real `gnm` binary (label "e2e"). Adding a *_test.cpp file to a folder needs no CMake edit.
add_library(gnm_test_support INTERFACE)
target_include_directories(gnm_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(gnm_test_support INTERFACE
  GNM_BINARY="$<TARGET_FILE:gnm>"
  GNM_PYTHON="${GNM_PYTHON}"
  GNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GNM_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")

function(gnm_test_folder FOLDER LABEL)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${FOLDER}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(target gnm_${FOLDER}_tests)
  add_executable(${target} ${sources})
  target_link_libraries(${target} PRIVATE gnm_policy gnm_mapping gnm_robots gnm_core
                                          gnm_test_support GTest::gtest GTest::gmock GTest::gtest_main)
  if(LABEL STREQUAL "e2e")
    add_dependencies(${target} gnm)
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS ${LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(room core robots mapping policy)
  gnm_test_folder(${room} unit)
endforeach()
gnm_test_folder(e2e e2e)
