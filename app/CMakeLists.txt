# The application layer: the use cases the commands, the mission benchmark and the demo share
# (a robot from flags, a teleoperated drive, building a map, an interrupt scope), over the
# libraries below it. cli/ and eval/ use it; it knows nothing of either.
gnm_room(app DEPS gnm_policy gnm_dataset gnm_mapping gnm_robots gnm_core)
