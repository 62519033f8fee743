# The Blender add-on's zip (come_motion.zip in the build folder): the add-on, the Python binding
# and this build's libcome, ready for Blender's "Install add-on" (see the README).
find_package(Python3 COMPONENTS Interpreter)
if(NOT TARGET come_plugin OR NOT Python3_Interpreter_FOUND)
    return()
endif()
file(GLOB addon_sources CONFIGURE_DEPENDS
    "${CMAKE_CURRENT_SOURCE_DIR}/come_motion/*.py"
    "${PROJECT_SOURCE_DIR}/integrations/python/src/come/*.py")
set(COME_BLENDER_ADDON_ZIP "${PROJECT_BINARY_DIR}/come_motion.zip" CACHE INTERNAL "")
add_custom_command(OUTPUT "${COME_BLENDER_ADDON_ZIP}"
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/package_addon.py"
        "${COME_BLENDER_ADDON_ZIP}" --library $<TARGET_FILE:come_plugin>
    DEPENDS ${addon_sources} "${CMAKE_CURRENT_SOURCE_DIR}/package_addon.py" come_plugin
    COMMENT "Packaging the Blender add-on")
add_custom_target(come_blender_addon ALL DEPENDS "${COME_BLENDER_ADDON_ZIP}")
