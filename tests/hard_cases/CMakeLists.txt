# test_hard_cases: numerical hard cases of fit_brdf (core only, draft quality).
brdfmap_add_test(test_hard_cases SOURCES test_hard_cases.cpp LIBS brdfmap_core)
