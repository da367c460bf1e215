gnm_room(policy DEPS gnm_core gnm_mapping gnm_robots ${OpenCV_LIBS})
