//! Replays the paper's separation study natively (Chen et al. 2024, §4.1) and prints
//! the results beside its Table 5 and the trends of its Figs. 12–13.
//!
//! ```text
//! cargo run --release --bin paper-study -- [--csv-dir DIR] [--json FILE] [--sample-dt S] [--after-exit S]
//! ```

use std::fs;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use uuv_tmv::physics::scenario::{run, Scenario, ScenarioResult};
use uuv_tmv::physics::{MassRatioCase, Report};

#[derive(Parser, Debug)]
#[command(about = "Replay the paper's UUV–TMV separation study (mass-ratio and depth series)")]
struct Args {
    /// Write one CSV time series per case into this directory.
    #[arg(long)]
    csv_dir: Option<PathBuf>,
    /// Write the metrics and final outputs of every case as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Output sampling interval (also the advance chunk), s.
    #[arg(long, default_value_t = 1e-3)]
    sample_dt: f64,
    /// Keep integrating this long after the exit (the paper: 0.3 s); a longer run
    /// follows the free TMV to the surface.
    #[arg(long, default_value_t = 0.3)]
    after_exit: f64,
}

const CASES: [(MassRatioCase, f64); 5] = [
    (MassRatioCase::K300, 10.0),
    (MassRatioCase::K50, 10.0),
    (MassRatioCase::K5, 10.0),
    (MassRatioCase::K5, 20.0),
    (MassRatioCase::K5, 30.0),
];

fn write_csv(path: &PathBuf, samples: &[Report]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(fs::File::create(path)?);
    writeln!(
        f,
        "t_s,x_u_m,y_u_m,eta_deg,vx_u_mps,vy_u_mps,etad_degps,alpha_deg,s_m,sd_mps,x_t_m,y_t_m,vx_t_mps,vy_t_mps,Fu_xB_N,Fu_yB_N,Mu_Nm,Ft_xC_N,Ft_yC_N,Mt_Nm,f_sep_N,phase"
    )?;
    for o in samples {
        let (s, sd) = o.slide;
        writeln!(
            f,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            o.time,
            o.uuv.position[0],
            o.uuv.position[1],
            o.uuv.pitch.to_degrees(),
            o.uuv.velocity[0],
            o.uuv.velocity[1],
            o.uuv.pitch_rate.to_degrees(),
            o.alpha.to_degrees(),
            s,
            sd,
            o.tmv.position[0],
            o.tmv.position[1],
            o.tmv.velocity[0],
            o.tmv.velocity[1],
            o.uuv_force_b[0],
            o.uuv_force_b[1],
            o.uuv_moment,
            o.tmv_force_c[0],
            o.tmv_force_c[1],
            o.tmv_moment,
            o.inputs.f_sep,
            o.phase as i32
        )?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    let mut results: Vec<(MassRatioCase, f64, ScenarioResult)> = Vec::new();
    for (case, depth) in CASES {
        let mut sc = Scenario::paper(case, depth);
        sc.sample_dt = args.sample_dt;
        sc.after_exit = args.after_exit;
        match run(&sc) {
            Ok(r) => results.push((case, depth, r)),
            Err(e) => {
                eprintln!("paper-study: k_m = {}, {depth} m: {e}", case.label());
                return ExitCode::FAILURE;
            }
        }
    }
    println!("UUV–TMV separation, paper's study (Chen et al. 2024 §4.1): 0.3 s trimmed cruise, 0.06 s pulse,");
    println!(
        "coast to exit, {} s after. Trim computed by the model (not copied from Table 3).\n",
        args.after_exit
    );
    println!(
        "{:>5} {:>6} {:>9} {:>11} {:>10} {:>9} {:>8} {:>8} {:>10} {:>9} {:>9}",
        "k_m",
        "depth",
        "T_trim",
        "M_elev_trim",
        "Δη [°]",
        "v_s",
        "|v_t| exit",
        "t_L [s]",
        "min η̇ [°/s]",
        "impulse [N s]",
        "t_broach"
    );
    for (case, depth, r) in &results {
        let m = r.final_plant.metrics();
        println!(
            "{:>5} {:>5.0}m {:>9.4} {:>11.4} {:>10.4} {:>9.4} {:>8.4} {:>8.4} {:>10.4} {:>9.2} {:>9.3}",
            case.label(),
            depth,
            r.trim.thrust,
            r.trim.elevator_moment,
            m.d_eta.to_degrees(),
            m.v_s,
            m.tmv_speed_exit,
            m.t_L,
            r.min_pitch_rate.to_degrees(),
            m.impulse,
            m.t_broach
        );
    }
    let get = |c: MassRatioCase, d: f64| {
        results
            .iter()
            .find(|(cc, dd, _)| *cc == c && *dd == d)
            .map(|(_, _, r)| r)
            .expect("every case ran")
    };
    let r5 = get(MassRatioCase::K5, 10.0);
    let m5 = r5.final_plant.metrics();
    println!("\nTable 5 (k_m = 5, 10 m)     paper     model    diff");
    let row = |name: &str, paper: f64, model: f64| {
        println!(
            "  {name:<24} {paper:>7.3} {model:>9.4} {:>+7.2} %",
            100.0 * (model - paper) / paper.abs()
        );
    };
    let t5 = uuv_tmv::physics::paper::data().table5;
    row("Δη [°] (a decrease)", t5.d_eta_deg, m5.d_eta.to_degrees());
    row("v_s [m/s]", t5.v_s, m5.v_s);
    row("t_L [s]", t5.t_L, m5.t_L);
    row(
        "min pitch rate [°/s]",
        t5.min_pitch_rate_degps,
        r5.min_pitch_rate.to_degrees(),
    );
    println!("  (Δη, v_s, t_L were used to calibrate the assumed geometry and C_M; the pitch rate is a prediction.)");

    let r300 = get(MassRatioCase::K300, 10.0).final_plant.metrics().d_eta;
    let r50 = get(MassRatioCase::K50, 10.0).final_plant.metrics().d_eta;
    println!("\nFig. 12 (mass ratio, 10 m): |Δη| and t_L fall as k_m rises");
    println!(
        "  Δη(k5)/Δη(k300) = {:.2}, Δη(k5)/Δη(k50) = {:.2}   (paper's text: 9.54 and 8.29, attribution ambiguous)",
        m5.d_eta / r300,
        m5.d_eta / r50
    );
    println!("\nFig. 13 (k_m = 5, change from 10 m): |Δη| and t_L rise, v_s falls with depth");
    for depth in [20.0, 30.0] {
        let m = get(MassRatioCase::K5, depth).final_plant.metrics();
        println!(
            "  {depth:.0} m: Δη {:+.2} %, t_L {:+.2} %, v_s {:+.2} %",
            100.0 * (m.d_eta.abs() - m5.d_eta.abs()) / m5.d_eta.abs(),
            100.0 * (m.t_L - m5.t_L) / m5.t_L,
            100.0 * (m.v_s - m5.v_s) / m5.v_s
        );
    }
    if let Some(dir) = &args.csv_dir {
        if let Err(e) = fs::create_dir_all(dir) {
            eprintln!("paper-study: {}: {e}", dir.display());
            return ExitCode::FAILURE;
        }
        for (case, depth, r) in &results {
            let path = dir.join(format!("km{}_{}m.csv", case.label(), *depth as u32));
            if let Err(e) = write_csv(&path, &r.samples) {
                eprintln!("paper-study: {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
        }
        println!("\nwrote CSV time series to {}", dir.display());
    }
    if let Some(path) = &args.json {
        let entries: Vec<_> = results
            .iter()
            .map(|(case, depth, r)| {
                serde_json::json!({
                    "k_m": case.label(),
                    "depth_m": depth,
                    "trim": {"T": r.trim.thrust, "M_elev": r.trim.elevator_moment, "residual": r.trim.vertical_residual},
                    "metrics": r.final_plant.metrics(),
                    "min_pitch_rate": r.min_pitch_rate,
                    "final": r.final_plant.report(),
                })
            })
            .collect();
        let text = serde_json::to_string_pretty(&entries).unwrap_or_default();
        if let Err(e) = fs::write(path, text) {
            eprintln!("paper-study: {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
