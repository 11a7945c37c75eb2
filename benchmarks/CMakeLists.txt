# Google Benchmark programs (configure with -DCONICA_BUILD_BENCHMARKS=ON;
# `make bench` builds them in build/bench and runs benchmarks/run_all.py).
#
# bench_models is the portable build: the build type's flags only (-O3 -DNDEBUG
# for Release with GCC/Clang), code any x86-64 machine runs. Where the compiler
# takes -march=native, bench_models_native is the same source tuned for this
# CPU, so that docs/benchmarks.md can show what the portable build leaves.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
include(CheckCXXCompilerFlag)

string(TOUPPER "${CMAKE_BUILD_TYPE}" _conica_bench_type)
set(_conica_bench_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_conica_bench_type}}")
string(STRIP "${_conica_bench_flags}" _conica_bench_flags)

function(conica_add_model_benchmark target extra_flags)
  add_executable(${target} bench_models.cpp)
  target_link_libraries(${target} PRIVATE conica::conica conica_test_fixtures benchmark::benchmark
                        Threads::Threads)
  target_compile_options(${target} PRIVATE ${extra_flags} ${CONICA_WARNINGS})
  string(STRIP "${_conica_bench_flags} ${extra_flags}" _reported)
  # The flags the binary reports in its benchmark context (run_models.py prints them).
  target_compile_definitions(${target} PRIVATE
    "CONICA_BENCH_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\""
    "CONICA_BENCH_CXX_FLAGS=\"${_reported}\""
    "CONICA_BENCH_LIBRARY_VERSION=\"${benchmark_VERSION}\"")
endfunction()

conica_add_model_benchmark(bench_models "")

check_cxx_compiler_flag(-march=native CONICA_HAVE_MARCH_NATIVE)
if(CONICA_HAVE_MARCH_NATIVE)
  conica_add_model_benchmark(bench_models_native -march=native)
endif()
