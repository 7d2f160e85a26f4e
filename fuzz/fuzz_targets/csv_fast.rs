#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| seakeep_fuzz::readers::csv_fast(data));
