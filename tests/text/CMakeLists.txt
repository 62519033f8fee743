come_add_test(NAME test_clip_tokenizer LABEL data SOURCES clip_tokenizer_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_text_unicode LABEL unit SOURCES unicode_test.cpp LIBS come_text)
come_add_test(NAME test_clip_text_tower LABEL data SOURCES clip_text_tower_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_default_text_encoder LABEL unit SOURCES default_text_encoder_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_sentence_encoder LABEL model SOURCES sentence_encoder_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
# Not a test (it measures time): bench_sentence_encoder prints the encode time per prompt.
add_executable(bench_sentence_encoder sentence_encoder_bench.cpp)
target_link_libraries(bench_sentence_encoder PRIVATE come_text)
come_target_warnings(bench_sentence_encoder)
come_use_torch_pch(bench_sentence_encoder)
come_add_test(NAME test_hybrid_text_encoder LABEL model SOURCES hybrid_text_encoder_test.cpp
    LIBS come_text)
