"""pendant's tests. A package so that ``tests.support`` (the test kit) imports by one name from
the tests, the browser tests and the benchmarks."""
