# The simulated experiment with the site's other plugins: trace registration, post-op CBCT measurement.
trident_add_test(experiment_plugins_test LABEL integration SOURCES experiment_plugins_test.cpp
    LIBS trident_experiment trident_kernel PROPERTIES TIMEOUT 1200)
add_dependencies(experiment_plugins_test trace_registration fiducial_registration implant_planner postop_evaluation)
