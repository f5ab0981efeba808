//! The map opener must refuse damaged bytes with an error, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = basepos_reachmap::file::check_bytes(data, None);
});
