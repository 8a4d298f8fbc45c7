//! Rotor analysis commands: `campbell`, `modes`, `frf`.

use crate::plot::{write_figure, Panel, Series, COLORS};
use rotorsim::rotor::modal::{harmonic_response, ModalSolver, Whirl};
use rotorsim::rotor::{c64, RotorConfig, RotorModel};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

type Options = HashMap<String, String>;

fn load(path: &Path) -> Result<RotorModel, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let config = RotorConfig::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    RotorModel::assemble(&config).map_err(|e| format!("{}: {e}", path.display()))
}

/// `START:STOP:N` -> N evenly spaced values.
fn range(option: &str, text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let bad = || format!("{option} {text}: expected START:STOP:N with numbers START <= STOP and N >= 1");
    if parts.len() != 3 {
        return Err(bad());
    }
    let start: f64 = parts[0].parse().map_err(|_| bad())?;
    let stop: f64 = parts[1].parse().map_err(|_| bad())?;
    let n: usize = parts[2].parse().map_err(|_| bad())?;
    if n == 0 || !(start.is_finite() && stop.is_finite()) || stop < start {
        return Err(bad());
    }
    Ok((0..n).map(|i| if n == 1 { start } else { start + (stop - start) * i as f64 / (n - 1) as f64 }).collect())
}

fn number(options: &Options, name: &str, default: f64) -> Result<f64, String> {
    match options.get(name) {
        None => Ok(default),
        Some(v) => v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("{name} {v}: not a finite number")),
    }
}

fn count(options: &Options, name: &str, default: usize) -> Result<usize, String> {
    match options.get(name) {
        None => Ok(default),
        Some(v) => v.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| format!("{name} {v}: not a positive integer")),
    }
}

fn write_or_print(csv: Option<&String>, text: &str) -> Result<(), String> {
    match csv {
        Some(path) => {
            std::fs::write(path, text).map_err(|e| format!("{path}: {e}"))?;
            eprintln!("wrote {path}");
            Ok(())
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

pub fn campbell(path: &Path, options: &Options) -> Result<(), String> {
    let speeds = range("--speeds", options.get("--speeds").ok_or("campbell needs --speeds START:STOP:N")?)?;
    let mode_count = count(options, "--modes", 8)?;
    let model = load(path)?;
    let solver = ModalSolver::new(&model).map_err(|e| format!("{}: {e}", path.display()))?;
    let table = solver.campbell(&speeds, mode_count)?;
    let mut csv = String::from("omega_rad_s,mode,freq_hz,damping_ratio,whirl\n");
    for (omega, modes) in speeds.iter().zip(&table) {
        for (k, m) in modes.iter().enumerate() {
            writeln!(csv, "{omega},{},{:.9},{:.9},{}", k + 1, m.freq_hz, m.damping_ratio, m.whirl.as_str()).unwrap();
        }
    }
    write_or_print(options.get("--csv"), &csv)?;
    if let Some(plot) = options.get("--plot") {
        let modes = table.first().map_or(0, |m| m.len());
        let mut series = Vec::new();
        let (mut forward_labelled, mut backward_labelled) = (false, false);
        for k in 0..modes {
            let whirl = table.last().unwrap()[k].whirl;
            let label = match whirl {
                Whirl::Forward if !forward_labelled => {
                    forward_labelled = true;
                    "forward whirl"
                }
                Whirl::Backward if !backward_labelled => {
                    backward_labelled = true;
                    "backward whirl"
                }
                _ => "",
            };
            series.push(Series {
                label: label.into(),
                points: speeds.iter().zip(&table).map(|(&w, m)| (w, m[k].freq_hz)).collect(),
                color: if whirl == Whirl::Forward { COLORS[0] } else { COLORS[1] },
                dashed: whirl == Whirl::Backward,
            });
        }
        let top = table.iter().flatten().map(|m| m.freq_hz).fold(0.0, f64::max);
        let sync: Vec<(f64, f64)> = speeds.iter().map(|&w| (w, w / (2.0 * PI))).filter(|p| p.1 <= top).collect();
        if sync.len() > 1 {
            series.push(Series { label: "synchronous, f = Omega / 2 pi".into(), points: sync, color: COLORS[3], dashed: true });
        }
        let panel = Panel {
            title: format!("Campbell diagram: {}", path.display()),
            x_label: "speed Omega [rad/s]".into(),
            y_label: "damped natural frequency [Hz]".into(),
            series,
        };
        write_figure(&PathBuf::from(plot), &[panel])?;
        eprintln!("wrote {plot}");
    }
    Ok(())
}

pub fn modes(path: &Path, options: &Options) -> Result<(), String> {
    let omega = number(options, "--speed", 0.0)?;
    let mode_count = count(options, "--modes", 8)?;
    let model = load(path)?;
    let solver = ModalSolver::new(&model).map_err(|e| format!("{}: {e}", path.display()))?;
    // The whirl of the degenerate pairs at rest is resolved by tracking from a tiny speed.
    let modes = solver.campbell(&[omega], mode_count)?.remove(0);
    let mut out = format!("# {} at Omega = {omega} rad/s\nmode  freq_hz        damping_ratio  whirl\n", path.display());
    for (k, m) in modes.iter().enumerate() {
        writeln!(out, "{:<5} {:<14.6} {:<14.6} {}", k + 1, m.freq_hz, m.damping_ratio, m.whirl.as_str()).unwrap();
    }
    if options.contains_key("--shapes") {
        out.push_str("\n# mode shapes: |r_z|, |r_y| per node (unit-norm eigenvectors)\nmode  node  x_m       abs_rz        abs_ry\n");
        for (k, m) in modes.iter().enumerate() {
            for (i, x) in model.node_x.iter().enumerate() {
                let node = i + 1;
                let amp = |offset| model.dof(node, offset).map_or(0.0, |d| m.shape[d].norm());
                writeln!(out, "{:<5} {:<5} {:<9.4} {:<13.6e} {:.6e}", k + 1, node, x, amp(rotorsim::rotor::model::RZ), amp(rotorsim::rotor::model::RY)).unwrap();
            }
        }
    }
    print!("{out}");
    Ok(())
}

pub fn frf(path: &Path, options: &Options) -> Result<(), String> {
    let model = load(path)?;
    let station = |option: &str| -> Result<_, String> {
        let name = options.get(option).ok_or_else(|| format!("frf needs {option} STATION"))?;
        model.station(name).cloned().ok_or_else(|| {
            let names: Vec<&str> = model.stations.iter().map(|s| s.name.as_str()).collect();
            format!("{option} {name}: no such station in {} (stations: {})", path.display(), names.join(", "))
        })
    };
    let (from, to) = (station("--from")?, station("--to")?);
    let omega = number(options, "--speed", 0.0)?;
    let freqs = range("--freqs", options.get("--freqs").map_or("1:500:500", |s| s.as_str()))?;
    let n = model.dof_count();
    let mut csv = String::from("freq_hz,re_zz,im_zz,re_yz,im_yz,abs_zz,phase_zz_deg\n");
    let mut magnitude = Vec::new();
    let mut phase = Vec::new();
    for &f in &freqs {
        let mut force = vec![c64::new(0.0, 0.0); n];
        force[from.rz] = c64::new(1.0, 0.0);
        let x = harmonic_response(&model, omega, 2.0 * PI * f, &force);
        let (zz, yz) = (x[to.rz], x[to.ry]);
        let deg = zz.arg().to_degrees();
        writeln!(csv, "{f},{:e},{:e},{:e},{:e},{:e},{deg:.6}", zz.re, zz.im, yz.re, yz.im, zz.norm()).unwrap();
        magnitude.push((f, 20.0 * zz.norm().max(1e-300).log10()));
        phase.push((f, deg));
    }
    write_or_print(options.get("--csv"), &csv)?;
    if let Some(plot) = options.get("--plot") {
        let title = format!("{} z force -> {} z displacement, Omega = {omega} rad/s", from.name, to.name);
        let panels = [
            Panel {
                title: title.clone(),
                x_label: "frequency [Hz]".into(),
                y_label: "|H_zz| [dB re 1 m/N]".into(),
                series: vec![Series { label: String::new(), points: magnitude, color: COLORS[0], dashed: false }],
            },
            Panel {
                title: "phase".into(),
                x_label: "frequency [Hz]".into(),
                y_label: "phase of H_zz [deg]".into(),
                series: vec![Series { label: String::new(), points: phase, color: COLORS[1], dashed: false }],
            },
        ];
        write_figure(&PathBuf::from(plot), &panels)?;
        eprintln!("wrote {plot}");
    }
    Ok(())
}
