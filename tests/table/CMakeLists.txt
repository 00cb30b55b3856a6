# test_table: the table layer and synthetic data (core only).
brdfmap_add_test(test_table SOURCES test_brdf_table.cpp test_synth.cpp test_interpolator.cpp
                 LIBS brdfmap_core LABELS fast)
# test_synth.cpp also runs `brdfmap synth` for the goniometer layout.
add_dependencies(test_table brdfmap)
# test_table_io: every file format, detection and read_table/write_table (needs brdfmap_json).
brdfmap_add_test(test_table_io SOURCES test_formats.cpp test_instrument_files.cpp
                 test_front_end_parsing.cpp test_rgl_format.cpp LIBS brdfmap_json brdfmap_core
                 LABELS fast)
# test_table_cli: runs the built brdfmap binary (info, convert, synth).
brdfmap_add_test(test_table_cli SOURCES test_cli.cpp LIBS brdfmap_core LABELS fast)
add_dependencies(test_table_cli brdfmap)
