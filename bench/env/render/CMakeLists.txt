# Renderer benchmarks: frames/s per core of both backends and the raw Embree
# ray-cast rate (docs/benchmarks.md, "env: rendering").
budvln_bench(env_render SRCS render_bench.cc DEPS budvln::env)
