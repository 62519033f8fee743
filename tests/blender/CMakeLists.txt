# The Blender add-on installed from its zip into headless Blender, generating onto the default
# mannequin and a third-party rig (run_addon_test.sh skips without Blender, fails so under CI).
if(NOT TARGET come_blender_addon)
    return()
endif()
add_test(NAME blender.addon
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/run_addon_test.sh" "${COME_BLENDER_ADDON_ZIP}"
        "${PROJECT_SOURCE_DIR}/assets/models/default"
        "${PROJECT_SOURCE_DIR}/assets/characters/mannequin.glb"
        "${CMAKE_CURRENT_BINARY_DIR}/addon")
set_tests_properties(blender.addon PROPERTIES LABELS model SKIP_RETURN_CODE 77 TIMEOUT 600)
