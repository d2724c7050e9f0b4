//! Parses, lowers and grounds arbitrary bytes: no input may panic or overflow the stack.
//!
//! `cargo +nightly fuzz run parse` (from `fuzz/`). The input is split at the first NUL-free
//! `\n;;;\n` into a domain and a problem, so the fuzzer can reach lowering and grounding.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let sep = b"\n;;;\n";
    let (domain, problem) = match data.windows(sep.len()).position(|w| w == sep) {
        Some(i) => (&data[..i], &data[i + sep.len()..]),
        None => (data, data),
    };
    if let Err(e) = epicycle_lang::load_bytes(domain, "domain.pddl", problem, "problem.pddl") {
        // Rendering must not panic either.
        let _ = e.render();
        let _ = epicycle_lang::render_json(&e.diagnostics, &e.sources);
    }
});
