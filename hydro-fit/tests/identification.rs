//! Round trips from known coefficients, Hua et al.'s own tables, and bad input
//! (issue #4).

use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::Command;

use hydro_fit::kinds::{columns, Conditions};
use hydro_fit::{run, Table};
use uuv_tmv::hydro_db::{Fit, HydroDatabase};

/// Deterministic normal noise (xorshift64* and Box–Muller), for repeatable tests.
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

fn table(kind: &str, csv: &str) -> Table {
    let (req, opt) = columns(kind).unwrap();
    Table::parse("synthetic.csv", csv, req, opt).unwrap()
}

fn coef(fit: &Fit, name: &str) -> (f64, f64, f64, f64) {
    let c = fit
        .coefficients
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no {name}"));
    (
        c.value,
        c.std_error,
        c.prime.unwrap_or(f64::NAN),
        c.prime_std_error.unwrap_or(f64::NAN),
    )
}

// The public DSRV heave/pitch prime set (Healey 1992).
const L: f64 = 5.0;
const U: f64 = 4.11;
const RHO: f64 = 1000.0;
const ZP_WDOT: f64 = -0.031545;
const ZP_QDOT: f64 = -1.30e-4;
const MP_WDOT: f64 = -1.46e-4;
const MP_QDOT: f64 = -0.001573;
const ZP_W: f64 = -0.043938;
const ZP_Q: f64 = -0.017455;
const MP_W: f64 = 0.011175;
const MP_Q: f64 = -0.01131;

fn q(lp: i32, up: i32) -> f64 {
    0.5 * RHO * L.powi(lp) * U.powi(up)
}

/// A pure-heave record z = a sin ωt: Z = Z_ẇ ẇ + Z_w w, M = M_ẇ ẇ + M_w w (+ noise).
fn heave_csv(a: f64, f_hz: f64, cycles: f64, noise: Option<(f64, &mut Noise)>) -> String {
    let w = 2.0 * PI * f_hz;
    let (zwd, zw) = (ZP_WDOT * q(3, 0), ZP_W * q(2, 1));
    let (mwd, mw) = (MP_WDOT * q(4, 0), MP_W * q(3, 1));
    let n = (cycles * 50.0).round() as usize;
    let mut s = String::from("t_s,Z_N,M_Nm\n");
    let mut noise = noise;
    for i in 0..n {
        let t = cycles / f_hz * i as f64 / n as f64;
        let (wv, wa) = (a * w * (w * t).cos(), -a * w * w * (w * t).sin());
        let (mut z, mut m) = (zwd * wa + zw * wv, mwd * wa + mw * wv);
        if let Some((sd, rng)) = noise.as_mut() {
            z += *sd * rng.normal();
            m += *sd * 0.1 * rng.normal();
        }
        s.push_str(&format!("{t:?},{z:?},{m:?}\n"));
    }
    s
}

fn pitch_csv(th0: f64, f_hz: f64, noise: Option<(f64, &mut Noise)>) -> String {
    let w = 2.0 * PI * f_hz;
    let (zqd, zq) = (ZP_QDOT * q(4, 0), ZP_Q * q(3, 1));
    let (mqd, mq) = (MP_QDOT * q(5, 0), MP_Q * q(4, 1));
    let mut s = String::from("t_s,Z_N,M_Nm\n");
    let mut noise = noise;
    for i in 0..200 {
        let t = 4.0 / f_hz * i as f64 / 200.0;
        let (qv, qa) = (th0 * w * (w * t).cos(), -th0 * w * w * (w * t).sin());
        let (mut z, mut m) = (zqd * qa + zq * qv, mqd * qa + mq * qv);
        if let Some((sd, rng)) = noise.as_mut() {
            z += *sd * rng.normal();
            m += *sd * rng.normal();
        }
        s.push_str(&format!("{t:?},{z:?},{m:?}\n"));
    }
    s
}

/// (fit, coefficient, DSRV prime) for the heave and pitch runs.
fn expectations<'a>(heave: &'a Fit, pitch: &'a Fit) -> [(&'a Fit, &'static str, f64); 8] {
    [
        (heave, "Z_wdot", ZP_WDOT),
        (heave, "Z_w", ZP_W),
        (heave, "M_wdot", MP_WDOT),
        (heave, "M_w", MP_W),
        (pitch, "Z_qdot", ZP_QDOT),
        (pitch, "Z_q", ZP_Q),
        (pitch, "M_qdot", MP_QDOT),
        (pitch, "M_q", MP_Q),
    ]
}

fn dsrv() -> Conditions {
    Conditions {
        rho: RHO,
        length: L,
        speed: Some(U),
        amplitude: Some(0.1),
        theta0_deg: Some(3.0),
        frequency_hz: Some(0.25),
        ..Conditions::default()
    }
}

/// The DSRV pure-heave (a = 0.1 m) and pure-pitch (θ0 = 3°) runs at 0.25 Hz, no noise.
fn noise_free_runs(c: &Conditions) -> (hydro_fit::Outcome, hydro_fit::Outcome) {
    let h = run(
        "pmm-heave",
        &table("pmm-heave", &heave_csv(0.1, 0.25, 3.0, None)),
        c,
    )
    .unwrap();
    let p = run(
        "pmm-pitch",
        &table("pmm-pitch", &pitch_csv(3f64.to_radians(), 0.25, None)),
        c,
    )
    .unwrap();
    (h, p)
}

#[test]
fn dsrv_pmm_coefficients_are_recovered_exactly_without_noise() {
    let c = dsrv();
    let (h, p) = noise_free_runs(&c);
    for (fit, name, want) in expectations(&h.fit, &p.fit) {
        let (_, _, prime, _) = coef(fit, name);
        assert!(
            (prime - want).abs() <= 1e-9 * want.abs(),
            "{name}: {prime} vs {want}"
        );
    }
    assert!(h.fit.warnings.is_empty() && p.fit.warnings.is_empty());
}

#[test]
fn dsrv_pmm_coefficients_are_recovered_within_their_standard_errors_with_noise() {
    let c = dsrv();
    let mut rng = Noise(0x9E37_79B9_7F4A_7C15);
    let h = run(
        "pmm-heave",
        &table(
            "pmm-heave",
            &heave_csv(0.1, 0.25, 3.0, Some((20.0, &mut rng))),
        ),
        &c,
    )
    .unwrap();
    let p = run(
        "pmm-pitch",
        &table(
            "pmm-pitch",
            &pitch_csv(3f64.to_radians(), 0.25, Some((20.0, &mut rng))),
        ),
        &c,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for (fit, name, want) in expectations(&h.fit, &p.fit) {
        let (_, _, prime, se) = coef(fit, name);
        assert!(
            se > 0.0,
            "{name}: a noisy fit reports a positive standard error"
        );
        let z = (prime - want).abs() / se;
        worst = worst.max(z);
        assert!(
            z < 4.0,
            "{name}: {prime} vs {want}, {z:.2} standard errors off"
        );
    }
    assert!(worst > 0.0);
}

#[test]
fn alpha_sweep_polynomials_are_recovered() {
    let (u, s, l) = (1.0, 1.7671, 5.0);
    let qs = 0.5 * RHO * u * u * s;
    let truth = [
        0.07, 0.01, 0.42627, 0.015561, -0.002, 0.03, -0.0025174, 0.0462,
    ];
    let mut rng = Noise(7);
    for noisy in [false, true] {
        let mut csv = String::from("alpha_deg,drag_N,lift_N,moment_Nm\n");
        for i in 0..31 {
            let d = -15.0 + i as f64;
            let a = d.to_radians();
            let n = |r: &mut Noise| if noisy { 0.05 * r.normal() } else { 0.0 };
            let drag = qs * (truth[0] + truth[1] * a + truth[2] * a * a) + n(&mut rng);
            let lift = qs * (truth[3] * a + truth[4] * a * a + truth[5] * a * a * a) + n(&mut rng);
            let mom = qs * l * (truth[6] + truth[7] * a) + n(&mut rng);
            csv.push_str(&format!("{d},{drag:?},{lift:?},{mom:?}\n"));
        }
        let c = Conditions {
            rho: RHO,
            length: l,
            speed: Some(u),
            area: Some(s),
            ..Conditions::default()
        };
        let out = run("alpha", &table("alpha", &csv), &c).unwrap();
        let names = [
            "C_Q0", "C_Qa", "C_Qa2", "C_Ya", "C_Ya2", "C_Ya3", "C_M0", "C_Ma",
        ];
        for (name, want) in names.iter().zip(truth) {
            let got = out.fmu_parameters[*name];
            let c = out
                .fit
                .coefficients
                .iter()
                .find(|c| c.prime_name.as_deref() == Some(name))
                .unwrap();
            if noisy {
                let se = c.prime_std_error.unwrap();
                assert!(
                    (got - want).abs() < 4.0 * se,
                    "{name}: {got} vs {want} ± {se}"
                );
            } else {
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1e-3),
                    "{name}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn steady_sweeps_are_recovered_exactly() {
    let c = Conditions {
        rho: RHO,
        length: 2.0,
        speed: Some(1.5),
        ..Conditions::default()
    };
    let f1 = 0.5 * RHO * 4.0 * 1.5;
    let f2 = 0.5 * RHO * 4.0;
    let mut csv = String::from("u_mps,X_N\n");
    for i in 0..8 {
        let u = 0.5 + 0.4 * i as f64;
        csv.push_str(&format!(
            "{u},{:?}\n",
            f1 * -0.002 * u + f2 * -0.01 * u * u.abs()
        ));
    }
    let out = run("straight", &table("straight", &csv), &c).unwrap();
    assert!((coef(&out.fit, "X_u").2 + 0.002).abs() < 1e-12);
    assert!((coef(&out.fit, "X_uu").2 + 0.01).abs() < 1e-12);

    let mut csv = String::from("beta_deg,X_N,Y_N,K_Nm,N_Nm\n");
    let (fy0, fyv, fn0, fnv) = (
        0.5 * RHO * 4.0 * 2.25,
        f1,
        0.5 * RHO * 8.0 * 2.25,
        0.5 * RHO * 8.0 * 1.5,
    );
    for i in 0..9 {
        let b: f64 = -8.0 + 2.0 * i as f64;
        let v = 1.5 * b.to_radians().sin();
        let x = fy0 * 0.01 + f2 * -0.02 * v * v;
        csv.push_str(&format!(
            "{b},{x:?},{:?},{:?},{:?}\n",
            fy0 * 1e-4 + fyv * -0.03 * v,
            fn0 * 2e-5 + fnv * 1e-3 * v,
            fn0 * 3e-4 + fnv * -0.01 * v
        ));
    }
    let out = run("drift", &table("drift", &csv), &c).unwrap();
    for (name, want) in [
        ("Y_v", -0.03),
        ("Y_0", 1e-4),
        ("N_v", -0.01),
        ("N_0", 3e-4),
        ("K_v", 1e-3),
        ("X_vv", -0.02),
        ("X_0", 0.01),
    ] {
        let got = coef(&out.fit, name).2;
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "{name}: {got} vs {want}"
        );
    }
}

#[test]
fn short_pmm_records_and_collinear_sweeps_warn() {
    let c = dsrv();
    let h = run(
        "pmm-heave",
        &table("pmm-heave", &heave_csv(0.1, 0.25, 0.6, None)),
        &c,
    )
    .unwrap();
    assert!(
        h.fit
            .warnings
            .iter()
            .any(|w| w.contains("less than one cycle")),
        "{:?}",
        h.fit.warnings
    );
    // A vertical sweep over a tiny range: w and w|w| are nearly collinear with the constant.
    let mut csv = String::from("w_mps,Z_N\n");
    for i in 0..6 {
        let w = 1.0 + 1e-5 * i as f64;
        csv.push_str(&format!("{w},{:?}\n", -100.0 * w * w + 1e-9 * i as f64));
    }
    let c = Conditions {
        rho: RHO,
        length: 1.0,
        speed: Some(1.0),
        ..Conditions::default()
    };
    let out = run("vertical", &table("vertical", &csv), &c).unwrap();
    assert!(
        out.fit
            .warnings
            .iter()
            .any(|w| w.contains("ill-conditioned")),
        "{:?}",
        out.fit.warnings
    );
}

const SEED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/hua");

fn seed(kind: &str, file: &str, c: Conditions) -> Fit {
    let (req, opt) = columns(kind).unwrap();
    let t = Table::read(&PathBuf::from(SEED).join(file), req, opt).unwrap();
    run(kind, &t, &c).unwrap().fit
}

/// Hua et al.'s Tables 7 and 9 (PMM) against its Tables 8 and 10: the heave coefficients
/// agree in the SNAME normalisation with L = 2.4 m; the pitch ones agree only once
/// multiplied by L (the paper's Eq. 18 uses one power of L less than SNAME), and then
/// Z'_q and M'_q still differ by 4 % and 3 % from what its own Table 9 implies.
#[test]
fn seed_pmm_tables_against_the_paper() {
    let base = Conditions {
        rho: 1000.0,
        length: 2.4,
        speed: Some(0.5),
        ..Conditions::default()
    };
    let h = seed(
        "pmm-heave",
        "table7_pmm_heave.csv",
        Conditions {
            amplitude: Some(0.04),
            frequency_hz: Some(0.8),
            ..base.clone()
        },
    );
    for (name, paper, tol) in [
        ("Z_wdot", -0.00752, 0.01),
        ("Z_w", -0.018, 0.01),
        ("M_wdot", -0.00012, 0.05),
        ("M_w", 0.0049, 0.01),
    ] {
        let got = coef(&h, name).2;
        assert!(
            (got - paper).abs() <= tol * paper.abs(),
            "{name}: tool {got}, paper {paper}"
        );
    }
    let p = seed(
        "pmm-pitch",
        "table9_pmm_pitch.csv",
        Conditions {
            theta0_deg: Some(0.0401f64.to_degrees()),
            frequency_hz: Some(10.0 / (2.0 * PI)),
            ..base
        },
    );
    let l = 2.4;
    for (name, paper, tol) in [("Z_qdot", -0.0023, 0.01), ("M_qdot", -0.00187, 0.01)] {
        let got = coef(&p, name).2 * l;
        assert!(
            (got - paper).abs() <= tol * paper.abs(),
            "{name}·L: tool {got}, paper {paper}"
        );
    }
    // Where the paper's Table 10 does not follow from its Table 9: Z4/(θ0ω/V) = −0.0804, not −0.084.
    let zq = coef(&p, "Z_q").2 * l;
    assert!(
        (zq + 0.0645 / 0.802).abs() < 1e-3 * 0.0804 && (zq + 0.084).abs() > 0.03 * 0.084,
        "Z_q·L = {zq}"
    );
    let mq = coef(&p, "M_q").2 * l;
    assert!(
        (mq + 0.02396 / 0.802).abs() < 1e-3 * 0.0299 && (mq + 0.0307).abs() > 0.02 * 0.0307,
        "M_q·L = {mq}"
    );
}

/// Hua et al.'s Tables 4–6 run through the tool (their normalisation is not stated; the
/// documentation sets the results beside the paper's and says where they disagree).
#[test]
fn seed_steady_tables_run() {
    let c = |u| Conditions {
        rho: 1025.0,
        length: 0.6,
        speed: Some(u),
        ..Conditions::default()
    };
    let t4 = seed("straight", "table4_straight.csv", c(1.0));
    assert!(t4.quality[0].r2 > 0.9999);
    let t5 = seed("vertical", "table5_vertical.csv", c(1.0));
    assert!(t5.quality[0].r2 > 0.999);
    assert!(coef(&t5, "Z_ww").0 < 0.0);
    let t6 = seed("drift", "table6_drift.csv", c(2.0));
    assert_eq!(t6.quality.len(), 4);
    assert!(coef(&t6, "N_v").0 > 0.0 && coef(&t6, "Y_v").0 > 0.0);
}

fn cli() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydro-fit"))
}

#[test]
fn bad_input_names_file_line_and_column_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("hydro-fit-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "missing.csv",
            "u_mps,Y_N\n1,2\n2,3\n3,4\n",
            "missing column `X_N`",
        ),
        (
            "text.csv",
            "u_mps,X_N\n1,-5\n2,oops\n3,-9\n",
            "text.csv:3: column `X_N`: `oops` is not a number",
        ),
        (
            "nan.csv",
            "u_mps,X_N\n1,-5\nNaN,-7\n3,-9\n",
            "nan.csv:3: column `u_mps`: NaN is not a finite number",
        ),
        (
            "few.csv",
            "u_mps,X_N\n1,-5\n2,-7\n",
            "2 data rows, but the fit has 2 unknowns",
        ),
    ];
    for (name, text, msg) in cases {
        let input = dir.join(name);
        std::fs::write(&input, text).unwrap();
        let out = dir.join(format!("{name}.json"));
        let r = cli()
            .args(["straight", "--length", "1", "--speed", "1", "-o"])
            .arg(&out)
            .arg(&input)
            .output()
            .unwrap();
        assert!(!r.status.success(), "{name} should fail");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(msg), "{name}: `{err}` lacks `{msg}`");
        assert!(err.contains(name), "{name}: `{err}` does not name the file");
        assert!(
            !out.exists()
                && !out.with_extension("txt").exists()
                && !out.with_extension("svg").exists()
        );
    }
    let r = cli()
        .args(["pmm-heave", "--length", "1", "--speed", "1", "-o"])
        .arg(dir.join("x.json"))
        .arg(dir.join("missing.csv"))
        .output()
        .unwrap();
    assert!(!r.status.success());
}

#[test]
fn cli_writes_database_report_and_plot_and_merges() {
    let dir = std::env::temp_dir().join(format!("hydro-fit-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("t4.json");
    let r = cli()
        .args([
            "straight", "--rho", "1025", "--length", "0.6", "--speed", "1", "-o",
        ])
        .arg(&a)
        .arg(PathBuf::from(SEED).join("table4_straight.csv"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let svg = std::fs::read_to_string(a.with_extension("svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("<circle") && svg.contains("<polyline"));
    assert!(std::fs::read_to_string(a.with_extension("txt"))
        .unwrap()
        .contains("X_uu'"));
    let b = dir.join("t7.json");
    let r = cli()
        .args([
            "pmm-heave",
            "--length",
            "2.4",
            "--speed",
            "0.5",
            "--amplitude",
            "0.04",
            "--frequency",
            "0.8",
            "-o",
        ])
        .arg(&b)
        .arg(PathBuf::from(SEED).join("table7_pmm_heave.csv"))
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let m = dir.join("db.json");
    let r = cli()
        .arg("merge")
        .arg(&a)
        .arg(&b)
        .arg("-o")
        .arg(&m)
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let db = HydroDatabase::from_json(&std::fs::read_to_string(&m).unwrap()).unwrap();
    assert_eq!(db.fits.len(), 2);
    assert_eq!(db.fits[1].kind, "pmm-heave");
}

/// `--apply`: the PMM acceleration derivatives become the FMU's added-mass parameters.
#[test]
fn pmm_apply_feeds_the_plants_added_mass() {
    use uuv_tmv::physics::Params;
    let c = Conditions {
        apply: true,
        ..dsrv()
    };
    let (h, p) = noise_free_runs(&c);
    let mut db = hydro_fit::database(&h);
    db.merge(hydro_fit::database(&p));
    let want_z = ZP_WDOT * q(3, 0);
    let want_m = MP_QDOT * q(5, 0);
    assert!((db.fmu_parameters["Z_wdot"] - want_z).abs() <= 1e-9 * want_z.abs());
    assert!((db.fmu_parameters["M_qdot"] - want_m).abs() <= 1e-9 * want_m.abs());
    // The pitch run's Z_qdot, sign turned from the PMM's z down to the plant's y_B up.
    let fitted = p
        .fit
        .coefficients
        .iter()
        .find(|co| co.name == "Z_qdot")
        .unwrap();
    assert!(fitted.value != 0.0);
    assert_eq!(db.fmu_parameters["Z_qdot"], -fitted.value);
    let mut params = Params::default();
    db.apply_to(&mut params).unwrap();
    assert_eq!(params.Z_qdot, -fitted.value);
    assert_eq!(
        (params.Z_wdot, params.M_qdot),
        (db.fmu_parameters["Z_wdot"], db.fmu_parameters["M_qdot"])
    );
    // Without --apply nothing reaches the plant.
    let plain = run(
        "pmm-heave",
        &table("pmm-heave", &heave_csv(0.1, 0.25, 3.0, None)),
        &dsrv(),
    )
    .unwrap();
    assert!(plain.fmu_parameters.is_empty());
}
