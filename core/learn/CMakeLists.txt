# eq_learn: the learned forward model (MLP, training, exact input Jacobian) and the tools built on
# it. Append further sources to EQ_LEARN_SOURCES (or use target_sources(eq_learn ...)).
set(EQ_LEARN_SOURCES
  differentiable_map.h
  forward_model.h forward_model.cpp forward_model_impl.h
  mlp_kernels.h mlp_kernels_portable.cpp mlp_kernels_avx2.cpp mlp_kernels_avx512.cpp
  mlp_train_step.cpp
  mlp_evaluation.h mlp_evaluation.cpp
)
add_library(eq_learn STATIC ${EQ_LEARN_SOURCES})
# The training arithmetic is defined to the FMA (mlp_kernels.h): no compiler-fused a * b + c in
# these files, so that a build with and without -march=x86-64-v3 (EQ_NATIVE_ISA) rounds alike.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(mlp_kernels_avx2.cpp mlp_kernels_avx512.cpp mlp_train_step.cpp
                              PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  # the portable loops are written to be vectorised across independent outputs (-O2's cheap cost
  # model leaves them scalar: 8x slower); vectorising an elementwise loop changes no bit
  set_source_files_properties(mlp_kernels_portable.cpp PROPERTIES COMPILE_OPTIONS
                              "-ffp-contract=off;-ftree-vectorize;-fvect-cost-model=dynamic")
endif()
add_library(eq::learn ALIAS eq_learn)
# fixed summation order, no FMA contraction: the same bits with and without AVX2/AVX-512/FMA
set_source_files_properties(mlp_evaluation.cpp PROPERTIES COMPILE_OPTIONS "-O3;-ffp-contract=off")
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
