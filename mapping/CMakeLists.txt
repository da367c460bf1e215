gnm_room(mapping DEPS gnm_core ${OMPL_LIBRARIES} SQLite::SQLite3 Boost::headers)
target_include_directories(gnm_mapping SYSTEM PUBLIC ${OMPL_INCLUDE_DIRS})
