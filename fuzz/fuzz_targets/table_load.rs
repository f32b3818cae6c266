//! Table files from raw bytes (seeded with valid files of every kind: libFuzzer's mutations then
//! truncate and flip them): every loader gives a clear `Error`, or a table whose lookups hold the
//! invariants and which saves and reloads to itself.
#![no_main]

use libfuzzer_sys::fuzz_target;

/// With `MULTIFILM_FUZZ_SEEDS=DIR` set, the first run writes a valid file of every table kind to
/// DIR (the seed corpus: `docs/robustness.md`).
fn write_seeds() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let Some(dir) = std::env::var_os("MULTIFILM_FUZZ_SEEDS") else {
            return;
        };
        let t = multifilm_fuzz::tables::tables();
        let files = [
            ("uniform32", t.uniform32.to_json()),
            ("uniform64", t.uniform64.to_json()),
            ("dyadic32", t.dyadic32.to_json()),
            ("dyadic64", t.dyadic64.to_json()),
            ("theta32", t.theta32.to_json()),
            ("colour", t.colour.to_json()),
            ("band", t.band.to_json()),
        ];
        for (name, text) in files {
            std::fs::write(
                std::path::Path::new(&dir).join(format!("{name}.json")),
                text,
            )
            .unwrap();
        }
    });
}

fuzz_target!(|data: &[u8]| {
    write_seeds();
    if let Ok(text) = std::str::from_utf8(data) {
        multifilm_fuzz::tables::load_all(text);
    }
});
