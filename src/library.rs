//! The built-in library of named materials, and parsing of user n,k tables.

use crate::error::{Error, Result};
use crate::material::{Material, NkTable};

/// A library material by name (case-insensitive).
///
/// # Errors
/// [`Error::UnknownMaterial`] with the closest names.
pub fn material(name: &str) -> Result<Material> {
    match name.to_ascii_lowercase().as_str() {
        "air" | "vacuum" => Ok(Material::constant(1.0, 0.0)?.with_name(name.to_string())),
        _ => Err(Error::UnknownMaterial {
            name: name.to_string(),
            suggestions: vec!["air".into(), "vacuum".into()],
        }),
    }
}

/// Parses a CSV n,k table with the header `wavelength_nm,n,k`.
///
/// # Errors
/// [`Error::Parse`] naming the line for a bad header or row; the validation errors of
/// [`NkTable::from_rows`].
pub fn parse_nk_csv(what: &str, text: &str) -> Result<NkTable> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    match lines.next() {
        Some((_, header)) if header.trim().replace(' ', "") == "wavelength_nm,n,k" => {}
        Some((i, header)) => {
            return Err(Error::Parse {
                message: format!(
                    "{what}: line {}: expected the header 'wavelength_nm,n,k', found '{}'",
                    i + 1,
                    header.trim()
                ),
            });
        }
        None => {
            return Err(Error::EmptyTable {
                what: what.to_string(),
                points: 0,
            });
        }
    }
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 3 {
            return Err(Error::Parse {
                message: format!(
                    "{what}: line {}: expected 3 comma-separated numbers, found {}",
                    i + 1,
                    fields.len()
                ),
            });
        }
        let mut row = [0.0; 3];
        for (slot, field) in row.iter_mut().zip(&fields) {
            *slot = field.parse::<f64>().map_err(|_| Error::Parse {
                message: format!("{what}: line {}: '{field}' is not a number", i + 1),
            })?;
        }
        rows.push(row);
    }
    NkTable::from_rows(what, &rows)
}
