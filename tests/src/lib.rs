//! This crate holds only tests: see `tests/tests/`.
