# One library per room of the house plan. Sources are collected from the room's folder
# (recursively) so that adding a file needs no CMake edit; headers are included as
# "room/file.h" from the repository root. A room with headers only is an INTERFACE library.
# Each room's gnm_* dependencies are recorded (global property GNM_ROOM_GRAPH, "name=dep,dep")
# for the room-rules test (cmake/check_rooms.py), so the link lines are the one statement of
# which room may use which.
function(gnm_room NAME)
  cmake_parse_arguments(ROOM "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(sources)
    add_library(gnm_${NAME} STATIC ${sources})
    set(scope PUBLIC)
  else()
    add_library(gnm_${NAME} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(gnm_${NAME} ${scope} ${PROJECT_SOURCE_DIR})
  target_link_libraries(gnm_${NAME} ${scope} ${ROOM_DEPS})
  set(room_deps "")
  foreach(dep ${ROOM_DEPS})
    if(dep MATCHES "^gnm_(.+)$")
      list(APPEND room_deps ${CMAKE_MATCH_1})
    endif()
  endforeach()
  list(JOIN room_deps "," room_deps)
  set_property(GLOBAL APPEND PROPERTY GNM_ROOM_GRAPH "${NAME}=${room_deps}")
  target_compile_definitions(gnm_${NAME} ${scope} GNM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  GNM_VERSION="${PROJECT_VERSION}")
endfunction()
