set_property(DIRECTORY PROPERTY LABELS hbao)
ao_add_gtest(hbao_test KIND unit SOURCES hbao_test.cpp LIBS ao_hbao)
