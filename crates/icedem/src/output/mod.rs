//! Result files and plots.
