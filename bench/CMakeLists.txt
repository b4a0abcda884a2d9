# benchmarks added below
