//! Analytic validation cases: closed-form mechanics the code must reproduce.
