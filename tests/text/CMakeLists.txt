come_add_test(NAME test_clip_tokenizer LABEL data SOURCES clip_tokenizer_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_text_unicode LABEL unit SOURCES unicode_test.cpp LIBS come_text)
come_add_test(NAME test_clip_text_tower LABEL data SOURCES clip_text_tower_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_default_text_encoder LABEL unit SOURCES default_text_encoder_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
come_add_test(NAME test_sentence_encoder LABEL model SOURCES sentence_encoder_test.cpp
    LIBS come_text nlohmann_json::nlohmann_json)
