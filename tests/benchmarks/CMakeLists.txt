# benchmarks: added with the benchmark programs
