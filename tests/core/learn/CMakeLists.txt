# tests for core/learn
eq_add_test(test_forward_model SOURCES test_forward_model.cpp LIBS eq::learn)
eq_add_test(test_mlp_kernels SOURCES test_mlp_kernels.cpp LIBS eq::learn)
eq_add_test(test_mlp_evaluation SOURCES test_mlp_evaluation.cpp LIBS eq::learn)
# the reference in the test rounds like the code under test: no FMA contraction
set_source_files_properties(test_mlp_evaluation.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
eq_add_test(test_policy SOURCES test_policy.cpp LIBS eq::learn)
eq_add_test(test_jacobian_tools SOURCES test_jacobian_tools.cpp LIBS eq::learn)
eq_add_test(test_exploration_noise SOURCES test_exploration_noise.cpp LIBS eq::learn)
eq_add_test(test_target_paths SOURCES test_target_paths.cpp LIBS eq::learn)
eq_add_test(test_babbler SOURCES test_babbler.cpp LIBS eq::project eq::eval eq::learn eq::plant TIMEOUT 600)
eq_add_test(test_baselines SOURCES test_baselines.cpp LIBS eq::eval eq::learn eq::plant)
