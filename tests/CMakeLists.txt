# One GoogleTest executable per folder: unit tests mirror the rooms (label "unit"); e2e/ runs the
# real `gnm` binary (label "e2e"). Adding a *_test.cpp file to a folder needs no CMake edit.
add_library(gnm_test_support INTERFACE)
target_include_directories(gnm_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(gnm_test_support INTERFACE
  GNM_BINARY="$<TARGET_FILE:gnm>"
  GNM_PYTHON="${GNM_PYTHON}"
  GNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GNM_TEST_TMP="${CMAKE_BINARY_DIR}/test-tmp")

# FIXTURE (optional): a CTest fixture the folder's tests need (set up by another test).
function(gnm_test_folder FOLDER LABEL)
  set(fixture_props "")
  if(ARGC GREATER 2)
    set(fixture_props FIXTURES_REQUIRED ${ARGV2})
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${FOLDER}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  set(target gnm_${FOLDER}_tests)
  add_executable(${target} ${sources})
  # A room's tests link that room alone (it brings what it may use), so a test cannot lean on a
  # room its room may not; e2e/ links the top of the house, as the binary does.
  if(TARGET gnm_${FOLDER})
    set(room_library gnm_${FOLDER})
  else()
    set(room_library gnm_eval)
  endif()
  target_link_libraries(${target} PRIVATE ${room_library} gnm_test_support GTest::gtest
                                          GTest::gmock GTest::gtest_main)
  if(LABEL STREQUAL "e2e")
    add_dependencies(${target} gnm)
  endif()
  gtest_discover_tests(${target} PROPERTIES LABELS ${LABEL} ${fixture_props} DISCOVERY_TIMEOUT 60)
endfunction()

# The GNM runtime's parity tests read models and PyTorch answers that Python makes once per run.
set(GNM_MODEL_FIXTURES ${CMAKE_BINARY_DIR}/test-tmp/gnm_fixtures)
add_test(NAME gnm_model_fixtures
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/policy/make_fixtures.sh ${GNM_PYTHON} ${GNM_MODEL_FIXTURES})
set_tests_properties(gnm_model_fixtures PROPERTIES FIXTURES_SETUP gnm_model LABELS unit TIMEOUT 600)
target_compile_definitions(gnm_test_support INTERFACE GNM_MODEL_FIXTURES="${GNM_MODEL_FIXTURES}")

foreach(room core robots mapping dataset app eval)
  gnm_test_folder(${room} unit)
endforeach()
gnm_test_folder(policy unit gnm_model)
gnm_test_folder(e2e e2e gnm_model)

# The Python tools (checkpoint conversion and export, dataset loader, training pipeline) have
# their own self-tests; they run with the rest of the suite (label "python").
add_test(NAME python_export COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_export.py)
add_test(NAME python_dataset COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_gnm_dataset.py)
# The gnm_tools package: every module imports, no import cycle, thin entry points (~2 s).
add_test(NAME python_package_imports
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_package_imports.py)
set_tests_properties(python_package_imports PROPERTIES LABELS python TIMEOUT 900)
# Photometric augmentation (the goal's light drawn apart) and the relit offline figure (~5 s).
add_test(NAME python_photometric
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_photometric.py)
add_test(NAME python_train_pipeline
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_train_pipeline.py
                 --workdir ${CMAKE_BINARY_DIR}/test-tmp/train_pipeline)
# Data-parallel training under torchrun (gloo), kill + resume, bad input, plots (~80 s).
add_test(NAME python_train_distributed
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_train_distributed.py
                 --workdir ${CMAKE_BINARY_DIR}/test-tmp/train_distributed)
# One DAgger round at toy size: the shipped model drives, the expert labels, train, export (~15 s).
add_test(NAME python_dagger
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/tests/test_dagger.py
                 --gnm $<TARGET_FILE:gnm> --workdir ${CMAKE_BINARY_DIR}/test-tmp/dagger)
# The room rules: every #include keeps to the rooms' link graph (cmake/check_rooms.py), and the
# check itself names a planted violation.
get_property(room_graph GLOBAL PROPERTY GNM_ROOM_GRAPH)
list(TRANSFORM room_graph PREPEND "--room=")
add_test(NAME room_rules COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/cmake/check_rooms.py
                                 --root ${PROJECT_SOURCE_DIR} ${room_graph}
                                 --forbid policy=robots/sim)
add_test(NAME room_rules_catch_a_planted_include
         COMMAND ${GNM_PYTHON} ${PROJECT_SOURCE_DIR}/cmake/check_rooms_test.py)
set_tests_properties(room_rules room_rules_catch_a_planted_include PROPERTIES LABELS unit)

set_tests_properties(python_export python_dataset python_photometric python_train_pipeline
                     python_train_distributed python_dagger PROPERTIES LABELS python TIMEOUT 900)
