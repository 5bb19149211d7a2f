# eq_learn: the learned forward model (MLP, training, exact input Jacobian) and the tools built on
# it. Append further sources to EQ_LEARN_SOURCES (or use target_sources(eq_learn ...)).
set(EQ_LEARN_SOURCES
  differentiable_map.h
  forward_model.h forward_model.cpp forward_model_impl.h
  mlp_kernels.h mlp_kernels_avx512.cpp mlp_train_step.cpp
)
add_library(eq_learn STATIC ${EQ_LEARN_SOURCES})
add_library(eq::learn ALIAS eq_learn)
target_include_directories(eq_learn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_learn PUBLIC Eigen3::Eigen PRIVATE NLopt::nlopt)
# policy (eq. 4, 7), Jacobian tools (eqs. 8, 10, 14), exploration noise (eqs. 11-12), target paths
target_sources(eq_learn PRIVATE
  rng.h
  policy.h policy.cpp
  jacobian_tools.h jacobian_tools.cpp
  exploration_noise.h exploration_noise.cpp
  target_paths.h target_paths.cpp
)
# goal-directed babbling (sees only the Plant interface and settle())
target_sources(eq_learn PRIVATE babbler.h babbler.cpp)
target_link_libraries(eq_learn PUBLIC eq::plant)
# baselines of the paper's Sec. IV-E / V-A: inverse networks, distal teacher, weighted regression,
# uniform babbling, ablations (run inside the babbler's loop through BabblingStrategy)
target_sources(eq_learn PRIVATE inverse_model.h inverse_model.cpp baselines.h baselines.cpp)
