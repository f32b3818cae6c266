//! Structure-aware edits of valid table files of every kind (spectral f32 and f64, uniform and
//! dyadic; colour; band): fields set to absurd values (sizes of 2^40 and 2^64 − 1, negative or
//! fractional counts, "NaN" and "inf" in exact numbers, wrong types), hex digits flipped with or
//! without a recomputed checksum (so that corrupt values also reach the non-finite check),
//! values replaced by NaN/∞/subnormal bit patterns, the text truncated or a byte flipped. Every
//! loader: a clear `Error`, or a table that holds the lookup invariants.
#![no_main]

use std::sync::OnceLock;

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use multifilm_fuzz::chance;
use serde_json::Value;

/// The seed files: the JSON of each table of `tables::tables()`.
fn seeds() -> &'static [Value] {
    static SEEDS: OnceLock<Vec<Value>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let t = multifilm_fuzz::tables::tables();
        [
            t.uniform32.to_json(),
            t.uniform64.to_json(),
            t.dyadic32.to_json(),
            t.dyadic64.to_json(),
            t.theta32.to_json(),
            t.colour.to_json(),
            t.band.to_json(),
        ]
        .iter()
        .map(|s| serde_json::from_str(s).unwrap())
        .collect()
    })
}

/// Paths (object keys, array indices as numbers) to every scalar or array in the file.
fn paths(v: &Value, prefix: &mut Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(prefix.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                prefix.push(Value::String(k.clone()));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate().take(4) {
                prefix.push(Value::from(i));
                paths(x, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    let mut v = v;
    for p in path {
        v = match p {
            Value::String(k) => v.get_mut(k.as_str())?,
            Value::Number(i) => v.get_mut(i.as_u64()? as usize)?,
            _ => return None,
        };
    }
    Some(v)
}

fn absurd(u: &mut Unstructured<'_>) -> Result<Value> {
    Ok(match u.int_in_range(0u8..=14)? {
        0 => Value::from(1u64 << 40),
        1 => Value::from(u64::MAX),
        2 => Value::from(-1),
        3 => Value::from(2.5),
        4 => Value::from("NaN"),
        5 => Value::from("inf"),
        6 => Value::from("-0"),
        7 => Value::from("1e400"),
        8 => Value::Null,
        9 => Value::Array(vec![]),
        10 => Value::from(0),
        11 => Value::from(u.int_in_range(0u64..=70_000)?),
        12 => Value::from(format!("{:?}", f64::from_bits(u.arbitrary()?))),
        13 => Value::from((0..u.int_in_range(0u64..=40)?).collect::<Vec<_>>()),
        _ => Value::from(1),
    })
}

fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Rewrites `values_hex` with one value replaced (by a hostile bit pattern) or one digit
/// flipped, and recomputes the checksum if `resum`.
fn edit_values(u: &mut Unstructured<'_>, v: &mut Value, resum: bool) -> Result<()> {
    let Some(hex) = v
        .get("values_hex")
        .and_then(Value::as_str)
        .map(str::to_string)
    else {
        return Ok(());
    };
    let f64s = v.get("precision").and_then(Value::as_str) == Some("f64");
    let mut bytes: Vec<u8> = (0..hex.len() / 2)
        .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap_or(0))
        .collect();
    let width = if f64s { 8 } else { 4 };
    if bytes.len() < width {
        return Ok(());
    }
    let slot = u.choose_index(bytes.len() / width)? * width;
    if chance(u, 1, 2)? {
        let pattern: [u64; 6] = [
            0x7ff8_0000_0000_0000,
            0x7ff0_0000_0000_0000,
            1,
            0x8000_0000_0000_0000,
            0x7fef_ffff_ffff_ffff,
            u.arbitrary()?,
        ];
        let x = pattern[u.choose_index(pattern.len())?];
        if f64s {
            bytes[slot..slot + 8].copy_from_slice(&x.to_le_bytes());
        } else {
            let x32: [u32; 6] = [
                0x7fc0_0000,
                0x7f80_0000,
                1,
                0x8000_0000,
                0x7f7f_ffff,
                x as u32,
            ];
            bytes[slot..slot + 4].copy_from_slice(&x32[u.choose_index(6)?].to_le_bytes());
        }
    } else {
        let bit = u.int_in_range(0u8..=7)?;
        bytes[slot] ^= 1 << bit;
    }
    let text: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    v["values_hex"] = Value::from(text);
    if resum {
        v["checksum_fnv1a64"] = Value::from(format!("{:016x}", fnv1a64(&bytes)));
    }
    Ok(())
}

fn run(data: &[u8]) -> Result<()> {
    let mut u = Unstructured::new(data);
    let seeds = seeds();
    let mut v = seeds[u.choose_index(seeds.len())?].clone();
    let mut all = Vec::new();
    paths(&v, &mut Vec::new(), &mut all);
    for _ in 0..u.int_in_range(0usize..=3)? {
        match u.int_in_range(0u8..=4)? {
            0 | 1 => {
                let path = &all[u.choose_index(all.len())?];
                let value = absurd(&mut u)?;
                if let Some(slot) = at(&mut v, path) {
                    *slot = value;
                }
            }
            2 => edit_values(&mut u, &mut v, true)?,
            3 => edit_values(&mut u, &mut v, false)?,
            _ => {
                let path = &all[u.choose_index(all.len())?];
                if let (Some((Value::String(last), parent)), true) =
                    (path.split_last(), chance(&mut u, 1, 2)?)
                    && let Some(Value::Object(m)) = at(&mut v, parent)
                {
                    m.remove(last);
                }
            }
        }
    }
    let mut text = v.to_string();
    match u.int_in_range(0u8..=5)? {
        0 => text.truncate(u.choose_index(text.len().max(1))?),
        1 => {
            let mut bytes = text.into_bytes();
            let i = u.choose_index(bytes.len())?;
            bytes[i] ^= 1 << u.int_in_range(0u8..=6)?;
            text = String::from_utf8_lossy(&bytes).into_owned();
        }
        _ => {}
    }
    if std::env::var_os("MULTIFILM_FUZZ_DUMP").is_some() {
        eprintln!("{text}");
    }
    multifilm_fuzz::tables::load_all(&text);
    Ok(())
}

fuzz_target!(|data: &[u8]| {
    let _ = run(data);
});
