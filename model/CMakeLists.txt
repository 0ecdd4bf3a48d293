# model: the policy network in Eigen and OpenBLAS, with exact gradients, AdamW, LoRA,
# checkpoints. Knows nothing of scenes or DDS: it takes tensors.
file(GLOB_RECURSE _model_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(model
  SRCS ${_model_srcs}
  DEPS budvln::core
  PUBLIC_THIRD_PARTY Eigen3::Eigen
  PRIVATE_THIRD_PARTY TBB::tbb budvln_dep_openblas)
