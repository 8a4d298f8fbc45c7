//! Reference comparison in the layout of the FMI cross-check repository: `<Model>_ref.csv`,
//! optional `<Model>_in.csv` and `<Model>_ref.opt` (StartTime, StopTime, StepSize, RelTol).
//! Inputs are applied as fmpy 0.3's `simulation.Input` does; results are judged with the band
//! rule of fmpy 0.3's `cross_check.validate_result` / `validate_signal`.

use std::path::{Path, PathBuf};

use super::model::{ModelDescription, VarType};
use super::probe::isclose;

/// A CSV of signals: the first column is time.
pub struct Table {
    pub names: Vec<String>,
    pub time: Vec<f64>,
    /// One column per name after the time.
    pub columns: Vec<Vec<f64>>,
}

pub fn read_csv(path: &Path) -> Result<Table, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header = lines.next().ok_or_else(|| format!("{}: empty file", path.display()))?;
    let names: Vec<String> = header.split(',').map(|n| n.trim().trim_matches('"').to_string()).collect();
    if names.len() < 1 {
        return Err(format!("{}: no columns", path.display()));
    }
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); names.len() - 1];
    for (n, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!("{}: line {}: {} fields, the header has {}", path.display(), n + 2, fields.len(), names.len()));
        }
        for (k, f) in fields.iter().enumerate() {
            let x = match *f {
                "true" | "True" => 1.0,
                "false" | "False" => 0.0,
                s => s.parse::<f64>().map_err(|_| format!("{}: line {}: '{s}' is not a number", path.display(), n + 2))?,
            };
            if k == 0 {
                time.push(x);
            } else {
                columns[k - 1].push(x);
            }
        }
    }
    if time.windows(2).any(|w| w[1] < w[0]) {
        return Err(format!("{}: time decreases", path.display()));
    }
    Ok(Table { names: names[1..].to_vec(), time, columns })
}

/// fmpy.simulation.Input: continuous Real inputs are interpolated linearly, discrete ones
/// (non-Real, or variability discrete / tunable) held; first / last values held outside the
/// table; at a time event (a repeated time) the value after the event once `after_event`.
pub struct InputTable {
    time: Vec<f64>,
    /// (type, value reference, column, continuous)
    signals: Vec<(VarType, u32, Vec<f64>, bool)>,
    events: Vec<f64>,
}

impl InputTable {
    pub fn load(path: &Path, md: &ModelDescription) -> Result<InputTable, String> {
        let table = read_csv(path)?;
        let mut signals = Vec::new();
        let mut events = vec![f64::INFINITY];
        for w in 0..table.time.len().saturating_sub(1) {
            if table.time[w + 1] == table.time[w] {
                events.push(table.time[w]);
            }
        }
        for v in &md.variables {
            if v.causality != "input" && v.variability != "tunable" {
                continue;
            }
            let Some(k) = table.names.iter().position(|n| n == &v.name) else { continue };
            let (Some(t), Some(vr)) = (v.var_type, v.value_reference) else { continue };
            let continuous = t == VarType::Real && v.variability != "discrete" && v.variability != "tunable";
            if !continuous {
                let y = &table.columns[k];
                for i in 0..y.len().saturating_sub(1) {
                    if y[i + 1] != y[i] {
                        events.push(table.time[i + 1]);
                    }
                }
            }
            signals.push((t, vr, table.columns[k].clone(), continuous));
        }
        events.sort_by(|a, b| a.total_cmp(b));
        events.dedup();
        Ok(InputTable { time: table.time, signals, events })
    }

    pub fn next_event(&self, time: f64) -> f64 {
        self.events.iter().copied().find(|&t| t > time && !isclose(t, time)).unwrap_or(f64::INFINITY)
    }

    fn value(&self, y: &[f64], time: f64, continuous: bool, after_event: bool) -> f64 {
        let t = &self.time;
        let n = t.len();
        if n < 2 {
            return y.first().copied().unwrap_or(0.0);
        }
        let i0 = t.partition_point(|&x| x < time); // numpy searchsorted, side left
        if i0 == 0 {
            return y[0];
        }
        if i0 == n {
            return y[n - 1];
        }
        if !continuous {
            let mut i = i0 - 1;
            if after_event {
                while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                    i += 1;
                }
            }
            return y[i];
        }
        let mut i0 = i0;
        if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
            if after_event {
                while i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
                    i0 += 1;
                }
            }
            return y[i0];
        }
        let (a, b) = (i0 - 1, i0);
        let w0 = (t[b] - time) / (t[b] - t[a]);
        w0 * y[a] + (1.0 - w0) * y[b]
    }

    /// Sets every input at `time` through `set(type, value references, values)`.
    pub fn apply(&self, set: &dyn Fn(VarType, &[u32], &[f64]) -> Result<(), String>, time: f64, after_event: bool) -> Result<(), String> {
        for t in [VarType::Real, VarType::Integer, VarType::Enumeration, VarType::Boolean] {
            let chosen: Vec<&(VarType, u32, Vec<f64>, bool)> = self.signals.iter().filter(|s| s.0 == t).collect();
            if chosen.is_empty() {
                continue;
            }
            let vrs: Vec<u32> = chosen.iter().map(|s| s.1).collect();
            let values: Vec<f64> = chosen.iter().map(|s| self.value(&s.2, time, s.3, after_event)).collect();
            set(t, &vrs, &values)?;
        }
        Ok(())
    }
}

pub struct Options {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub rel_tol: Option<f64>,
}

pub fn read_opt(path: &Path) -> Result<Options, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut get = std::collections::HashMap::new();
    for line in text.lines() {
        if let Some((k, v)) = line.split_once(',') {
            if let Ok(x) = v.trim().parse::<f64>() {
                get.insert(k.trim().to_string(), x);
            }
        }
    }
    let need = |k: &str| get.get(k).copied().ok_or_else(|| format!("{}: no {k}", path.display()));
    let o = Options { start: need("StartTime")?, stop: need("StopTime")?, step: need("StepSize")?, rel_tol: get.get("RelTol").copied() };
    if !(o.step > 0.0) || !(o.stop > o.start) {
        return Err(format!("{}: need StepSize > 0 and StopTime > StartTime", path.display()));
    }
    Ok(o)
}

/// The files of one model in a cross-check folder.
pub struct ReferenceFiles {
    pub model: String,
    pub reference: PathBuf,
    pub input: Option<PathBuf>,
    pub options: PathBuf,
}

/// Finds `<Model>_ref.opt` in `dir`, preferring `preferred` names (modelIdentifier, FMU name).
pub fn find(dir: &Path, preferred: &[&str]) -> Result<ReferenceFiles, String> {
    let mut models: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix("_ref.opt").map(String::from))
        .collect();
    models.sort();
    let model = preferred
        .iter()
        .find(|p| models.iter().any(|m| m == *p))
        .map(|s| s.to_string())
        .or_else(|| if models.len() == 1 { models.first().cloned() } else { None })
        .ok_or_else(|| format!("{}: expected one <Model>_ref.opt (found {:?})", dir.display(), models))?;
    let input = dir.join(format!("{model}_in.csv"));
    Ok(ReferenceFiles {
        reference: dir.join(format!("{model}_ref.csv")),
        input: input.exists().then_some(input),
        options: dir.join(format!("{model}_ref.opt")),
        model,
    })
}

/// Result of one signal against its band.
pub struct SignalCheck {
    pub name: String,
    pub outliers: usize,
    pub samples: usize,
    /// Largest distance outside the band, and when (None: all inside).
    pub worst: Option<(f64, f64)>,
    /// Largest |result - reference| (reference interpolated at the result's times), and when.
    pub max_deviation: (f64, f64),
}

impl SignalCheck {
    pub fn outlier_fraction(&self) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            self.outliers as f64 / self.samples as f64
        }
    }
}

/// numpy.interp: linear, clamped to the end values; xp ascending.
fn interp(x: f64, xp: &[f64], fp: &[f64]) -> f64 {
    let n = xp.len();
    if n == 0 {
        return f64::NAN;
    }
    if x <= xp[0] {
        return fp[0];
    }
    if x >= xp[n - 1] {
        return fp[n - 1];
    }
    let j = xp.partition_point(|&v| v <= x); // xp[j-1] <= x < xp[j]
    let (a, b) = (j - 1, j);
    if xp[a] == x {
        return fp[a];
    }
    fp[a] + (x - xp[a]) * (fp[b] - fp[a]) / (xp[b] - xp[a])
}

/// fmpy 0.3 `cross_check.validate_signal(t, y, t_ref, y_ref, t_start, t_stop, num=1000, dx=21,
/// dy=0.1)`: the reference resampled on 1000 uniform points, a band of the min / max over 21
/// neighbouring points widened by 10 % of the reference's range (by 10 % of |value| for a
/// constant, 0.5 for zero); a sample of the result in [t_start, t_stop] outside it is an outlier.
pub fn validate_signal(name: &str, t: &[f64], y: &[f64], t_ref: &[f64], y_ref: &[f64], t_start: f64, t_stop: f64) -> SignalCheck {
    const NUM: usize = 1000;
    const DX: usize = 21;
    const DY: f64 = 0.1;
    let step = (t_stop - t_start) / (NUM - 1) as f64;
    let t_band: Vec<f64> = (0..NUM).map(|i| if i == NUM - 1 { t_stop } else { t_start + i as f64 * step }).collect();
    // Drop repeated time samples (keep the first), as fmpy does before interpolating.
    let keep: Vec<usize> = (0..t_ref.len()).filter(|&i| i == 0 || t_ref[i] - t_ref[i - 1] > 0.0).collect();
    let xr: Vec<f64> = keep.iter().map(|&i| t_ref[i]).collect();
    let yr: Vec<f64> = keep.iter().map(|&i| y_ref[i]).collect();
    let y_band: Vec<f64> = t_band.iter().map(|&x| interp(x, &xr, &yr)).collect();
    let lo = y_band.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = y_band.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w = if lo == hi {
        if lo == 0.0 {
            0.5
        } else {
            lo.abs() * DY
        }
    } else {
        (hi - lo) * DY
    };
    // scipy minimum/maximum_filter1d, size 21, mode "reflect": the window clamped to the array
    // gives the same extrema as the reflected one.
    let half = DX / 2;
    let filt = |f: fn(f64, f64) -> f64, init: f64| -> Vec<f64> {
        (0..NUM).map(|i| y_band[i.saturating_sub(half)..(i + half + 1).min(NUM)].iter().copied().fold(init, f)).collect()
    };
    let y_min: Vec<f64> = filt(f64::min, f64::INFINITY).iter().map(|v| v - w).collect();
    let y_max: Vec<f64> = filt(f64::max, f64::NEG_INFINITY).iter().map(|v| v + w).collect();
    let mut outliers = 0;
    let mut worst: Option<(f64, f64)> = None;
    let mut max_deviation = (0.0, t.first().copied().unwrap_or(0.0));
    for (&ti, &yi) in t.iter().zip(y) {
        if ti < t_start || ti > t_stop {
            continue;
        }
        let (a, b) = (interp(ti, &t_band, &y_min), interp(ti, &t_band, &y_max));
        let dev = (yi - interp(ti, &xr, &yr)).abs();
        if dev > max_deviation.0 {
            max_deviation = (dev, ti);
        }
        if yi < a || yi > b {
            outliers += 1;
            let outside = if yi < a { a - yi } else { yi - b };
            if worst.map_or(true, |(d, _)| outside > d) {
                worst = Some((outside, ti));
            }
        }
    }
    SignalCheck { name: name.to_string(), outliers, samples: t.len(), worst, max_deviation }
}

/// fmpy 0.3 `cross_check.validate_result`: Ok(all signal checks) or the first problem; a signal
/// fails with more than 10 % of its samples outside the band.
pub fn validate_result(result: &Table, reference: &Table, t_start: f64, t_stop: f64) -> Result<Vec<SignalCheck>, String> {
    if result.time.len() < 2 {
        return Err("the result must have at least two samples".into());
    }
    if result.time[0] > t_start {
        return Err(format!("the result starts at {} after the start time ({t_start} s)", result.time[0]));
    }
    if *result.time.last().unwrap() < t_stop {
        return Err(format!("the result ends at {} s before the stop time ({t_stop} s)", result.time.last().unwrap()));
    }
    for name in &reference.names {
        if !result.names.contains(name) {
            return Err(format!("variable \"{name}\" of the reference is missing in the result (only outputs are recorded)"));
        }
    }
    let mut checks = Vec::new();
    for (k, name) in result.names.iter().enumerate() {
        let Some(r) = reference.names.iter().position(|n| n == name) else { continue };
        checks.push(validate_signal(name, &result.time, &result.columns[k], &reference.time, &reference.columns[r], t_start, t_stop));
    }
    Ok(checks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_band_is_ten_percent_of_the_range_around_the_local_extrema() {
        // Reference: a ramp 0..10 over [0, 1]; band width w = 1 plus the 21-point window.
        let t: Vec<f64> = (0..=100).map(|i| i as f64 / 100.0).collect();
        let y: Vec<f64> = t.iter().map(|x| 10.0 * x).collect();
        let inside: Vec<f64> = y.iter().map(|v| v + 0.9).collect();
        assert_eq!(validate_signal("y", &t, &inside, &t, &y, 0.0, 1.0).outliers, 0);
        let outside: Vec<f64> = y.iter().map(|v| v + 1.3).collect();
        // +1.3 is inside only where the window's max (about 0.1 above) covers it: nowhere here.
        assert_eq!(validate_signal("y", &t, &outside, &t, &y, 0.0, 1.0).outliers, 101);
        // A constant zero reference: the band is +-0.5.
        let zero = vec![0.0; t.len()];
        let small: Vec<f64> = t.iter().map(|_| 0.4).collect();
        assert_eq!(validate_signal("y", &t, &small, &t, &zero, 0.0, 1.0).outliers, 0);
        // Samples outside [t_start, t_stop] are not counted but are in the denominator.
        let c = validate_signal("y", &t, &outside, &t, &y, 0.0, 0.5);
        assert_eq!((c.outliers, c.samples), (51, 101));
    }

    #[test]
    fn interp_is_numpys() {
        let xp = [0.0, 1.0, 1.0, 2.0];
        let fp = [0.0, 1.0, 5.0, 6.0];
        assert_eq!(interp(-1.0, &xp, &fp), 0.0);
        assert_eq!(interp(0.5, &xp, &fp), 0.5);
        assert_eq!(interp(3.0, &xp, &fp), 6.0);
        assert_eq!(interp(1.5, &xp, &fp), 5.5);
    }
}
