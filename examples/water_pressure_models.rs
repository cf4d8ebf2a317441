//! The paper's separation with the exact water-pressure model instead of the paper's.
use uuv_tmv::physics::scenario::{run, Scenario};
use uuv_tmv::physics::{MassRatioCase, WaterPressureModel};
fn main() {
    for depth in [10.0, 20.0, 30.0] {
        for model in [WaterPressureModel::Paper, WaterPressureModel::Exact] {
            let mut sc = Scenario::paper(MassRatioCase::K5, depth);
            sc.params.water_pressure_model = model;
            match run(&sc) {
                Ok(r) => {
                    let m = r.final_plant.metrics();
                    println!(
                        "{depth:>4} m {model:?}: Δη {:.4}°, v_s {:.4} m/s, t_L {:.4} s",
                        m.d_eta.to_degrees(),
                        m.v_s,
                        m.t_L
                    );
                }
                Err(e) => println!("{depth:>4} m {model:?}: {e}"),
            }
        }
    }
}
