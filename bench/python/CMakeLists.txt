budvln_bench(python SRCS vec_env_bench.cc DEPS budvln_python_core budvln_apps budvln::gen)
