budvln_bench(gen SRCS gen_bench.cc DEPS budvln::gen)
