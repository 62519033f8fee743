# BVH reader, writer and forward kinematics.
come_add_test(NAME test_bvh LABEL unit
    SOURCES bvh_parse_test.cpp bvh_kinematics_test.cpp LIBS come_skeleton)
# On real Bandai Namco clips (extracted from ../shared once), and files read back by Assimp and
# (when installed) Blender.
come_add_test(NAME test_bvh_data LABEL data
    SOURCES bandai_files.cpp bvh_bandai_test.cpp bvh_assimp_test.cpp bvh_blender_test.cpp
    LIBS come_skeleton assimp::assimp)
