# Tests of the exports (core/export) and of the lobe sampler and albedo (core/sampling).
brdfmap_add_test(test_export SOURCES test_ggx_approximation.cpp test_merl_round_trip.cpp
                 test_lobe_sampler.cpp test_white_furnace.cpp
                 test_brdf_explorer.cpp
                 LIBS brdfmap_core)
