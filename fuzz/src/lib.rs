//! The fuzz harness of seakeep's readers: one function per reader taking the fuzzer's
//! bytes (see `readers.rs`, shared with `tests/fuzz_readers.rs`).
pub mod readers;
