//! `maglev place`: PI state feedback by pole placement (seed 002).

use super::CmdResult;
use crate::files::load_params;
use crate::output::{num, print, Format, Table};
use maglev_control::place::{self, PiGains};
use maglev_model::ball_rig::BallRigModel;
use maglev_model::point::PointModel;
use maglev_model::{BallRigParams, PointParams};
use nalgebra::{Complex, Matrix3, Vector3};
use std::path::PathBuf;
use std::process::ExitCode;

/// Place the poles of a single-point plant plus an integrator and print the
/// PI state-feedback gains `u = K x + K_s ∫(x₁ − r) dt`.
///
/// The default reproduces seed 002: the ball rig at the equilibrium mass
/// k_i i0 / (2 g), poles −15, −110±110j, −200.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Which single-point plant the parameter file describes.
    #[arg(long, value_enum, default_value_t = Plant::BallRig)]
    pub plant: Plant,
    /// Parameter file [default: assets/params/ball-rig.toml or
    /// assets/params/nudt-point.toml, per --plant].
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// The four closed-loop poles, comma-separated; complex ones as a+bj,
    /// in conjugate pairs.
    #[arg(
        long,
        default_value = "-15,-110+110j,-110-110j,-200",
        allow_hyphen_values = true
    )]
    pub poles: String,
    /// Ball rig only: use the mass the seed prints (0.629 kg) instead of the
    /// equilibrium mass, to see why it is corrected.
    #[arg(long)]
    pub printed_mass: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
}

/// A single-point plant `place` can work on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Plant {
    /// Seed 002's ball rig, state [Δx, Δẋ, Δẍ].
    BallRig,
    /// Seed 000's suspension point (inferred plant), state [Δz, Δż, Δi].
    Point,
}

#[derive(Debug, serde::Serialize)]
struct Placement {
    plant: String,
    mass: f64,
    a: Matrix3<f64>,
    b: Vector3<f64>,
    gains: PiGains,
    poles: Vec<[f64; 2]>,
    note: Option<String>,
}

pub fn run(args: Args) -> CmdResult {
    let poles = parse_poles(&args.poles)?;
    let (name, mass, a, b, note) = plant(&args)?;
    let gains = place::place_pi(&a, &b, &poles)?;
    let mut achieved: Vec<Complex<f64>> = gains
        .closed_loop(&a, &b)
        .complex_eigenvalues()
        .iter()
        .copied()
        .collect();
    achieved.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));

    let mut table = Table::new(&["gain", "value"]);
    for (k, g) in gains.k.iter().enumerate() {
        table.push(vec![format!("K{}", k + 1), num(*g, 6)]);
    }
    table.push(vec!["K_s".into(), num(gains.k_s, 6)]);
    let result = Placement {
        plant: name.clone(),
        mass,
        a,
        b,
        gains,
        poles: achieved.iter().map(|p| [p.re, p.im]).collect(),
        note: note.clone(),
    };
    if args.format == Format::Table {
        println!("{name}, m = {mass:.5} kg");
        println!("A ={a:.6}B ={b:.6}");
    }
    print(args.format, &result, &table)?;
    if args.format == Format::Table {
        let shown: Vec<String> = achieved
            .iter()
            .map(|p| format!("{:.3}{:+.3}j", p.re, p.im))
            .collect();
        println!("\nclosed-loop poles: {}", shown.join(", "));
        if let Some(note) = note {
            println!("{note}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

type PlantData = (String, f64, Matrix3<f64>, Vector3<f64>, Option<String>);

fn plant(args: &Args) -> Result<PlantData, Box<dyn std::error::Error>> {
    match args.plant {
        Plant::BallRig => {
            let p = load_params::<BallRigParams>(args.params.as_deref())?;
            let mass = if args.printed_mass {
                p.printed_mass
            } else {
                p.equilibrium_mass()
            };
            let model = BallRigModel::new(&p, mass);
            let note = format!(
                "mass correction: the seed prints m = {} kg; the equilibrium m g = k_i i0 / 2 gives \
                 {:.5} kg ({}). The seed's printed gains fit m = 0.2176 kg to 4 digits (g = 9.79); \
                 with g = 9.81 they agree within 0.15 %.",
                p.printed_mass,
                p.equilibrium_mass(),
                if args.printed_mass { "not used: --printed-mass" } else { "used" }
            );
            Ok((p.name, mass, model.a, model.b, Some(note)))
        }
        Plant::Point => {
            let p = load_params::<PointParams>(args.params.as_deref())?;
            let model = PointModel::new(&p);
            let (a, b) = model.linearize();
            Ok((p.name.clone(), p.mass, a, b, None))
        }
    }
}

/// Parses `-15,-110+110j,-110-110j,-200`.
fn parse_poles(text: &str) -> Result<[Complex<f64>; 4], String> {
    let poles: Vec<Complex<f64>> = text
        .split(',')
        .map(|p| {
            parse_complex(p.trim())
                .ok_or_else(|| format!("--poles: `{p}` is not a number like -15 or -110+110j"))
        })
        .collect::<Result<_, _>>()?;
    poles.try_into().map_err(|p: Vec<_>| {
        format!(
            "--poles: need 4 poles (3 states + integrator), got {}",
            p.len()
        )
    })
}

fn parse_complex(s: &str) -> Option<Complex<f64>> {
    let Some(body) = s.strip_suffix(['j', 'i']) else {
        return s.parse().ok().map(|re| Complex::new(re, 0.0));
    };
    // The sign that separates real and imaginary parts is the last one not
    // at the start and not after an exponent's `e`.
    let split = body
        .char_indices()
        .filter(|&(k, c)| k > 0 && (c == '+' || c == '-') && !body[..k].ends_with(['e', 'E']))
        .map(|(k, _)| k)
        .next_back();
    match split {
        Some(k) => Some(Complex::new(
            body[..k].parse().ok()?,
            body[k..].parse().ok()?,
        )),
        None => Some(Complex::new(0.0, body.parse().ok()?)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poles_parse() {
        let p = parse_poles("-15,-110+110j,-110-110j,-2e2").unwrap();
        assert_eq!(p[1], Complex::new(-110.0, 110.0));
        assert_eq!(p[2], Complex::new(-110.0, -110.0));
        assert_eq!(p[3], Complex::new(-200.0, 0.0));
        assert!(parse_poles("-15,-3").is_err());
        assert!(parse_poles("-15,x,1,2").is_err());
    }
}
