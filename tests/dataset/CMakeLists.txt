come_add_test(NAME test_image LABEL unit SOURCES image_test.cpp LIBS come_skeleton)
come_add_test(NAME test_contact_sheet LABEL unit SOURCES contact_sheet_test.cpp LIBS come_skeleton)
come_add_test(NAME test_rig_map LABEL unit SOURCES rig_map_test.cpp LIBS come_skeleton)
come_add_test(NAME test_captions LABEL unit SOURCES captions_test.cpp LIBS come_skeleton)
come_add_test(NAME test_bandai_import LABEL data SOURCES bandai_import_test.cpp LIBS come_skeleton)
# A folder of takes of other rigs (exported by us from Bandai takes) and a captions table.
come_add_test(NAME test_takes_import LABEL data
    SOURCES takes_import_test.cpp ../bvh/bandai_files.cpp ../export/test_rigs.cpp
    LIBS come_skeleton)
come_add_test(NAME test_dataset LABEL unit SOURCES dataset_test.cpp LIBS come_skeleton)
