brdfmap_add_test(test_table SOURCES test_brdf_table.cpp test_synth.cpp LIBS brdfmap_core)
