come_add_test(NAME test_safetensors LABEL unit SOURCES safetensors_test.cpp LIBS come_io)
come_add_test(NAME test_safetensors_golden LABEL data SOURCES safetensors_golden_test.cpp
    LIBS come_io nlohmann_json::nlohmann_json)
come_add_test(NAME test_safetensors_torch LABEL unit SOURCES safetensors_torch_test.cpp
    LIBS come_tensor)
come_use_torch_pch(test_safetensors_torch)
