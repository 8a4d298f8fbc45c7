//! Figures of the models, drawn from the library's own functions.

use crate::plot::{write_figure, Panel, Series, COLORS};
use rotorsim::amb::{AmbParameters, ForceLaw};
use std::path::Path;

/// Thesis Fig. 2.6: force-current (r = 0) and force-displacement (i_s = 0) characteristics of
/// the thesis bearing without gravity compensation: nonlinear law with amplifier limits (2.8),
/// with core saturation (2.14), and the linearisation (2.10).
pub fn amb_characteristics(out: &Path) -> Result<(), String> {
    let base = AmbParameters { i_g: 0.0, ..AmbParameters::thesis() };
    let variants = [
        ("nonlinear (2.8), current limits", AmbParameters { saturate: false, ..base.clone() }, false),
        ("with saturation (2.14)", AmbParameters { saturate: true, ..base.clone() }, false),
        ("linearised (2.10)", AmbParameters { force_law: ForceLaw::Linearised, saturate: false, ..base.clone() }, true),
    ];
    let curve = |f: &dyn Fn(&AmbParameters, f64) -> f64, lo: f64, hi: f64, scale: f64| -> Vec<Series> {
        variants
            .iter()
            .zip(COLORS)
            .map(|((label, p, dashed), color)| Series {
                label: label.to_string(),
                points: (0..=400)
                    .map(|k| {
                        let x = lo + (hi - lo) * k as f64 / 400.0;
                        (x * scale, f(p, x))
                    })
                    .collect(),
                color,
                dashed: *dashed,
            })
            .collect()
    };
    let force = |p: &AmbParameters, i: f64, r: f64| p.static_force(i, r).expect("inside the air gap");
    // Up to the auxiliary-bearing clearance at the AMBs (0.75 mm, thesis 2.1): the rotor cannot go further.
    let clearance = 0.75e-3;
    let panels = [
        Panel {
            title: "Force on the rotor vs control current, r = 0".into(),
            x_label: "control current i_s [A]".into(),
            y_label: "force [N]".into(),
            series: curve(&|p, i| force(p, i, 0.0), -10.0, 10.0, 1.0),
        },
        Panel {
            title: "Force on the rotor vs displacement, i_s = 0 (to the aux. clearance)".into(),
            x_label: "displacement r [mm]".into(),
            y_label: "force [N]".into(),
            series: curve(&|p, r| force(p, 0.0, r), -clearance, clearance, 1e3),
        },
    ];
    write_figure(out, &panels)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
