gnm_room(robots DEPS gnm_core ${OCTOMAP_LIBRARIES} ${OMPL_LIBRARIES} Threads::Threads)
target_include_directories(gnm_robots SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS} ${OMPL_INCLUDE_DIRS})
