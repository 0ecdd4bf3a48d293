// A file of module env that includes a header of module model. docs/design.md
// forbids it; the build must refuse it (see CMakeLists.txt beside this file).
// model/CMakeLists.txt stands in for any model header: it exists from day one.
#if __has_include("model/CMakeLists.txt")
int layering_violation_compiled() { return 1; }
#else
#error "env cannot see model (as intended)"
#endif
