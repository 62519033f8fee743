# HumanML3D representation: .npy, quaternions/6D, features <-> joints, normalization, mirror.
come_add_test(NAME test_atomic_file LABEL unit SOURCES atomic_file_test.cpp LIBS come_skeleton)
come_add_test(NAME test_npy LABEL unit SOURCES npy_test.cpp LIBS come_skeleton)
come_add_test(NAME test_hml_math LABEL unit SOURCES hml_math_test.cpp LIBS come_skeleton)
come_add_test(NAME test_hml_reference LABEL data
    SOURCES hml_reference_test.cpp hml_reference_npy_test.cpp LIBS come_skeleton)
come_add_test(NAME test_hml_cli LABEL data SOURCES hml_cli_test.cpp LIBS come_skeleton)
if(TARGET come_cli)
    add_dependencies(test_hml_cli come_cli)
endif()
come_add_test(NAME test_trajectory LABEL unit SOURCES trajectory_test.cpp LIBS come_skeleton)
# Foot pinning of generated features: the inverse of jointsFromFeatures, skating removed.
come_add_test(NAME test_foot_pinning LABEL data SOURCES foot_pinning_test.cpp LIBS come_skeleton)
# Joint target files: targets, keyframe poses from a clip, refusals naming the field.
come_add_test(NAME test_joint_targets LABEL unit SOURCES joint_targets_test.cpp LIBS come_skeleton)
