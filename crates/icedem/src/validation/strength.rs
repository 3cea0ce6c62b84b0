//! Strength validation cases: the virtual tests of [`crate::calibrate`] at the default
//! micro-parameters.
