# come_skeleton: the HumanML3D representation, kinematics, rigs, BVH, glTF and .npy; no LibTorch.
include(ComeSources)
file(GLOB_RECURSE COME_SKELETON_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(come_skeleton STATIC ${COME_SKELETON_SOURCES})
target_include_directories(come_skeleton PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(come_skeleton PUBLIC glm::glm nlohmann_json::nlohmann_json
    PRIVATE TinyGLTF::TinyGLTF assimp::assimp Threads::Threads)
target_compile_definitions(come_skeleton PUBLIC GLM_FORCE_XYZW_ONLY GLM_ENABLE_EXPERIMENTAL)
come_target_warnings(come_skeleton)
