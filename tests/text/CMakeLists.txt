come_add_test(NAME test_clip_tokenizer LABEL data SOURCES clip_tokenizer_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_text_unicode LABEL unit SOURCES unicode_test.cpp LIBS come_text)
