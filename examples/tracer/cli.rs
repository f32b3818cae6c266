//! Command-line options of the tracer.

use crate::optics::Evaluation;
use crate::scene::{Figure, Teapot};

/// The usage text printed by `--help`.
pub const USAGE: &str = "\
tracer: render the multilayer-film scenes of Hirayama et al. (Eurographics 2000), Figs. 8 and 9

USAGE:
    cargo run --release --example tracer -- [OPTIONS]

OPTIONS:
    --scene fig8|fig9   fig8: 3x3 panels of coated (left) and bare (right) spheres, rows Si / Al / Al,
                        columns sigma0 = 0, 25, 50 nm (tau = 300 nm); fig9: the Table 1 objects
                        (teapot stand-in, cylinder, sphere)                          [default: fig9]
    --panel a..i        fig8 only: render just that panel over the whole image
    --rough             fig9 only: rough substrates, sigma0 = 50 nm, tau = 300 nm (Eq. 8)
                        instead of ideally smooth ones (Eq. 7)
    --width W           image width in pixels                                        [default: 800]
    --height H          image height in pixels                                       [default: 533]
    --spp N             samples per pixel; a square number gives an n x n grid       [default: 4]
    --teapot newell|standin
                        fig9: the Newell teapot (32 Bezier patches) or the stand-in of earlier
                        versions (ellipsoid, sphere, cylinder; for --compare with old renders)
                                                                             [default: newell]
    --direct            evaluate the crate at every hit instead of interpolating tables
    --threads N         worker threads                                 [default: all cores]
    --out FILE.png      output PNG                         [default: target/<scene>.png]
    --compare FILE.png  print the CIEDE2000 difference between this render and FILE.png
    --stats             print the CIELAB chroma of every coated and bare object (Markdown)
    --help              print this text
";

/// Parsed options.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    pub figure: Figure,
    pub rough: bool,
    pub teapot: Teapot,
    pub panel: Option<usize>,
    pub width: usize,
    pub height: usize,
    pub spp: usize,
    pub evaluation: Evaluation,
    pub threads: Option<usize>,
    pub out: String,
    pub stats: bool,
    pub compare: Option<String>,
    pub help: bool,
}

fn number(flag: &str, value: Option<&String>, max: usize) -> Result<usize, String> {
    let value = value.ok_or_else(|| format!("{flag} needs a value"))?;
    let n: usize = value
        .parse()
        .map_err(|_| format!("{flag} expects a positive whole number, got '{value}'"))?;
    if n == 0 || n > max {
        return Err(format!("{flag} must be between 1 and {max}, got {n}"));
    }
    Ok(n)
}

/// Parses the arguments after the program name.
///
/// # Errors
/// A message naming the offending argument.
pub fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        figure: Figure::Fig9,
        rough: false,
        teapot: Teapot::Newell,
        panel: None,
        width: 800,
        height: 533,
        spp: 4,
        evaluation: Evaluation::Table,
        threads: None,
        out: String::new(),
        stats: false,
        compare: None,
        help: false,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--scene" => {
                o.figure = match it.next().map(String::as_str) {
                    Some("fig8") => Figure::Fig8,
                    Some("fig9") => Figure::Fig9,
                    Some(other) => {
                        return Err(format!("--scene expects fig8 or fig9, got '{other}'"));
                    }
                    None => return Err("--scene needs a value (fig8 or fig9)".into()),
                }
            }
            "--rough" => o.rough = true,
            "--teapot" => {
                o.teapot = match it.next().map(String::as_str) {
                    Some("newell") => Teapot::Newell,
                    Some("standin") => Teapot::StandIn,
                    Some(other) => {
                        return Err(format!("--teapot expects newell or standin, got '{other}'"));
                    }
                    None => return Err("--teapot needs a value (newell or standin)".into()),
                }
            }
            "--panel" => {
                let v = it
                    .next()
                    .ok_or_else(|| "--panel needs a letter a..i".to_string())?;
                let b = v.as_bytes();
                if b.len() != 1 || !(b'a'..=b'i').contains(&b[0]) {
                    return Err(format!("--panel expects a letter a..i, got '{v}'"));
                }
                o.panel = Some((b[0] - b'a') as usize);
            }
            "--width" => o.width = number("--width", it.next(), 16384)?,
            "--height" => o.height = number("--height", it.next(), 16384)?,
            "--spp" => o.spp = number("--spp", it.next(), 4096)?,
            "--threads" => o.threads = Some(number("--threads", it.next(), 1024)?),
            "--direct" => o.evaluation = Evaluation::Direct,
            "--stats" => o.stats = true,
            "--compare" => {
                let f = it
                    .next()
                    .filter(|f| !f.is_empty())
                    .ok_or_else(|| "--compare needs a file name".to_string())?;
                o.compare = Some(f.clone());
            }
            "--out" => {
                o.out = it
                    .next()
                    .ok_or_else(|| "--out needs a file name".to_string())?
                    .clone();
                if o.panel.is_some() && o.figure != Figure::Fig8 {
                    return Err("--panel applies to --scene fig8 only".into());
                }
                if o.out.is_empty() {
                    return Err("--out needs a file name".into());
                }
            }
            "--help" | "-h" => o.help = true,
            other => return Err(format!("unknown argument '{other}' (see --help)")),
        }
    }
    if o.rough && o.figure == Figure::Fig8 {
        return Err(
            "--rough applies to fig9 only (fig8 shows sigma0 = 0, 25, 50 nm side by side)".into(),
        );
    }
    if o.panel.is_some() && o.figure != Figure::Fig8 {
        return Err("--panel applies to --scene fig8 only".into());
    }
    if o.out.is_empty() {
        o.out = match (o.figure, o.rough) {
            (Figure::Fig8, _) => "target/fig8.png".into(),
            (Figure::Fig9, false) => "target/fig9-smooth.png".into(),
            (Figure::Fig9, true) => "target/fig9-rough.png".into(),
        };
    }
    Ok(o)
}
