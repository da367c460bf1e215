# Training data from the simulator: robots driven along planned routes through generated
# worlds, written in the authors' dataset format, with recovery branches an expert labels. Uses
# the simulator's ground truth to label data, so no room that drives a robot may include it but
# app/ (the DAgger learner) and eval/ (the policy probe).
gnm_room(dataset DEPS gnm_robots gnm_core)
