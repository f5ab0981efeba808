//! The booth file reader must reject bad text with an error, never panic; what it accepts is a
//! list of command-line options for each robot and work (the words `plan`'s parser then checks).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = std::path::Path::new("/nonexistent-basepos-fuzz/booth.toml");
    if let Ok(b) = basepos_commands::booth::parse_booth_file(text, path) {
        for r in &b.robots {
            assert!(r.words.iter().all(|w| w.starts_with("--")));
        }
        for w in &b.works {
            assert!(w.words.iter().all(|w| w.starts_with("--")));
        }
    }
});
