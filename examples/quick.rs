use uuv_tmv::physics::{
    scenario::{run, Scenario},
    trim::full_trim,
    MassRatioCase,
};
fn main() {
    for (case, depth) in [
        (MassRatioCase::K5, 10.0),
        (MassRatioCase::K50, 10.0),
        (MassRatioCase::K300, 10.0),
        (MassRatioCase::K5, 20.0),
        (MassRatioCase::K5, 30.0),
    ] {
        let sc = Scenario::paper(case, depth);
        let r = run(&sc).unwrap();
        let m = r.final_plant.metrics();
        println!("k{} {}m: T={:.4} M={:.4} res={:.3e} deta={:.4}deg vs={:.4} vabs={:.4} tL={:.4} Jh={:.2} minrate={:.3}deg/s nrhs={} tb={:.3}",
          case.label(), depth, r.trim.thrust, r.trim.elevator_moment, r.trim.vertical_residual, m.d_eta.to_degrees(), m.v_s, m.v_s_abs, m.t_L, m.J_h, r.min_pitch_rate.to_degrees(), r.final_plant.controller().n_rhs, m.t_broach);
    }
    let p = uuv_tmv::physics::Params::default();
    println!("{:?}", full_trim(&p, 0.1).map(|t| t.eta.to_degrees()));
}
