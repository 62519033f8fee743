come_add_test(NAME test_model_config LABEL unit SOURCES config_test.cpp LIBS come_model)
come_add_test(NAME test_model_mocmae LABEL unit SOURCES mocmae_test.cpp LIBS come_model)
come_add_test(NAME test_model_ccdit LABEL unit SOURCES ccdit_test.cpp LIBS come_model)
come_add_test(NAME test_model_controlnet LABEL unit SOURCES controlnet_test.cpp LIBS come_model)
come_add_test(NAME test_model_flops LABEL unit SOURCES flops_test.cpp LIBS come_model)
come_add_test(NAME test_parallel_linear LABEL unit SOURCES parallel_linear_test.cpp LIBS come_model)
come_add_test(NAME test_model_root_trajectory LABEL data SOURCES root_trajectory_test.cpp
    LIBS come_model come_skeleton)
come_add_test(NAME test_row_quantization LABEL unit SOURCES row_quantization_test.cpp
    LIBS come_tensor)
come_add_test(NAME test_feature_tensors LABEL unit SOURCES feature_tensors_test.cpp
    LIBS come_tensor come_skeleton)
come_add_test(NAME test_model_root_path_fit LABEL data
    SOURCES root_path_fit_test.cpp ../bvh/bandai_files.cpp LIBS come_model come_skeleton)
