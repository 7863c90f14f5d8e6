# Benchmarks (Google Benchmark and end-to-end runs); not part of CTest.
