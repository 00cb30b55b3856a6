# Tests of the reconstruction (core/fit, core/model, server/json/fit_json).
brdfmap_add_test(test_fit
  SOURCES test_em.cpp test_density.cpp test_recovery.cpp test_ggx_accuracy.cpp test_fit_status.cpp
    test_noisy_diffuse.cpp test_elliptical.cpp test_density_fast.cpp test_shadowing_angles.cpp
    test_closed_form.cpp test_shadowing_closed_form.cpp test_ggx_refinement.cpp test_noise_model.cpp
    test_fit_stages.cpp test_density_forms.cpp test_log_ratio.cpp test_sample_directions.cpp test_measured_response.cpp
    test_sample_values.cpp
  LIBS brdfmap_core)
brdfmap_add_test(test_fit_json SOURCES test_fit_json.cpp LIBS brdfmap_json LABELS fast)
brdfmap_add_test(test_fit_quality SOURCES test_fit_quality.cpp LIBS brdfmap_core)
