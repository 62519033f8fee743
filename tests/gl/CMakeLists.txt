# Viewer tests: run come-viewer headless under xvfb-run (Mesa) and check real pixels and files.
if(NOT TARGET come_viewer)
    return()
endif()
come_add_test(NAME test_viewer LABEL gl
    SOURCES viewer_test.cpp ${PROJECT_SOURCE_DIR}/viewer/camera.cpp
    LIBS come_skeleton nlohmann_json::nlohmann_json
    # Mesa leaks 112 bytes in its DRI driver and unloads it before LeakSanitizer runs, so the
    # report names no module that a suppression could match: leak checks are off for the
    # viewer under ASan.
    NO_LEAK_CHECK)
target_include_directories(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer)
add_dependencies(test_viewer come_viewer)
# The trajectory tool alone (no window): what strokes and keyframes ask the generator for.
come_add_test(NAME test_trajectory_tool LABEL unit
    SOURCES trajectory_tool_test.cpp ${PROJECT_SOURCE_DIR}/viewer/trajectory_tool.cpp
    LIBS come_skeleton)
target_include_directories(test_trajectory_tool PRIVATE ${PROJECT_SOURCE_DIR}/viewer
    ${PROJECT_SOURCE_DIR}/plugin/src)
