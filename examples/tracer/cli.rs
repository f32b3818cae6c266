//! Command-line options of the tracer.

use crate::scene::{Evaluation, Figure, Model, Teapot};

/// The usage text printed by `--help`.
pub const USAGE: &str = "\
tracer: render the multilayer-film scenes of Hirayama et al. (Eurographics 2000), Figs. 8 and 9

USAGE:
    cargo run --release --example tracer -- [OPTIONS]

OPTIONS:
    --scene fig8|fig9|furnace|bubble
                        fig8: 3x3 panels of coated (left) and bare (right) spheres, rows Si / Al /
                        Al, columns sigma0 = 0, 25, 50 nm (tau = 300 nm); fig9: the Table 1
                        objects (Newell teapot, cylinder, sphere); furnace: one sphere with the
                        --stack film in a white environment of radiance 1, no lamps (implies
                        --path); bubble: a soap bubble whose water film thins from 1000 nm at
                        the bottom to 100 nm at the top, beside the Table 1 sphere [default: fig9]
    --path              unbiased path tracing (BSDF sampling, next-event estimation to the
                        lamps with multiple importance sampling, Russian roulette, 4 hero
                        wavelengths per path) instead of the paper's Whitted-style model
    --stack FILE.json   furnace: the film (a JSON stack file; needs --features serde)
    --model smooth|he-torrance|microfacet:ALPHA
                        furnace: the BSDF of the film (he-torrance needs a rough stack)
                                                                            [default: smooth]
    --panel a..i        fig8 only: render just that panel over the whole image
    --rough             fig9 only: rough substrates, sigma0 = 50 nm, tau = 300 nm (Eq. 8)
                        instead of ideally smooth ones (Eq. 7)
    --width W           image width in pixels                                        [default: 800]
    --height H          image height in pixels                                       [default: 533]
    --spp N             samples per pixel; a square number gives an n x n grid (Whitted)
                                                          [default: 4; with --path 64]
    --teapot newell|standin
                        fig9: the Newell teapot (32 Bezier patches) or the stand-in of earlier
                        versions (ellipsoid, sphere, cylinder; for --compare with old renders)
                                                                             [default: newell]
    --direct            evaluate the crate at every hit instead of interpolating tables
    --threads N         worker threads                                 [default: all cores]
    --out FILE.png      output PNG                         [default: target/<scene>.png]
    --compare FILE.png  print the CIEDE2000 difference between this render and FILE.png
    --stats             print the CIELAB chroma of every coated and bare object (Markdown);
                        furnace: then, last, one JSON line {\"furnace_mean\", \"furnace_max\",
                        \"stderr\", \"pixels\"}: the luminance of the pixels whose every sample hits
                        the sphere, relative to the environment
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
    pub path: bool,
    pub stack: Option<String>,
    pub model: Model,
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
        spp: 0,
        path: false,
        stack: None,
        model: Model::Smooth,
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
                    Some("furnace") => Figure::Furnace,
                    Some("bubble") => Figure::Bubble,
                    Some(other) => {
                        return Err(format!(
                            "--scene expects fig8, fig9, furnace or bubble, got '{other}'"
                        ));
                    }
                    None => {
                        return Err("--scene needs a value (fig8, fig9, furnace, bubble)".into());
                    }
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
            "--path" => o.path = true,
            "--stack" => {
                let f = it
                    .next()
                    .filter(|f| !f.is_empty())
                    .ok_or_else(|| "--stack needs a file name".to_string())?;
                o.stack = Some(f.clone());
            }
            "--model" => {
                let v = it
                    .next()
                    .ok_or_else(|| "--model needs a value".to_string())?;
                o.model = model(v)?;
            }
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
    if o.figure == Figure::Furnace {
        o.path = true;
        if o.stack.is_none() {
            return Err("--scene furnace needs --stack FILE.json".into());
        }
    } else if o.stack.is_some() || o.model != Model::Smooth {
        return Err("--stack and --model apply to --scene furnace only".into());
    }
    if o.spp == 0 {
        o.spp = if o.path { 64 } else { 4 };
    }
    if o.out.is_empty() {
        let name = match (o.figure, o.rough) {
            (Figure::Fig8, _) => "fig8",
            (Figure::Fig9, false) => "fig9-smooth",
            (Figure::Fig9, true) => "fig9-rough",
            (Figure::Furnace, _) => "furnace",
            (Figure::Bubble, _) => "bubble",
        };
        let mode = if o.path && o.figure != Figure::Furnace {
            "-path"
        } else {
            ""
        };
        o.out = format!("target/{name}{mode}.png");
    }
    Ok(o)
}

/// `smooth`, `he-torrance` or `microfacet:ALPHA` (0 < α ≤ 1).
fn model(v: &str) -> Result<Model, String> {
    match v {
        "smooth" => Ok(Model::Smooth),
        "he-torrance" => Ok(Model::HeTorrance),
        _ => {
            let alpha = v
                .strip_prefix("microfacet:")
                .ok_or_else(|| {
                    format!("--model expects smooth, he-torrance or microfacet:ALPHA, got '{v}'")
                })?
                .parse::<f64>()
                .map_err(|_| format!("--model microfacet:ALPHA needs a number, got '{v}'"))?;
            if !(alpha > 0.0 && alpha <= 1.0) {
                return Err(format!(
                    "--model microfacet:ALPHA needs 0 < ALPHA <= 1, got {alpha}"
                ));
            }
            Ok(Model::Microfacet(alpha))
        }
    }
}

impl Options {
    /// The scene setup of these options (the furnace's stack as given).
    pub fn setup(&self, stack: Option<multifilm::Stack>) -> crate::scene::Setup {
        crate::scene::Setup {
            rough: self.rough,
            panel: self.panel,
            evaluation: self.evaluation,
            // The Whitted mode's bins span 380–780 nm (where the lamps emit).
            range_nm: if self.path {
                crate::path::RANGE_NM
            } else {
                (crate::spectrum::FIRST_NM, crate::spectrum::LAST_NM)
            },
            teapot: self.teapot,
            stack,
            model: self.model,
            ..crate::scene::Setup::new(self.figure, self.width, self.height)
        }
    }
}
