file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gnm ${cli_sources})
target_link_libraries(gnm PRIVATE gnm_eval gnm_app gnm_policy gnm_dataset gnm_mapping gnm_robots gnm_core CLI11::CLI11
                                  PkgConfig::LIBEDIT)
