gnm_room(eval DEPS gnm_app gnm_dataset gnm_policy gnm_mapping gnm_robots gnm_core)
