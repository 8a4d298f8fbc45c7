//! The closed loop of rotor, controller and bearing against the PD-equivalent bearing model.

use rotorsim::amb::{Amb, AmbParameters, ForceLaw};
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{RotorConfig, RotorModel};
/// Tip displacement every 10 ms over 0.2 s after a 20 N, 15 ms pulse at the non-driven end.
fn run(colloc: bool, file: &str, with_loop: bool, omega_cut: f64, tau: f64, rate: f64, h: f64) -> Vec<f64> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap().replace("tau = 8.0e-5", &format!("tau = {tau:e}")).replace("sample_rate = 8192.0", &format!("sample_rate = {rate:e}"));
    let table: toml::Table = toml::from_str(&text).unwrap();
    let mut c = Controller::new(&table["model"].clone().try_into::<ControllerConfig>().unwrap()).unwrap();
    let mut rt = std::fs::read_to_string(root.join("configs").join(file)).unwrap(); if colloc { rt = rt.replace("sensor_node = 5", "sensor_node = 4").replace("sensor_node = 11", "sensor_node = 12"); }
    let model = RotorModel::assemble(&RotorConfig::from_toml(&rt).unwrap()).unwrap();
    let mut rotor = RotorStepper::new(ReducedRotor::new(&model, Reduction::Modes(20)).unwrap());
    let params = AmbParameters { force_law: ForceLaw::Linearised, saturate: false, omega_cut, ..AmbParameters::thesis() };
    let mut ambs = [Amb::new(params.clone()).unwrap(), Amb::new(params).unwrap()];
    let st = |n: &str| model.station(n).unwrap().clone();
    let (de, nde, tip) = (st("amb_de"), st("amb_nde"), st("nde")); let (s5, s11) = if colloc { (st("amb_de"), st("amb_nde")) } else { (st("s5"), st("s11")) };
    c.set_input(&[[0.0; 2], [0.0; 2]]); c.initialize(0.0, true);
    for a in ambs.iter_mut() { a.settle([0.0;2],[0.0;2]).unwrap(); }
    let f0: Vec<[f64;2]> = ambs.iter().map(|a| a.force_on_rotor()).collect();
    let mut force = vec![0.0; 20]; let unb = vec![(0.0, 0.0); model.unbalances.len()];
    let mut out = Vec::new();
    let m = |r: &RotorStepper, s: &rotorsim::rotor::model::StationDofs| [r.dof_motion(s.rz).0, r.dof_motion(s.ry).0];
    for k in 0..(0.2 / h) as usize {
        force.iter_mut().for_each(|f| *f = 0.0);
        if with_loop { for (i,(a, s)) in ambs.iter().zip([&de, &nde]).enumerate() { let f = a.force_on_rotor(); rotor.add_force(s.rz, f[0]-f0[i][0], &mut force); rotor.add_force(s.ry, f[1]-f0[i][1], &mut force); } }
        if (k as f64) * h < 0.015 { rotor.add_force(tip.rz, 20.0, &mut force); }
        let cur = [[c.output()[0], c.output()[1]], [c.output()[2], c.output()[3]]];
        let disp = [m(&rotor, &de), m(&rotor, &nde)]; let sens = [m(&rotor, &s5), m(&rotor, &s11)];
        rotor.step(0.0, 0.0, h, &force, &unb);
        if with_loop { for (i, a) in ambs.iter_mut().enumerate() { a.step(cur[i], disp[i], h).unwrap(); } c.set_input(&sens); c.step(k as f64 * h, h, 0.0, true); }
        if k % ((0.01 / h) as usize) == ((0.01/h) as usize) - 1 { out.push(m(&rotor, &tip)[0]); }
    }
    out
}
/// As its bandwidth grows (low-pass 1e6 rad/s, derivative filter 10 us, sampling at 1 MHz, then
/// all four times wider), the chain rotor - controller - linearised bearing becomes the
/// PD-equivalent bearing of configs/rig-pd.toml (2.43)-(2.45): the response to a 20 N pulse at
/// the non-driven end comes within 1.5 % of the peak and does not move away as the bandwidth
/// grows further. Observed: collocated 0.09 % then 0.03 %; non-collocated 0.85 % then 0.84 %, a
/// floor that is not the sampling (the sampled derivative is exact on ramps, docs/CONTROLLER.md)
/// but the equivalent model's own approximation of the non-collocated loop. With the rig's real
/// bandwidth (3000 rad/s, 80 us, 8192 Hz) the response differs by a tenth of the peak: the
/// equivalence is a low-frequency one.
#[test]
fn the_loop_becomes_the_pd_equivalent_bearing_as_its_bandwidth_grows() {
    for collocated in [false, true] {
        let equivalent = run(collocated, "rig-pd.toml", false, 3000.0, 8e-5, 8192.0, 1e-4);
        let peak = equivalent.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let gap = |a: &[f64]| a.iter().zip(&equivalent).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / peak;
        let wide = gap(&run(collocated, "rig.toml", true, 1e6, 1e-5, 1e6, 1e-6));
        let wider = gap(&run(collocated, "rig.toml", true, 4e6, 2.5e-6, 4e6, 2.5e-7));
        let real = gap(&run(collocated, "rig.toml", true, 3000.0, 8e-5, 8192.0, 1e-4));
        println!("collocated {collocated}: gap to the PD-equivalent model {real:.4} (rig), {wide:.4} (1 MHz), {wider:.4} (4 MHz)");
        assert!(wide < 0.015 && wider < 0.015 && wider <= wide, "collocated {collocated}: {wide} then {wider}");
        assert!(real > 5.0 * wider, "the rig's bandwidth matters: {real}");
    }
}
