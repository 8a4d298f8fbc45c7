//! `rotorfmu contact-modes`: the periodic contact-mode analysis of thesis chapter 4
//! (rotorsim::contact_modes; docs/CONTACT_MODES.md).

use crate::plot::{write_figure, Panel, Series, COLORS};
use rotorsim::contact_modes::{ContactModeAnalysis, ContactModeParameters};
use rotorsim::rotor::config::Role;
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::collections::HashMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub const USAGE: &str = "\
  rotorfmu contact-modes <rotor.toml> --omega W --station S [--disk D] [--eps E | --force F]
           [--clearance S_C] [--mu MU] [--beta BETA] [--modes N] [--omega-c W_C]
           [--omega-c-range MIN:MAX] [--points N] [--csv FILE] [--plot FILE.svg|FILE.png]
      Periodic contact modes (thesis chapter 4) with contact at aux station S and the
      unbalance at disk station D (default: the only disk station): the contact-free limit
      |s_c K_w|, the roots of the energy function Pi(omega_c) (4.38), F_dmin (4.44) and, for
      the force of --eps [m] (m eps Omega^2) or --force [N], the modes (psi, alpha, p,
      stability 4.40) at each root or at --omega-c. Clearance and mu default to the station's
      [[model.contacts]] entry; beta (energy kept per impact, 4.28) to 0.98. --modes N: modal
      reduction to N modes per plane (needed for FE rotors). --csv: the Pi(omega_c) grid
      (omega_c,tc_over_tomega,pi,f_dmin,slope,intercept); --plot: Pi and the construction (4.24).
";

type Options = HashMap<String, String>;

fn number(options: &Options, name: &str) -> Result<Option<f64>, String> {
    options.get(name).map(|v| v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("{name} {v}: not a finite number"))).transpose()
}

pub fn run(path: &Path, options: &Options) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let config = RotorConfig::from_toml(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let model = RotorModel::assemble(&config).map_err(|e| format!("{}: {e}", path.display()))?;
    let omega = number(options, "--omega")?.ok_or("--omega W: the rotation speed [rad/s] is required")?;
    if !(omega > 0.0) {
        return Err(format!("--omega {omega}: must be > 0 [rad/s]"));
    }
    let station = options.get("--station").ok_or("--station S: the auxiliary-bearing station is required")?;
    let names = config.stations.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
    if !config.stations.iter().any(|s| &s.name == station) {
        return Err(format!("--station {station}: no such station in {} (stations: {names})", path.display()));
    }
    let disks: Vec<&str> = config.stations.iter().filter(|s| s.role == Role::Disk).map(|s| s.name.as_str()).collect();
    let disk = match options.get("--disk") {
        Some(d) if config.stations.iter().any(|s| &s.name == d) => d.clone(),
        Some(d) => return Err(format!("--disk {d}: no such station in {} (stations: {names})", path.display())),
        None if disks.len() == 1 => disks[0].to_string(),
        None => return Err(format!("--disk D: {} has {} disk stations ({}); name one", path.display(), disks.len(), disks.join(", "))),
    };
    let contact = config.contacts.iter().find(|c| &c.station == station);
    let clearance = match (number(options, "--clearance")?, contact) {
        (Some(s), _) => s,
        (None, Some(c)) => c.clearance,
        (None, None) => return Err(format!("--clearance S_C: required ({} has no [[model.contacts]] at station {station})", path.display())),
    };
    let mu = number(options, "--mu")?.or(contact.and_then(|c| c.mu)).unwrap_or(0.15);
    let beta = number(options, "--beta")?.unwrap_or(0.98);
    let params = ContactModeParameters { clearance, mu, beta };
    params.validate().map_err(|e| format!("--{e}"))?;
    let modes = match options.get("--modes") {
        None => None,
        Some(v) => Some(v.parse::<usize>().ok().filter(|&n| n > 0).ok_or_else(|| format!("--modes {v}: not a positive integer"))?),
    };
    let analysis = ContactModeAnalysis::for_model_reduced(&model, omega, station, &disk, params, modes)?;
    // The unbalance mass of the disk station (for --eps and the limit eccentricity).
    let disk_node = config.stations.iter().find(|s| s.name == disk).map(|s| s.node);
    let disk_mass: f64 = config.disks.iter().filter(|d| Some(d.node) == disk_node).map(|d| d.mass).sum();
    let force = match (number(options, "--eps")?, number(options, "--force")?) {
        (Some(_), Some(_)) => return Err("--eps and --force: give one, not both".into()),
        (Some(eps), None) if disk_mass > 0.0 => Some(disk_mass * eps * omega * omega),
        (Some(_), None) => return Err(format!("--eps: station {disk} carries no disk mass; give --force")),
        (None, f) => f,
    };
    if let Some(f) = force.filter(|f| !(*f > 0.0)) {
        return Err(format!("--force {f}: must be > 0 [N]"));
    }
    let (lo, hi) = match options.get("--omega-c-range") {
        None => (omega / 3.0, 100.0 * omega),
        Some(v) => {
            let bad = || format!("--omega-c-range {v}: expected MIN:MAX with 0 < MIN < MAX [rad/s]");
            let (a, b) = v.split_once(':').ok_or_else(bad)?;
            let (a, b) = (a.parse::<f64>().map_err(|_| bad())?, b.parse::<f64>().map_err(|_| bad())?);
            if !(a > 0.0 && b > a && b.is_finite()) {
                return Err(bad());
            }
            (a, b)
        }
    };
    let points = match options.get("--points") {
        None => 2000,
        Some(v) => v.parse::<usize>().ok().filter(|&n| n >= 2).ok_or_else(|| format!("--points {v}: an integer >= 2"))?,
    };
    let selected = match number(options, "--omega-c")? {
        Some(w) if w > 0.0 => Some(w),
        Some(w) => return Err(format!("--omega-c {w}: must be > 0 [rad/s]")),
        None => None,
    };
    let roots = analysis.energy_roots(lo, hi, points);
    let limit = analysis.contact_free_limit();
    let mut out = String::new();
    writeln!(out, "# contact-mode analysis of {} at Omega = {omega} rad/s, contact at {station}, unbalance at {disk}", path.display()).unwrap();
    writeln!(out, "# s_c = {clearance} m, mu = {mu}, beta = {beta}, {}", modes.map_or("full model".to_string(), |n| format!("{n} modes per plane"))).unwrap();
    write!(out, "# contact-free limit |s_c K_w| = {limit:.6} N").unwrap();
    if disk_mass > 0.0 {
        write!(out, " (eccentricity {:.6e} m)", limit / (disk_mass * omega * omega)).unwrap();
    }
    writeln!(out).unwrap();
    writeln!(out, "omega_c,tc_over_tomega,f_dmin,slope,intercept,force,psi,alpha,impulse,stable").unwrap();
    let frequencies: Vec<f64> = selected.map_or(roots.clone(), |w| vec![w]);
    for &w in &frequencies {
        let line = analysis.line(w);
        let head = format!("{w:.6},{:.6},{:.6},{:.6},{:.6}", omega / w, line.f_dmin, line.slope, line.intercept);
        let found = force.map(|f| analysis.modes(w, f)).unwrap_or_default();
        if found.is_empty() {
            writeln!(out, "{head},{},,,,", force.map_or(String::new(), |f| format!("{f:.6}"))).unwrap();
        }
        for m in found {
            writeln!(out, "{head},{:.6},{:.6},{:.6},{:.6e},{}", m.force, m.psi, m.alpha, m.impulse, m.stable).unwrap();
        }
    }
    print!("{out}");
    let grid: Vec<f64> = (0..points).map(|k| lo * (hi / lo).powf(k as f64 / (points - 1) as f64)).collect();
    if let Some(csv) = options.get("--csv").map(PathBuf::from) {
        let mut text = String::from("omega_c,tc_over_tomega,pi,f_dmin,slope,intercept\n");
        for &w in &grid {
            let line = analysis.line(w);
            writeln!(text, "{w},{},{},{},{},{}", omega / w, analysis.energy(w), line.f_dmin, line.slope, line.intercept).unwrap();
        }
        std::fs::write(&csv, text).map_err(|e| format!("--csv {}: {e}", csv.display()))?;
    }
    if let Some(plot) = options.get("--plot").map(PathBuf::from) {
        write_figure(&plot, &panels(&analysis, &grid, &frequencies, force, limit))?;
    }
    Ok(())
}

fn panels(analysis: &ContactModeAnalysis, grid: &[f64], frequencies: &[f64], force: Option<f64>, limit: f64) -> Vec<Panel> {
    let omega = analysis.omega;
    // Pi over T_c / T_Omega, as thesis Figure 4.1. Pi spans decades (resonance peaks), so the
    // plot shows asinh(Pi / median|Pi|): linear near the roots, logarithmic at the peaks.
    let values: Vec<(f64, f64)> = grid.iter().map(|&w| (omega / w, analysis.energy(w))).filter(|p| p.0 <= 3.0).collect();
    let mut magnitudes: Vec<f64> = values.iter().map(|p| p.1.abs()).collect();
    magnitudes.sort_by(f64::total_cmp);
    let scale = magnitudes.get(magnitudes.len() / 2).copied().unwrap_or(1.0).max(f64::MIN_POSITIVE);
    let energy = Panel {
        title: format!("Energy function, Omega = {omega} rad/s"),
        x_label: "T_c / T_Omega".into(),
        y_label: "asinh(Pi / median|Pi|)".into(),
        series: vec![
            Series { label: "Pi(omega_c)".into(), points: values.iter().map(|&(x, y)| (x, (y / scale).asinh())).collect(), color: COLORS[0], dashed: false },
            Series { label: "0".into(), points: vec![(values.first().map_or(0.0, |p| p.0), 0.0), (values.last().map_or(3.0, |p| p.0), 0.0)], color: COLORS[3], dashed: true },
        ],
    };
    let circle = |r: f64| (0..=200).map(|k| 2.0 * PI * k as f64 / 200.0).map(|t| (r * t.cos(), r * t.sin())).collect::<Vec<_>>();
    let mut series = Vec::new();
    for (i, &w) in frequencies.iter().filter(|&&w| w > omega).take(2).enumerate() {
        let line = analysis.line(w);
        let end = force.map(|f| analysis.modes(w, f).iter().map(|m| m.alpha).fold(0.0, f64::max)).unwrap_or(0.0).max(2.0 * limit / line.direction.norm());
        let points: Vec<(f64, f64)> = (0..=100).map(|k| line.at(end * k as f64 / 100.0)).map(|z| (z.re, z.im)).collect();
        series.push(Series { label: format!("s_c K_w (1 - alpha S), omega_c = {w:.0} rad/s"), points, color: COLORS[i], dashed: false });
    }
    if let Some(f) = force {
        series.push(Series { label: format!("|F_d| = {f:.0} N"), points: circle(f), color: COLORS[2], dashed: false });
        // The modes: a cross at each intersection (size 3 % of the limit circle).
        let size = 0.03 * limit.max(f);
        for &w in frequencies.iter().filter(|&&w| w > omega).take(2) {
            let line = analysis.line(w);
            for m in analysis.modes(w, f) {
                let z = line.at(m.alpha);
                let cross = vec![(z.re - size, z.im), (z.re + size, z.im), (z.re, z.im), (z.re, z.im - size), (z.re, z.im + size)];
                let label = format!("psi = {:.2} rad, alpha = {:.0} Ns/m{}", m.psi, m.alpha, if m.stable { " (stable)" } else { "" });
                series.push(Series { label, points: cross, color: COLORS[if m.stable { 2 } else { 1 }], dashed: false });
            }
        }
    }
    series.push(Series { label: format!("|s_c K_w| = {limit:.0} N"), points: circle(limit), color: COLORS[3], dashed: true });
    vec![energy, Panel { title: "Construction (4.24): circle F_d e^{-j psi}, ray".into(), x_label: "Re [N]".into(), y_label: "Im [N]".into(), series }]
}
