come_add_test(NAME test_image LABEL unit SOURCES image_test.cpp LIBS come_skeleton)
come_add_test(NAME test_contact_sheet LABEL unit SOURCES contact_sheet_test.cpp LIBS come_skeleton)
come_add_test(NAME test_rig_map LABEL unit SOURCES rig_map_test.cpp LIBS come_skeleton)
come_add_test(NAME test_captions LABEL unit SOURCES captions_test.cpp LIBS come_skeleton)
