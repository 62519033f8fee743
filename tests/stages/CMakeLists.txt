# Stage trainers, packaging and `come generate` (tools/train/stages, tools/come/commands):
# tiny configurations on real HumanML3D-reference features (label data).
come_add_test(NAME test_stages LABEL data SOURCES stages_test.cpp LIBS come_train come_runtime
    come_skeleton TIMEOUT 900)
if(TARGET come_cli)
    add_dependencies(test_stages come_cli)
endif()

# The shipped default model (assets/models/default): loads, generates, follows a trajectory.
come_add_test(NAME test_default_model LABEL model SOURCES default_model_test.cpp
    LIBS come_eval come_runtime come_skeleton TIMEOUT 600)
