//! The study behind the rig's eight-signal H-infinity designs (docs/CONTROL.md, "How the design
//! was found"): one design on the plant and weights given by environment variables, checked on a
//! model with more modes at several speeds.
//!
//!     SENSORS=coupling,s5,s11,nde  DIST=disk1,disk2,disk3,disk4 (extra disturbance stations)
//!     MODES=10  SPEED=151  DAMP=0.002  CHECKMODES=40  CHECKDAMP=0.002  SPEEDS=0,151,314,628
//!     WD=120  WN=3e-4  WY=1000[,zero_hz,ratio]  WA=6e-5[,zero_hz,ratio]  EFFORT=force|current
//!     ORDER=K (balanced truncation)  PD=1 (the rig's PD instead of a design)
//!     RUNUP=1 (the steady synchronous orbit at node 15 for 200 g cm at disk4, 12-188 rad/s)
//!
//! Prints gamma, the worst closed-loop pole at each speed with the least damping ratio below
//! 200 Hz, the least damped modes at the design speed and the peak of H.
use rotorsim::control::amb_design::{check_loop_with, design_amb_hinf, loop_abscissa, AmbDesignOptions};
#[allow(unused_imports)]
use rotorsim::control::amb_plant::{AmbPlantSpec, EffortSignal, HinfWeights, PlantSensor, Weight};
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{balance_states, closed_loop};
use rotorsim::rotor::{RotorConfig, RotorModel};

fn env(name: &str, default: &str) -> String {
    std::env::var(name).unwrap_or_else(|_| default.to_string())
}

fn weight(text: &str) -> Weight {
    let v: Vec<f64> = text.split(',').map(|s| s.parse().unwrap()).collect();
    if v.len() == 1 {
        Weight::constant(v[0])
    } else {
        Weight { gain: v[0], corner: 2.0 * std::f64::consts::PI * v[1], ratio: v[2] }
    }
}

fn main() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let modes: usize = env("MODES", "10").parse().unwrap();
    let speed: f64 = env("SPEED", "151").parse().unwrap();
    let damp: f64 = env("DAMP", "0.002").parse().unwrap();
    let check_damp: f64 = env("CHECKDAMP", "0.002").parse().unwrap();
    let check_modes: usize = env("CHECKMODES", "40").parse().unwrap();
    let mut spec = AmbPlantSpec::thesis_rig(damp);
    let angle = spec.sensors[0].axis_angle;
    spec.sensors = env("SENSORS", "coupling,s5,s11,nde").split(',').map(|s| PlantSensor { station: s.into(), axis_angle: angle }).collect();
    spec.disturbance_stations = env("DIST", "").split(',').filter(|s| !s.is_empty()).map(String::from).collect();
    let weights = HinfWeights {
        disturbance: weight(&env("WD", "120")),
        noise: weight(&env("WN", "3e-4")),
        displacement: weight(&env("WY", "1000")),
        effort: weight(&env("WA", "6e-5,1000,100")),
        effort_signal: if env("EFFORT", "force") == "force" { EffortSignal::Force } else { EffortSignal::Current },
    };
    let order = std::env::var("ORDER").ok().map(|s| s.parse().unwrap());
    let t = std::time::Instant::now();
    let k = if std::env::var("PD").is_ok() {
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd-controller.toml")).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let config: rotorsim::controller::ControllerConfig = table["model"].clone().try_into().unwrap();
        let law = rotorsim::controller::Controller::continuous_law(&config).unwrap();
        let pd = rotorsim::control::StateSpace::new(law.a, law.b, law.c, law.d).unwrap();
        // PD reads the inner sensors; as a controller of the design's sensors it ignores the rest.
        rotorsim::control::amb_plant::widen_to_sensors(&pd, &["s5".to_string(), "s11".to_string()], &spec).unwrap()
    } else {
        let design = match design_amb_hinf(&model, &spec, &AmbDesignOptions { modes, speed, weights, order }) {
            Ok(d) => d,
            Err(e) => {
                println!("design failed: {e}");
                return;
            }
        };
        println!("gamma {:.4} order {} ({:.2} s)", design.synthesis.gamma, design.controller.order(), t.elapsed().as_secs_f64());
        design.controller
    };
    let k = &k;
    let mut check = spec.clone();
    check.modal_damping_ratio = check_damp;
    let speeds: Vec<f64> = env("SPEEDS", "0,50,100,151,190,250,314,400,500,628").split(',').map(|s| s.parse().unwrap()).collect();
    let mut line = String::new();
    for &w in &speeds {
        let plant = plant_with_modes(&model, &check, check_modes, w).unwrap();
        let cl = balance_states(&closed_loop(&plant, k).unwrap());
        let worst = cl.poles().unwrap().iter().copied().fold(faer::c64::new(f64::NEG_INFINITY, 0.0), |a, p| if p.re > a.re { p } else { a });
        let zeta = cl.poles().unwrap().iter().filter(|p| p.im > 1.0 && p.im < 2.0 * std::f64::consts::PI * 200.0).map(|p| -p.re / p.norm()).fold(f64::INFINITY, f64::min);
        line += &format!(" {w}:{:+.2}@{:.0}Hz,z{:.3}", worst.re, worst.im.abs() / (2.0 * std::f64::consts::PI), zeta);
    }
    println!("max Re on {check_modes} modes:{line}");
    let a_design = loop_abscissa(&model, &spec, modes, speed, k).unwrap();
    println!("max Re design model at design speed: {a_design:+.3}");
    // Least damping ratio of closed-loop modes below 200 Hz, 40 modes at design speed.
    let plant = plant_with_modes(&model, &check, check_modes, speed).unwrap();
    let cl = balance_states(&closed_loop(&plant, k).unwrap());
    let mut low: Vec<(f64, f64, f64)> = cl.poles().unwrap().iter().filter(|p| p.im > 1.0 && p.im < 2.0 * std::f64::consts::PI * 200.0).map(|p| (-p.re / p.norm(), p.re, p.im / (2.0 * std::f64::consts::PI))).collect();
    low.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    println!("least damped below 200 Hz: {:?}", &low[..low.len().min(4)]);
    let unstable: Vec<(f64, f64)> = cl.poles().unwrap().iter().filter(|p| p.re > 0.0 && p.im >= 0.0).map(|p| (p.re, p.im / (2.0 * std::f64::consts::PI))).collect();
    if !unstable.is_empty() {
        println!("unstable at design speed (Re, Hz): {unstable:?}");
    }
    if std::env::var("RUNUP").is_ok() {
        // Run-up proxy (thesis 3.4.3): the steady synchronous orbit at the non-driven end for
        // 200 g cm at disk4, on the check model at each speed: the larger of |x_z|, |x_y| for
        // the force m eps Omega^2 (cos, sin) and (cos, -sin), whichever whirl is forward.
        let mut check_d = check.clone();
        check_d.disturbance_stations = vec!["disk4".into()];
        let nde = check_d.sensors.iter().position(|s| s.station == "nde");
        let mut best = (0.0f64, 0.0);
        for i in 3..=47 {
            let w = 4.0 * i as f64;
            let plant = plant_with_modes(&model, &check_d, check_modes, w).unwrap();
            let cl = closed_loop(&plant, k).unwrap();
            let n_cl = cl.order();
            let mut b = faer::Mat::<f64>::zeros(n_cl, 2);
            for r in 0..plant.sys.order() {
                for c in 0..2 {
                    b[(r, c)] = plant.extra_disturbance[(r, c)];
                }
            }
            // nde's displacement: from the rotor's modal basis through the sensor rows (if nde is a
            // sensor), else skip.
            let Some(j) = nde else { break };
            let c = faer::Mat::<f64>::from_fn(2, n_cl, |r, q| cl.c[(2 * j + r, q)]);
            let sys = rotorsim::control::StateSpace::new(cl.a.clone(), b, c, faer::Mat::<f64>::zeros(2, 2)).unwrap();
            let g = sys.frequency_response(w).unwrap();
            let f = 2e-3 * w * w;
            let mut amp = 0.0f64;
            for sign in [1.0, -1.0] {
                let xz = (g[(0, 0)] + g[(0, 1)] * faer::c64::new(0.0, -sign)).norm();
                let xy = (g[(1, 0)] + g[(1, 1)] * faer::c64::new(0.0, -sign)).norm();
                amp = amp.max(f * xz.max(xy));
            }
            if amp > best.0 {
                best = (amp, w);
            }
        }
        println!("run-up proxy: nde peak {:.1} um at {} rad/s", best.0 * 1e6, best.1);
    }
    if let Ok(c) = check_loop_with(&model, &check, check_modes, speed, k, false) {
        println!("peak H {:.3e} at {:.1} rad/s", c.peak_h, c.peak_h_frequency);
    }
}
