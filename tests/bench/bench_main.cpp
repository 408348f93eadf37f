// hdtrack_bench: Google Benchmark executable; each module adds bench_<module>.cpp.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
