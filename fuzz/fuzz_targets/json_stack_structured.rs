//! A structure-aware generator of near-valid stack files: odd numbers (1e400, -0, 30-digit
//! integers, NaN written out), unknown and mistyped material names, every material form with
//! extra or missing fields, deep nesting, huge arrays (more layers than the limit, long tables).
//! The text goes through `json::stack_from_str`: a clear `Error`, or a stack that holds the
//! invariants.
#![no_main]

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm_fuzz::chance;
use multifilm_fuzz::{csv_dir, invariants, num};

const ODD_NUMBERS: [&str; 16] = [
    "1e400",
    "-1e400",
    "1e-400",
    "-0",
    "0e0",
    "123456789012345678901234567890",
    "0.1e-320",
    "1E+2",
    "00",
    "+1",
    ".5",
    "1.",
    "18446744073709551616",
    "-9223372036854775809",
    "NaN",
    "Infinity",
];
const NAMES: [&str; 10] = [
    "Ag",
    "SiO2",
    "air",
    "BK7",
    "Si_AspnesStudna1983",
    "Ag_JohnsonChristy1972",
    "TiO2",
    "Al",
    "Au",
    "vacuum",
];

fn number(u: &mut Unstructured<'_>, lo: f64, hi: f64) -> Result<String> {
    if chance(u, 1, 8)? {
        return Ok(ODD_NUMBERS[u.choose_index(ODD_NUMBERS.len())?].to_string());
    }
    let x = num(u, lo, hi)?;
    // Non-finite numbers have no JSON form: write them as what a careless writer would.
    Ok(if x.is_finite() {
        format!("{x:?}")
    } else {
        format!("{x}")
    })
}

fn name(u: &mut Unstructured<'_>) -> Result<String> {
    let base = NAMES[u.choose_index(NAMES.len())?];
    Ok(match u.int_in_range(0u8..=5)? {
        0 => base.to_uppercase(),
        1 => {
            // One character changed (a typo).
            let mut s: Vec<char> = base.chars().collect();
            let i = u.choose_index(s.len())?;
            s[i] = char::from(u.int_in_range(b' '..=b'~')?);
            s.into_iter().collect()
        }
        2 if chance(u, 1, 32)? => format!("{base}{}", "x".repeat(u.int_in_range(0usize..=300)?)),
        2 => format!("{base}{}", "x".repeat(u.int_in_range(0usize..=16)?)),
        3 => String::new(),
        _ => base.to_string(),
    })
}

fn quoted(s: &str) -> String {
    serde_json::Value::String(s.to_string()).to_string()
}

fn nested(u: &mut Unstructured<'_>) -> Result<String> {
    let depth = u.int_in_range(1usize..=200)?;
    Ok(format!("{}1{}", "[".repeat(depth), "]".repeat(depth)))
}

fn array_of(
    u: &mut Unstructured<'_>,
    max: usize,
    item: impl Fn(&mut Unstructured<'_>) -> Result<String>,
) -> Result<String> {
    let n = if chance(u, 1, 256)? {
        u.int_in_range(0usize..=300)?
    } else {
        u.int_in_range(0usize..=max)?
    };
    let mut parts = Vec::with_capacity(n.min(64));
    let first = item(u)?;
    for i in 0..n {
        // Long arrays repeat their first items (generating each would exhaust the input).
        parts.push(if i < 8 { item(u)? } else { first.clone() });
    }
    Ok(format!("[{}]", parts.join(",")))
}

fn extras(u: &mut Unstructured<'_>, fields: &mut Vec<String>) -> Result<()> {
    if chance(u, 1, 8)? {
        fields.push(format!(
            "\"clamp\": {}",
            if chance(u, 1, 4)? { "1" } else { "true" }
        ));
    }
    if chance(u, 1, 8)? {
        fields.push(format!("\"name\": {}", quoted(&name(u)?)));
    }
    if chance(u, 1, 16)? {
        fields.push("\"colour\": 1".to_string());
    }
    Ok(())
}

fn material(u: &mut Unstructured<'_>) -> Result<String> {
    let mut fields = Vec::new();
    match u.int_in_range(0u8..=10)? {
        0 => return Ok(quoted(&name(u)?)),
        1 => return number(u, 0.5, 3.0),
        2 => {
            fields.push(format!("\"n\": {}", number(u, 0.05, 4.0)?));
            if chance(u, 1, 2)? {
                fields.push(format!("\"k\": {}", number(u, 0.0, 8.0)?));
            }
        }
        3 => {
            let rows = array_of(u, 6, |u| {
                Ok(format!(
                    "[{}, {}, {}]",
                    number(u, 200.0, 2000.0)?,
                    number(u, 0.1, 3.0)?,
                    number(u, 0.0, 5.0)?
                ))
            })?;
            fields.push(format!("\"table\": {rows}"));
        }
        4 => {
            let c = array_of(u, 4, |u| number(u, -0.1, 1.6))?;
            fields.push(format!("\"cauchy\": {c}"));
            if chance(u, 1, 2)? {
                fields.push(format!(
                    "\"range_nm\": [{}, {}]",
                    number(u, 100.0, 800.0)?,
                    number(u, 300.0, 3000.0)?
                ));
            }
        }
        5 => {
            let t = array_of(u, 3, |u| {
                Ok(format!(
                    "[{}, {}]",
                    number(u, 0.0, 2.0)?,
                    number(u, 0.0, 100.0)?
                ))
            })?;
            fields.push(format!("\"sellmeier\": {t}"));
        }
        6 => {
            let file = ["a.csv", "b.csv", "missing.csv"][u.choose_index(3)?];
            fields.push(format!("\"csv\": \"{file}\""));
        }
        7 => fields.push(format!("\"name\": {}", quoted(&name(u)?))),
        8 => return nested(u),
        9 => return Ok(["null", "true", "[]", "{}", "\"\""][u.choose_index(5)?].to_string()),
        _ => {}
    }
    extras(u, &mut fields)?;
    Ok(format!("{{{}}}", fields.join(", ")))
}

fn layer(u: &mut Unstructured<'_>) -> Result<String> {
    let mut fields = vec![format!("\"material\": {}", material(u)?)];
    if !chance(u, 1, 16)? {
        fields.push(format!("\"thickness_nm\": {}", number(u, 0.0, 2000.0)?));
    }
    if chance(u, 1, 32)? {
        fields.push("\"colour\": 1".to_string());
    }
    Ok(format!("{{{}}}", fields.join(", ")))
}

fn stack(u: &mut Unstructured<'_>) -> Result<String> {
    let mut fields = Vec::new();
    if chance(u, 1, 2)? {
        fields.push(format!(
            "\"ambient\": {}",
            if !chance(u, 1, 4)? {
                number(u, 1.0, 2.0)?
            } else {
                material(u)?
            }
        ));
    }
    // (More layers than stack::MAX_LAYERS is tests/limits.rs's: 3 MB of JSON per execution
    // would stall the coverage-guided search, which keeps returning to the costliest inputs.)
    if !chance(u, 1, 8)? {
        fields.push(format!("\"layers\": {}", array_of(u, 6, layer)?));
    }
    if !chance(u, 1, 16)? {
        fields.push(format!("\"substrate\": {}", material(u)?));
    }
    if chance(u, 1, 3)? {
        let mut r = vec![
            format!("\"rms_height_nm\": {}", number(u, 0.0, 100.0)?),
            format!("\"correlation_length_nm\": {}", number(u, 1.0, 1e6)?),
        ];
        if chance(u, 1, 3)? {
            r.push(format!(
                "\"uniform_diffuse_albedo\": {}",
                number(u, 0.0, 1.0)?
            ));
        }
        if chance(u, 1, 16)? {
            r.pop();
        }
        fields.push(format!("\"roughness\": {{{}}}", r.join(", ")));
    }
    if chance(u, 1, 8)? {
        fields.push(format!(
            "\"description\": {}",
            if chance(u, 1, 2)? {
                quoted(&name(u)?)
            } else {
                "3".into()
            }
        ));
    }
    Ok(format!("{{{}}}", fields.join(", ")))
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(text) = stack(&mut u) else { return };
    if let Ok(stack) = multifilm::json::stack_from_str(&text, Some(csv_dir())) {
        invariants::loaded_stack(&stack);
    }
});
