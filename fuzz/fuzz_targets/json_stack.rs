//! JSON stack files → `Stack` from raw bytes: a clear `Error`, or a stack whose evaluation holds
//! the invariants (see `invariants::loaded_stack`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use multifilm_fuzz::{csv_dir, invariants, only_known_csv};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(value) = serde_json::from_str::<serde_json::Value>(text)
        && !only_known_csv(&value)
    {
        return;
    }
    if let Ok(stack) = multifilm::json::stack_from_str(text, Some(csv_dir())) {
        invariants::loaded_stack(&stack);
    }
});
