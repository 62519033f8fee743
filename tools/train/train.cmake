# c10d backends for come_train's distributed.cpp (included from tools/CMakeLists.txt).
# Gloo: LibTorch's ProcessGroupGloo.hpp needs Gloo's headers (Debian: libgloo-dev; the pip/
# libtorch zip ships them in its include folder). Without them the build still works and
# WORLD_SIZE > 1 is refused with a clear error.
set(_come_dist_src "${CMAKE_CURRENT_LIST_DIR}/distributed.cpp")
if(TARGET come_train AND EXISTS "${_come_dist_src}")
    # Gloo's headers must be the ones this LibTorch was built with: Debian's libgloo-dev goes
    # with Debian's LibTorch in /usr/include; a pip or zip LibTorch elsewhere must carry its own
    # (the 2.x wheels carry none: there, CPU training stays single-process).
    if(TORCH_INCLUDE_DIRS MATCHES "^/usr/include")
        find_path(COME_GLOO_INCLUDE_DIR gloo/context.h HINTS ${TORCH_INCLUDE_DIRS})
    else()
        find_path(COME_GLOO_INCLUDE_DIR gloo/context.h PATHS ${TORCH_INCLUDE_DIRS} NO_DEFAULT_PATH)
    endif()
    set(_come_dist_defs "")
    if(COME_GLOO_INCLUDE_DIR)
        list(APPEND _come_dist_defs USE_C10D_GLOO)
        target_include_directories(come_train SYSTEM PRIVATE ${COME_GLOO_INCLUDE_DIR})
        message(STATUS "come_train: c10d Gloo backend enabled (${COME_GLOO_INCLUDE_DIR})")
    else()
        message(STATUS "come_train: Gloo headers not found; distributed training disabled")
    endif()
    # NCCL only exists in CUDA builds of LibTorch.
    # The wheel's own NCCL (nvidia-nccl) first: the one its libtorch_cuda loads.
    find_path(COME_NCCL_INCLUDE_DIR nccl.h HINTS "${TORCH_INSTALL_PREFIX}/../nvidia/nccl/include"
        ${TORCH_INCLUDE_DIRS} ${CUDA_INCLUDE_DIRS})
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
