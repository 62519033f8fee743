# The generic training infrastructure (tools/train): unit tests, and path warping on real takes.
add_executable(come_train_test_worker train_worker.cpp)
target_link_libraries(come_train_test_worker PRIVATE come_train)
target_include_directories(come_train_test_worker PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
come_target_warnings(come_train_test_worker)
come_use_torch_pch(come_train_test_worker)

foreach(name lr_schedule ema optimizer checkpoint resume crash distributed training_log
        class_balance caption_augmentation)
    come_add_test(NAME test_train_${name} LABEL unit SOURCES ${name}_test.cpp LIBS come_train
        TIMEOUT 300)
    target_include_directories(test_train_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
# Path warping on real Bandai takes (skips without ../shared).
come_add_test(NAME test_train_path_warp LABEL data
    SOURCES path_warp_test.cpp ../bvh/bandai_files.cpp LIBS come_train come_skeleton TIMEOUT 300)
foreach(name crash distributed)
    add_dependencies(test_train_${name} come_train_test_worker)
    target_compile_definitions(test_train_${name} PRIVATE
        COME_TRAIN_WORKER="$<TARGET_FILE:come_train_test_worker>")
endforeach()
