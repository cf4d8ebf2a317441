//! `hydro-fit <kind> [flags] FILE.csv -o OUT.json` and `hydro-fit merge A.json B.json -o DB.json`.
//!
//! Flags are SI, except `--frequency` in Hz and `--theta0` in deg. Next to OUT.json the
//! fit writes OUT.txt (report) and OUT.svg (data and fitted curves). Nothing is written
//! when the input is bad.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};
use hydro_fit::kinds::{columns, Conditions};
use hydro_fit::{database, report, run, HydroDatabase, Table};

#[derive(Parser)]
#[command(
    name = "hydro-fit",
    about = "Identify hydrodynamic coefficients from CFD or tow-tank tables"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Args, Clone)]
struct FitArgs {
    /// Input table (CSV with a header row).
    file: PathBuf,
    /// Output database (JSON); the report and plot go next to it (.txt, .svg).
    #[arg(short, long)]
    output: PathBuf,
    /// Water density, kg/m³.
    #[arg(long, default_value_t = 1000.0)]
    rho: f64,
    /// Reference length L (α sweep: the moment length l), m.
    #[arg(long)]
    length: f64,
    /// Reference (forward) speed U, m/s.
    #[arg(long)]
    speed: Option<f64>,
    /// Reference area S (α sweep), m².
    #[arg(long)]
    area: Option<f64>,
    /// PMM heave amplitude a, m.
    #[arg(long)]
    amplitude: Option<f64>,
    /// PMM pitch amplitude θ0, deg.
    #[arg(long)]
    theta0: Option<f64>,
    /// PMM frequency f, Hz.
    #[arg(long)]
    frequency: Option<f64>,
    /// Straight-line model: quadratic (X_u u + X_uu u|u|) or linear (X_0 + X_u u).
    #[arg(long)]
    model: Option<String>,
    /// PMM: also write the acceleration derivative (Z_wdot or M_qdot) to fmu_parameters,
    /// so that the FMU's added mass uses it.
    #[arg(long)]
    apply: bool,
}

#[derive(Subcommand)]
enum Cmd {
    /// α sweep at fixed speed: alpha_deg,drag_N,lift_N,moment_Nm → C_Q0 … C_Ma (the FMU's).
    Alpha(FitArgs),
    /// Straight-line speed sweep: u_mps,X_N.
    Straight(FitArgs),
    /// Vertical-flow sweep: w_mps,Z_N[,X_N,M_Nm].
    Vertical(FitArgs),
    /// Oblique tow (drift sweep): beta_deg,X_N,Y_N[,K_Nm,N_Nm].
    Drift(FitArgs),
    /// PMM pure heave: t_s,Z_N,M_Nm with --speed --amplitude --frequency.
    PmmHeave(FitArgs),
    /// PMM pure pitch: t_s,Z_N,M_Nm with --speed --theta0 --frequency.
    PmmPitch(FitArgs),
    /// Merge databases into one (later files' FMU parameters win).
    Merge {
        inputs: Vec<PathBuf>,
        #[arg(short, long)]
        output: PathBuf,
    },
}

/// Write all files or none: each goes to a temporary name first.
fn write_all(files: &[(PathBuf, String)]) -> Result<(), String> {
    let mut done = Vec::new();
    for (path, text) in files {
        let mut tmp = path.clone().into_os_string();
        tmp.push(".part");
        let tmp = PathBuf::from(tmp);
        if let Err(e) = std::fs::write(&tmp, text) {
            for t in &done {
                let _ = std::fs::remove_file(t);
            }
            return Err(format!("{}: {e}", tmp.display()));
        }
        done.push(tmp);
    }
    for ((path, _), tmp) in files.iter().zip(&done) {
        std::fs::rename(tmp, path).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn fit(kind: &str, a: FitArgs) -> Result<(), String> {
    let (req, opt) = columns(kind).ok_or_else(|| format!("unknown kind {kind}"))?;
    let table = Table::read(&a.file, req, opt).map_err(|e| e.to_string())?;
    let cond = Conditions {
        rho: a.rho,
        length: a.length,
        speed: a.speed,
        area: a.area,
        amplitude: a.amplitude,
        theta0_deg: a.theta0,
        frequency_hz: a.frequency,
        model: a.model,
        apply: a.apply,
    };
    let outcome = run(kind, &table, &cond).map_err(|e| e.to_string())?;
    let db = database(&outcome);
    let json = serde_json::to_string_pretty(&db).map_err(|e| e.to_string())?;
    let text = report::text(&outcome.fit);
    let svg = report::svg(
        &outcome.panels,
        &format!("hydro-fit {kind}: {}", a.file.display()),
    );
    write_all(&[
        (a.output.clone(), json + "\n"),
        (a.output.with_extension("txt"), text.clone()),
        (a.output.with_extension("svg"), svg),
    ])?;
    print!("{text}");
    for w in &outcome.fit.warnings {
        eprintln!("hydro-fit: warning: {w}");
    }
    println!("wrote {}", a.output.display());
    Ok(())
}

fn merge(inputs: &[PathBuf], output: &Path) -> Result<(), String> {
    if inputs.is_empty() {
        return Err("merge: give at least one database".into());
    }
    let mut db = HydroDatabase::new();
    for p in inputs {
        let text = std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?;
        db.merge(HydroDatabase::from_json(&text).map_err(|e| format!("{}: {e}", p.display()))?);
    }
    let json = serde_json::to_string_pretty(&db).map_err(|e| e.to_string())?;
    write_all(&[(output.to_path_buf(), json + "\n")])?;
    println!(
        "merged {} databases ({} fits) into {}",
        inputs.len(),
        db.fits.len(),
        output.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Alpha(a) => fit("alpha", a),
        Cmd::Straight(a) => fit("straight", a),
        Cmd::Vertical(a) => fit("vertical", a),
        Cmd::Drift(a) => fit("drift", a),
        Cmd::PmmHeave(a) => fit("pmm-heave", a),
        Cmd::PmmPitch(a) => fit("pmm-pitch", a),
        Cmd::Merge { inputs, output } => merge(&inputs, &output),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hydro-fit: {e}");
            ExitCode::FAILURE
        }
    }
}
