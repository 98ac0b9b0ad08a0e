//! Host package for the workspace examples and benchmarks (not published).
