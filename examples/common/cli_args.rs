//! Command-line parsing shared by the examples `eval` and `plot`: option values, the one
//! positional stack file, and lists of numbers (an inclusive range `START:STOP:STEP` or a
//! comma-separated list). Included with `#[path = "common/cli_args.rs"]` by each example (and so
//! by the tests that include those examples).

use std::path::PathBuf;

/// The next argument from `args` as the value of option `name`.
///
/// # Errors
/// `name needs a value` when there is none.
pub fn option_value<'a>(
    args: &mut impl Iterator<Item = &'a String>,
    name: &str,
) -> Result<String, String> {
    args.next()
        .cloned()
        .ok_or_else(|| format!("{name} needs a value"))
}

/// Takes the positional argument `arg` as the stack file into `stack`.
///
/// # Errors
/// `unexpected extra argument` when a stack file was already given.
pub fn set_stack_file(stack: &mut Option<PathBuf>, arg: &str) -> Result<(), String> {
    if stack.is_some() {
        return Err(format!(
            "unexpected extra argument '{arg}' (one stack file only)"
        ));
    }
    *stack = Some(PathBuf::from(arg));
    Ok(())
}

/// The most points a range may expand to.
pub const MAX_POINTS: usize = 10_000_000;

/// Parses `text`, the value of option `name`, as `START:STOP:STEP` (inclusive; STOP is kept when
/// it lies within 1e-9 steps of the grid, so `0:1:0.1` ends at 1) or as a comma-separated list
/// (`450,550,650`; spaces around entries are allowed).
///
/// # Errors
/// A message starting with `name` for: an empty value or list entry, an entry that is not a
/// finite number, a range without exactly three parts, STEP ≤ 0, STOP < START, or a range of
/// more than [`MAX_POINTS`] points.
pub fn parse_list(text: &str, name: &str) -> Result<Vec<f64>, String> {
    let number = |s: &str| {
        let s = s.trim();
        if s.is_empty() {
            return Err(format!("{name}: empty entry in '{text}'"));
        }
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{name}: '{s}' is not a finite number"))
    };
    if text.trim().is_empty() {
        return Err(format!(
            "{name}: empty value (expected START:STOP:STEP or a comma list)"
        ));
    }
    if !text.contains(':') {
        return text.split(',').map(number).collect();
    }
    let parts: Vec<&str> = text.split(':').collect();
    let [start, stop, step] = parts[..] else {
        return Err(format!(
            "{name}: expected START:STOP:STEP, found '{text}' ({} parts)",
            parts.len()
        ));
    };
    let (start, stop, step) = (number(start)?, number(stop)?, number(step)?);
    if step <= 0.0 {
        return Err(format!("{name}: need STEP > 0 in '{text}'"));
    }
    if stop < start {
        return Err(format!("{name}: need STOP >= START in '{text}'"));
    }
    // In f64 first: (STOP − START)/STEP may be far beyond usize, or infinite (never NaN: both
    // ends are finite and STEP > 0).
    let intervals = ((stop - start) / step + 1e-9).floor();
    if intervals >= MAX_POINTS as f64 {
        return Err(format!(
            "{name}: '{text}' has too many points (more than {MAX_POINTS})"
        ));
    }
    let count = intervals as usize + 1;
    Ok((0..count).map(|i| start + step * i as f64).collect())
}

/// [`parse_list`] for vacuum wavelengths in nm: every value must also be > 0.
///
/// # Errors
/// As [`parse_list`], and `name: W nm must be > 0` for the first value ≤ 0.
pub fn parse_wavelengths_nm(text: &str, name: &str) -> Result<Vec<f64>, String> {
    let wavelengths = parse_list(text, name)?;
    if let Some(w) = wavelengths.iter().find(|w| **w <= 0.0) {
        return Err(format!("{name}: {w} nm must be > 0"));
    }
    Ok(wavelengths)
}
