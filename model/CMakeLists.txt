# model: the policy network in Eigen and OpenBLAS, with exact gradients, AdamW, LoRA,
# checkpoints, and frozen pretrained encoders run from ONNX files by OpenCV's DNN module.
# Knows nothing of scenes or DDS: it takes tensors.
file(GLOB_RECURSE _model_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
budvln_library(model
  SRCS ${_model_srcs}
  DEPS budvln::core
  PUBLIC_THIRD_PARTY Eigen3::Eigen
  PRIVATE_THIRD_PARTY TBB::tbb budvln_dep_openblas budvln_dep_opencv budvln_dep_opencv_dnn)
