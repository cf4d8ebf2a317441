//! The paper's reference separation (k_m = 5, 10 m) with and without added mass: the
//! slender-body preset of both bodies, then each term alone, and with the large-α
//! cross-flow loads. Prints Table 5's metrics (issue #20; docs/physics.md "Added mass").
//!
//!     cargo run --release --example added_mass_finding
use uuv_tmv::physics::loads::slender_body_added_mass;
use uuv_tmv::physics::scenario::{run, Scenario};
use uuv_tmv::physics::{MassRatioCase, Params};

fn main() {
    let base = Params::for_mass_ratio(MassRatioCase::K5);
    let full = slender_body_added_mass(&base);
    let none = Params {
        X_udot: 0.0,
        Z_wdot: 0.0,
        Z_qdot: 0.0,
        M_qdot: 0.0,
        tmv_added_mass: false,
        ..full.clone()
    };
    let only = |f: &dyn Fn(&mut Params)| {
        let mut p = none.clone();
        f(&mut p);
        p
    };
    let variants: Vec<(&str, Params)> = vec![
        ("paper (no added mass)", base.clone()),
        ("slender-body preset, both bodies", full.clone()),
        (
            "UUV only (X_udot, Z_wdot, M_qdot)",
            Params {
                tmv_added_mass: false,
                ..full.clone()
            },
        ),
        (
            "TMV only (strip + free body)",
            only(&|p| p.tmv_added_mass = true),
        ),
        ("UUV X_udot only", only(&|p| p.X_udot = full.X_udot)),
        ("UUV Z_wdot only", only(&|p| p.Z_wdot = full.Z_wdot)),
        ("UUV M_qdot only", only(&|p| p.M_qdot = full.M_qdot)),
        (
            "preset, Munk moment in the fit",
            Params {
                munk_in_fit: true,
                ..full.clone()
            },
        ),
        (
            "paper + cross-flow beyond 15°",
            Params {
                alpha_crossflow: true,
                ..base.clone()
            },
        ),
        (
            "preset + cross-flow beyond 15°",
            Params {
                alpha_crossflow: true,
                ..full.clone()
            },
        ),
    ];
    println!(
        "{:<36} {:>9} {:>8} {:>8} {:>11} {:>10}",
        "k_m = 5, 10 m", "Δη [°]", "v_s", "t_L [s]", "min η̇ [°/s]", "|v_t| exit"
    );
    for (name, p) in variants {
        let mut sc = Scenario::paper(MassRatioCase::K5, 10.0);
        sc.params = Params {
            depth0: sc.params.depth0,
            ..p
        };
        match run(&sc) {
            Ok(r) => {
                let m = r.final_plant.metrics();
                println!(
                    "{name:<36} {:>9.4} {:>8.4} {:>8.4} {:>11.4} {:>10.4}",
                    m.d_eta.to_degrees(),
                    m.v_s,
                    m.t_L,
                    r.min_pitch_rate.to_degrees(),
                    m.tmv_speed_exit
                );
            }
            Err(e) => println!("{name:<36} {e}"),
        }
    }
}
