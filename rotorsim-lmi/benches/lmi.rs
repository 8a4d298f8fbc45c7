//! LMI synthesis time against the Riccati synthesis (rotorsim) and python-control's `hinfsyn`
//! (SLICOT SB10AD) on the same problems, same run: the four fixtures of
//! rotorsim/tests/data/hinf that `lpv_synthesis` solves (one vertex: the LTI LMI synthesis), and
//! the two-vertex textbook polytope of tests/lmi_synthesis.rs. The LMI time includes every
//! problem scaling tried (docs/CONTROL.md). python-control runs if `$ROTORSIM_PYTHON` (default
//! `python3`) imports control and slycot. Run:
//! `ROTORSIM_PYTHON=$PWD/.venv/bin/python cargo bench -p rotorsim-lmi --bench lmi`.

use rotorsim::control::{hinf_synthesis, read_plant_json, HinfOptions};
use rotorsim_lmi::lpv::{lpv_synthesis, LmiOptions};
use std::path::PathBuf;
use std::process::Command;
#[path = "../../rotorsim/benches/common/timing.rs"]
mod timing;
use timing::best_of;

const FIXTURES: [&str; 4] = ["siso_textbook", "amb_one_axis", "mimo_distillation", "mimo_rigid_rotor"];

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let python = std::env::var("ROTORSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let reference = Command::new(&python).arg(root.join("scripts/hinf_reference.py")).arg("--bench").output().ok().filter(|o| o.status.success());
    let stdout = reference.as_ref().map(|o| String::from_utf8_lossy(&o.stdout).into_owned()).unwrap_or_default();
    let python_seconds = |name: &str| -> Option<f64> { stdout.lines().find_map(|l| l.strip_prefix(&format!("python_hinfsyn_{name}_seconds="))).and_then(|v| v.trim().parse().ok()) };
    if reference.is_none() {
        println!("python-control: not available through {python}, no comparison");
    }
    println!("{:<20} {:>6} {:>12} {:>12} {:>14} {:>10} {:>12}", "problem", "order", "LMI s", "Riccati s", "hinfsyn s", "LMI/Ric", "LMI/hinfsyn");
    for name in FIXTURES {
        let text = std::fs::read_to_string(root.join(format!("rotorsim/tests/data/hinf/{name}.json"))).unwrap();
        let plant = read_plant_json(&text).unwrap();
        let (t_lmi, design) = best_of(3, || lpv_synthesis(std::slice::from_ref(&plant), &LmiOptions::default()).unwrap());
        let (t_ric, riccati) = best_of(10, || hinf_synthesis(&plant, HinfOptions::default()).unwrap());
        let py = python_seconds(name);
        println!(
            "{name:<20} {:>6} {t_lmi:>12.4} {t_ric:>12.5} {:>14} {:>10.0} {:>12}   (gamma LMI {:.6}, Riccati {:.6})",
            plant.sys.order(),
            py.map(|t| format!("{t:.5}")).unwrap_or("-".into()),
            t_lmi / t_ric,
            py.map(|t| format!("{:.2}", t_lmi / t)).unwrap_or("-".into()),
            design.gamma,
            riccati.gamma
        );
    }
    let text = std::fs::read_to_string(root.join("rotorsim/tests/data/hinf/siso_textbook.json")).unwrap();
    let plant = read_plant_json(&text).unwrap();
    let vertex = |theta: f64| {
        let mut p = plant.clone();
        p.sys.a[(0, 0)] -= 2.0 * theta;
        p.sys.a[(1, 1)] += 20.0 * theta;
        p
    };
    let vertices = [vertex(0.0), vertex(1.0)];
    let (t, design) = best_of(3, || lpv_synthesis(&vertices, &LmiOptions::default()).unwrap());
    println!("two-vertex textbook polytope: LPV synthesis {t:.4} s, gamma {:.6} (certified {:.6})", design.gamma, design.gamma_controllers);
}
