# Tests of the small numerical helpers of core/math.
brdfmap_add_test(test_math SOURCES test_golden_section.cpp test_box_least_squares.cpp test_equal_directions.cpp test_incidence_direction.cpp test_outgoing_direction.cpp test_work_threads.cpp LIBS brdfmap_core
  LABELS fast)
