# Characters, joint maps, retargeting, foot lock, resampling, GLB and BVH export.
come_add_test(NAME test_export_unit LABEL unit
    SOURCES joint_map_test.cpp gltf_malformed_test.cpp resample_test.cpp export_pipeline_test.cpp
        test_rigs.cpp
    LIBS come_skeleton)
# Assimp's own exporters write the COLLADA and FBX files these tests read back.
come_add_test(NAME test_export_assimp LABEL unit SOURCES assimp_test.cpp LIBS come_skeleton assimp::assimp)
# On the HumanML3D reference clip and on real Bandai takes of other contents (tests/bvh).
come_add_test(NAME test_export_data LABEL data
    SOURCES retarget_test.cpp export_files_test.cpp foot_lock_test.cpp motion_file_test.cpp
        test_rigs.cpp
        ../bvh/bandai_files.cpp
    LIBS come_skeleton)
target_compile_definitions(test_export_data PRIVATE
    COME_GLTF_VALIDATOR_SCRIPT="${PROJECT_SOURCE_DIR}/tools/validate_gltf.js")
# `come export` SIGKILLed mid-write never leaves a partial file under the target name.
come_add_test(NAME test_export_kill LABEL data SOURCES export_kill_test.cpp LIBS come_skeleton
    TIMEOUT 300)
if(TARGET come_cli)
    add_dependencies(test_export_kill come_cli)
endif()
