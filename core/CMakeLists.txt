gnm_room(core DEPS Eigen3::Eigen ${OpenCV_LIBS} yaml-cpp spdlog::spdlog)
