find_package(benchmark REQUIRED)
add_executable(bench_stokeslet bench_stokeslet.cpp)
target_link_libraries(bench_stokeslet PRIVATE capsule_core benchmark::benchmark)
target_compile_options(bench_stokeslet PRIVATE -O3 -march=native)
