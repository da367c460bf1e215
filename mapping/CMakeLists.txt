gnm_room(mapping DEPS gnm_core ${OMPL_LIBRARIES} SQLite::SQLite3 Boost::headers)
