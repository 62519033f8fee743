# The model core (LibTorch) in one static library per area, and libcome.so with the C ABI on top.
include(ComeSources)

# LibTorch with its headers as SYSTEM (their warnings are not ours) and one precompiled header
# reused by every LibTorch target: torch/torch.h alone costs ~20 s per translation unit.
add_library(come_torch INTERFACE)
target_link_libraries(come_torch INTERFACE ${TORCH_LIBRARIES})
target_include_directories(come_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})
target_compile_options(come_torch INTERFACE ${TORCH_CXX_FLAGS})
# A LibTorch outside the system's library folders (the PyPI wheel, a zip): libcome records where
# (install runpath), and the links of libcome's users are told (come::come's link options).
get_filename_component(come_torch_lib_dir "${TORCH_LIBRARY}" DIRECTORY)
set(COME_TORCH_LINK_DIRS)
if(NOT come_torch_lib_dir MATCHES "^/usr/lib")
    set(COME_TORCH_LINK_DIRS "${come_torch_lib_dir}")
endif()
if(TORCH_CUDA_LIBRARIES)  # this LibTorch has CUDA (the PyPI wheel); Debian's 1.13 has not
    target_compile_definitions(come_torch INTERFACE COME_TORCH_CUDA)
    message(STATUS "LibTorch ${Torch_VERSION} with CUDA (${TORCH_LIBRARY})")
    # The PyPI wheel finds its CUDA libraries (NCCL, cuDNN, cuBLAS ...) in the sibling nvidia/
    # packages through its own RPATH; the linker must see those same ones, not an older CUDA
    # toolkit's that ld.so.conf lists.
    file(GLOB come_wheel_cuda_dirs LIST_DIRECTORIES true "${TORCH_INSTALL_PREFIX}/../nvidia/*/lib")
    list(APPEND COME_TORCH_LINK_DIRS ${come_wheel_cuda_dirs})
    foreach(dir IN LISTS come_wheel_cuda_dirs)
        target_link_options(come_torch INTERFACE "LINKER:-rpath-link,${dir}")
    endforeach()
else()
    message(STATUS "LibTorch ${Torch_VERSION}, CPU only (${TORCH_LIBRARY})")
endif()
add_library(come_torch_pch STATIC "${CMAKE_CURRENT_SOURCE_DIR}/src/torch_pch.cpp")
target_link_libraries(come_torch_pch PUBLIC come_torch)
target_precompile_headers(come_torch_pch PRIVATE <torch/torch.h>)
# A precompiled header is only valid for the same code model: executables compile with -fPIE and
# libraries with -fPIC, so each kind reuses its own anchor.
add_executable(come_torch_pch_exe "${CMAKE_CURRENT_SOURCE_DIR}/src/torch_pch_main.cpp")
target_link_libraries(come_torch_pch_exe PRIVATE come_torch)
target_precompile_headers(come_torch_pch_exe PRIVATE <torch/torch.h>)
function(come_use_torch_pch target)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
        target_precompile_headers(${target} REUSE_FROM come_torch_pch_exe)
    elseif(NOT type STREQUAL "INTERFACE_LIBRARY")
        target_precompile_headers(${target} REUSE_FROM come_torch_pch)
    endif()
endfunction()

set(COME_PLUGIN_SRC "${CMAKE_CURRENT_SOURCE_DIR}/src")
# safetensors and other file formats: no LibTorch in the parser itself (fuzzable, fast to build).
come_area_library(come_io DIRS "${COME_PLUGIN_SRC}/io" DEPS come_skeleton nlohmann_json::nlohmann_json
    INCLUDES ${COME_PLUGIN_SRC})
# zlib: gzip-compressed vocabulary files (CLIP's BPE merges).
find_package(ZLIB REQUIRED)
target_link_libraries(come_io PRIVATE ZLIB::ZLIB)

# tensor: LibTorch helpers every other area shares (safetensors <-> tensors, batched rotations).
foreach(area tensor diffusion text model runtime)
    set(deps come_torch come_io come_skeleton)
    if(NOT area STREQUAL "tensor")
        list(APPEND deps come_tensor)
    endif()
    if(area STREQUAL "model")
        list(APPEND deps come_diffusion come_text)
    elseif(area STREQUAL "runtime")
        list(APPEND deps come_model come_diffusion come_text)
    endif()
    come_area_library(come_${area} DIRS "${COME_PLUGIN_SRC}/${area}" DEPS ${deps}
        INCLUDES ${COME_PLUGIN_SRC})
    come_use_torch_pch(come_${area})
endforeach()

# libcome's one version lives in come.h (COME_VERSION_MAJOR = COME_ABI_VERSION, MINOR, PATCH):
# the shared library's VERSION and SOVERSION, the package version and come_version_string()
# all come from there.
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/come/come.h" come_version_lines
    REGEX "^#define COME_(ABI_VERSION|VERSION_MINOR|VERSION_PATCH) ")
foreach(line IN LISTS come_version_lines)
    if(line MATCHES "^#define COME_(ABI_VERSION|VERSION_MINOR|VERSION_PATCH) ([0-9]+)")
        set(COME_H_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
    endif()
endforeach()
if(NOT DEFINED COME_H_ABI_VERSION OR NOT DEFINED COME_H_VERSION_MINOR
        OR NOT DEFINED COME_H_VERSION_PATCH)
    message(FATAL_ERROR "come.h: COME_ABI_VERSION, COME_VERSION_MINOR or COME_VERSION_PATCH missing")
endif()
set(COME_LIBRARY_VERSION "${COME_H_ABI_VERSION}.${COME_H_VERSION_MINOR}.${COME_H_VERSION_PATCH}")

# The plugin an engine loads: the C ABI only.
file(GLOB COME_ABI_SOURCES CONFIGURE_DEPENDS "${COME_PLUGIN_SRC}/abi/*.cpp")
if(COME_ABI_SOURCES)
    add_library(come_plugin SHARED ${COME_ABI_SOURCES})
    set_target_properties(come_plugin PROPERTIES OUTPUT_NAME come VERSION ${COME_LIBRARY_VERSION}
        SOVERSION ${COME_H_ABI_VERSION} CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden)
    target_include_directories(come_plugin PUBLIC
        $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
        PRIVATE ${COME_PLUGIN_SRC})
    target_compile_definitions(come_plugin PRIVATE COME_BUILDING_LIBRARY)
    target_link_libraries(come_plugin PRIVATE come_runtime)
    come_target_warnings(come_plugin)
    come_use_torch_pch(come_plugin)
endif()

# CI step: the public headers compile cleanly (-Wall -Wextra -Werror), come.h as strict C99 too,
# and every public struct's size and field offsets are the published ones (layout_checks.h).
add_library(come_header_check OBJECT
    "${CMAKE_CURRENT_SOURCE_DIR}/header_check/come_h_as_c.c"
    "${CMAKE_CURRENT_SOURCE_DIR}/header_check/come_h_as_cpp.cpp")
target_include_directories(come_header_check PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/include")
set_source_files_properties("${CMAKE_CURRENT_SOURCE_DIR}/header_check/come_h_as_c.c" PROPERTIES
    COMPILE_OPTIONS "-std=c99;-pedantic")
target_compile_options(come_header_check PRIVATE -Wall -Wextra -Werror -Wpedantic)

# Install: libcome.so, the public headers and a CMake package (find_package(come) -> come::come).
if(TARGET come_plugin)
    include(GNUInstallDirs)
    include(CMakePackageConfigHelpers)
    set_target_properties(come_plugin PROPERTIES EXPORT_NAME come)
    # An engine links libcome alone: every dependency is resolved inside it or by its runpath
    # ($ORIGIN, and a LibTorch outside the system's folders, such as the PyPI wheel's, where it
    # was built). Its link then needs to see that LibTorch's own libraries: come::come says where.
    set_target_properties(come_plugin PROPERTIES INSTALL_RPATH "$ORIGIN;${COME_TORCH_LINK_DIRS}")
    foreach(dir IN LISTS COME_TORCH_LINK_DIRS)
        target_link_options(come_plugin INTERFACE "LINKER:-rpath-link,${dir}")
    endforeach()
    target_link_options(come_plugin PRIVATE -Wl,--no-undefined -Wl,--exclude-libs,ALL)
    install(TARGETS come_plugin EXPORT comeTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(FILES include/come/come.h include/come/come.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/come)
    # Binaries linked before the soname followed the ABI version asked for libcome.so.0 (the same
    # ABI 1): that name stays, a link to this library, so they keep loading.
    if(UNIX AND NOT APPLE)
        add_custom_command(TARGET come_plugin POST_BUILD
            COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_SONAME_FILE_NAME:come_plugin>
                "$<TARGET_FILE_DIR:come_plugin>/libcome.so.0")
        install(FILES "$<TARGET_FILE_DIR:come_plugin>/libcome.so.0"
            DESTINATION ${CMAKE_INSTALL_LIBDIR})
    endif()
    install(EXPORT comeTargets NAMESPACE come:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/come)
    configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/comeConfig.cmake.in"
        "${CMAKE_CURRENT_BINARY_DIR}/comeConfig.cmake"
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/come)
    write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/comeConfigVersion.cmake"
        VERSION ${COME_LIBRARY_VERSION} COMPATIBILITY SameMajorVersion)
    install(FILES "${CMAKE_CURRENT_BINARY_DIR}/comeConfig.cmake"
        "${CMAKE_CURRENT_BINARY_DIR}/comeConfigVersion.cmake"
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/come)
endif()
