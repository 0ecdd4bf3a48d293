# conv_ab.cc is linked by bench/ab/conv_ab.sh against an earlier revision's
# conv.cc; compiled here (object only) so it keeps up with model/conv.h.
add_library(budvln_conv_ab_check OBJECT conv_ab.cc)
target_link_libraries(budvln_conv_ab_check PRIVATE budvln::model)
budvln_apply_flags(budvln_conv_ab_check)
