//! `Plant::advance_to_event` (FMI 3.0's early return, issue #15): stopping at every
//! internal event and going on from there gives the trajectory of `Plant::advance`
//! bit for bit, and the stops are exactly the events `advance` reports.

use uuv_tmv::physics::trim::trim_at;
use uuv_tmv::physics::{Event, EventKind, Inputs, Params, Phase, Plant};

const STEP: f64 = 0.1;
const STOP: f64 = 0.8;

fn inputs(t: f64, base: Inputs) -> Inputs {
    Inputs {
        f_sep: if (0.3 - 1e-12..0.4 - 1e-12).contains(&t) {
            145_600.0
        } else {
            0.0
        },
        ..base
    }
}

#[test]
fn stopping_at_each_event_changes_nothing_but_where_the_steps_end() {
    let p = Params::default();
    let base = trim_at(&p, p.eta0).unwrap().inputs();

    let mut whole = Plant::new(p.clone()).unwrap();
    let mut events: Vec<Event> = Vec::new();
    let mut grid = Vec::new();
    let mut k = 1;
    while (k as f64) * STEP <= STOP + 1e-12 {
        let t0 = (k - 1) as f64 * STEP;
        whole.set_inputs(inputs(t0, base)).unwrap();
        events.extend(whole.advance(k as f64 * STEP).unwrap());
        grid.push((whole.time(), *whole.state()));
        k += 1;
    }
    assert_eq!(whole.phase(), Phase::Separated);
    let inside: Vec<&Event> = events
        .iter()
        .filter(|e| !matches!(e.kind, EventKind::Release | EventKind::LeaveStop))
        .collect();
    assert!(
        inside.iter().any(|e| e.kind == EventKind::Exit),
        "{events:?}"
    );

    let mut stopping = Plant::new(p).unwrap();
    let mut stops = Vec::new();
    let mut on_grid = Vec::new();
    let mut k = 1;
    let mut now = 0.0;
    while (k as f64) * STEP <= STOP + 1e-12 {
        // The inputs are those of the communication interval the stop lies in.
        stopping
            .set_inputs(inputs((k - 1) as f64 * STEP, base))
            .unwrap();
        let target = k as f64 * STEP;
        let (evs, stopped) = stopping.advance_to_event(target).unwrap();
        if stopped {
            let last = evs.last().copied().unwrap();
            assert_eq!(stopping.time(), last.t);
            assert!(now < last.t && last.t <= target);
            stops.push(last);
            now = last.t;
            if last.t < target {
                continue;
            }
        }
        assert_eq!(stopping.time(), target);
        on_grid.push((stopping.time(), *stopping.state()));
        now = target;
        k += 1;
    }
    let stop_times: Vec<(EventKind, f64)> = stops.iter().map(|e| (e.kind, e.t)).collect();
    let event_times: Vec<(EventKind, f64)> = inside.iter().map(|e| (e.kind, e.t)).collect();
    assert_eq!(stop_times, event_times);
    assert_eq!(on_grid, grid);
    assert_eq!(stopping.metrics().t_exit, whole.metrics().t_exit);
    assert_eq!(stopping.metrics().d_eta, whole.metrics().d_eta);
}
