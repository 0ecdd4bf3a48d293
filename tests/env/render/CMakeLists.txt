# Renderer tests: camera geometry, backend agreement, golden images, edge
# cases (env_render), the 8-thread determinism test (env_render_concurrent),
# and the no-allocation-per-frame test (env_render_alloc_nosan: it replaces
# the global operator new, so it is a binary of its own, and it is not run
# under AddressSanitizer, whose own operator new and this replacement get
# mixed inside Mesa's LLVM: ASan reports an alloc-dealloc mismatch there).
add_library(budvln_render_testing STATIC render_testing.cc)
target_link_libraries(budvln_render_testing PUBLIC budvln::env)
target_include_directories(budvln_render_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
budvln_apply_flags(budvln_render_testing)

budvln_test(env_render
  SRCS camera_test.cc backend_agreement_test.cc golden_test.cc render_scene_test.cc video_test.cc
       texture_test.cc
       real_scene_test.cc
  DEPS budvln::env budvln_render_testing)
budvln_test(env_render_concurrent
  SRCS thread_test.cc
  DEPS budvln::env budvln_render_testing)
budvln_test(env_render_alloc_nosan
  SRCS alloc_test.cc
  DEPS budvln::env budvln_render_testing)
