//! Everything the plant reports at an instant: states, angles and hydraulic loads in
//! the paper's frames (B UUV body, C tube), phase and separation metrics.

use serde::Serialize;

use super::equations::{coupled_loads, ix, separated_loads, Coupled, Slide};
use super::frames::unrotate;
use super::loads::uuv_hydraulic_b;
use super::plant::{Phase, Plant};

/// Instantaneous outputs; field names are the FMU's output names (SI, angles in rad).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Outputs {
    pub time: f64,
    pub x_u: f64,
    pub y_u: f64,
    pub eta: f64,
    pub vx_u: f64,
    pub vy_u: f64,
    pub etad: f64,
    pub alpha: f64,
    pub theta: f64,
    pub s: f64,
    pub sd: f64,
    pub x_t: f64,
    pub y_t: f64,
    pub vx_t: f64,
    pub vy_t: f64,
    pub pitch_t: f64,
    pub pitchd_t: f64,
    /// UUV hydraulic force (hydrodynamics + buoyancy), B frame, N (paper Eq. 72).
    pub Fu_xB: f64,
    pub Fu_yB: f64,
    /// UUV hydrodynamic moment about its CoM, N m (paper Eq. 73).
    pub Mu: f64,
    /// TMV hydraulic force (water pressure + hydrodynamics), B and C frames, N.
    pub Ft_xB: f64,
    pub Ft_yB: f64,
    pub Ft_xC: f64,
    pub Ft_yC: f64,
    /// TMV hydraulic moment about its CoM, N m.
    pub Mt: f64,
    pub phase: i32,
    pub t_release: f64,
    pub t_exit: f64,
    pub t_L: f64,
    pub d_eta: f64,
    pub v_s: f64,
    pub v_s_abs: f64,
    pub J_h: f64,
    pub t_broach: f64,
    pub vx_t_broach: f64,
    pub vy_t_broach: f64,
    pub f_sep: f64,
}

impl Plant {
    /// Evaluate all outputs at the current instant.
    pub fn outputs(&self) -> Outputs {
        let p = self.params();
        let y = self.state();
        let u = self.inputs();
        let mode = self.mode();
        let (hydro, tmv_water, c_angle) = match mode.phase {
            Phase::Separated => {
                let l = separated_loads(p, y, u);
                let w = if mode.tmv_free {
                    l.tmv_water
                } else {
                    Default::default()
                };
                (l.hydro, w, y[ix::PITCH_T])
            }
            phase => {
                let kin = Coupled::new(p, y);
                let slide = match (phase, mode.on_stop) {
                    (Phase::Stowed, _) => Slide::Locked { tube_open: false },
                    (_, true) => Slide::Locked { tube_open: true },
                    _ => Slide::Free,
                };
                let l = coupled_loads(p, y, &kin, slide, u);
                (l.hydro, l.tmv_water, kin.phi)
            }
        };
        let fu_b = uuv_hydraulic_b(p, y[ix::ETA], &hydro);
        let ft_b = unrotate(y[ix::ETA], tmv_water.force);
        let ft_c = unrotate(c_angle, tmv_water.force);
        let (s, sd) = self.slide_coordinate();
        let m = self.metrics();
        Outputs {
            time: self.time(),
            x_u: y[ix::X],
            y_u: y[ix::Y],
            eta: y[ix::ETA],
            vx_u: y[ix::VX],
            vy_u: y[ix::VY],
            etad: y[ix::ETAD],
            alpha: hydro.alpha,
            theta: hydro.theta,
            s,
            sd,
            x_t: y[ix::XT],
            y_t: y[ix::YT],
            vx_t: y[ix::VXT],
            vy_t: y[ix::VYT],
            pitch_t: y[ix::PITCH_T],
            pitchd_t: y[ix::QT],
            Fu_xB: fu_b[0],
            Fu_yB: fu_b[1],
            Mu: hydro.moment,
            Ft_xB: ft_b[0],
            Ft_yB: ft_b[1],
            Ft_xC: ft_c[0],
            Ft_yC: ft_c[1],
            Mt: tmv_water.moment,
            phase: mode.phase as i32,
            t_release: m.t_release,
            t_exit: m.t_exit,
            t_L: m.t_L,
            d_eta: m.d_eta,
            v_s: m.v_s,
            v_s_abs: m.v_s_abs,
            J_h: y[ix::JH],
            t_broach: m.t_broach,
            vx_t_broach: m.vx_t_broach,
            vy_t_broach: m.vy_t_broach,
            f_sep: u.f_sep,
        }
    }
}
