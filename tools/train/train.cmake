# c10d backends for come_train's distributed.cpp (included from tools/CMakeLists.txt).
# Gloo: LibTorch's ProcessGroupGloo.hpp needs Gloo's headers (Debian: libgloo-dev; the pip/
# libtorch zip ships them in its include folder). Without them the build still works and
# WORLD_SIZE > 1 is refused with a clear error.
set(_come_dist_src "${CMAKE_CURRENT_LIST_DIR}/distributed.cpp")
if(TARGET come_train AND EXISTS "${_come_dist_src}")
    find_path(COME_GLOO_INCLUDE_DIR gloo/context.h HINTS ${TORCH_INCLUDE_DIRS})
    set(_come_dist_defs "")
    if(COME_GLOO_INCLUDE_DIR)
        list(APPEND _come_dist_defs USE_C10D_GLOO)
        target_include_directories(come_train SYSTEM PRIVATE ${COME_GLOO_INCLUDE_DIR})
        message(STATUS "come_train: c10d Gloo backend enabled (${COME_GLOO_INCLUDE_DIR})")
    else()
        message(STATUS "come_train: Gloo headers not found; distributed training disabled")
    endif()
    # NCCL only exists in CUDA builds of LibTorch.
    find_path(COME_NCCL_INCLUDE_DIR nccl.h HINTS ${TORCH_INCLUDE_DIRS} ${CUDA_INCLUDE_DIRS})
    if((CAFFE2_USE_CUDA OR TORCH_CUDA_LIBRARIES) AND COME_NCCL_INCLUDE_DIR)
        list(APPEND _come_dist_defs USE_C10D_NCCL)
        target_include_directories(come_train SYSTEM PRIVATE ${COME_NCCL_INCLUDE_DIR})
        message(STATUS "come_train: c10d NCCL backend enabled")
    endif()
    # Only this file sees the backend macros, and it skips the shared precompiled header
    # (macros must match between a PCH and its users).
    set_source_files_properties("${_come_dist_src}" PROPERTIES
        COMPILE_DEFINITIONS "${_come_dist_defs}" SKIP_PRECOMPILE_HEADERS ON)
endif()
