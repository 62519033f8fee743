come_add_test(NAME test_image LABEL unit SOURCES image_test.cpp LIBS come_skeleton)
