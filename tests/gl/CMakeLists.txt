# Viewer tests: run come-viewer headless under xvfb-run (Mesa) and check real pixels and files.
if(NOT TARGET come_viewer)
    return()
endif()
come_add_test(NAME test_viewer LABEL gl
    SOURCES viewer_test.cpp ${PROJECT_SOURCE_DIR}/viewer/camera.cpp
    LIBS come_skeleton)
target_include_directories(test_viewer PRIVATE ${PROJECT_SOURCE_DIR}/viewer)
add_dependencies(test_viewer come_viewer)
