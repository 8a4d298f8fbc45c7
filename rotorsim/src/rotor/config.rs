//! Rotor description (`[model]` of a `fmu = "rotor"` description file; docs/ROTOR_CONFIG.md).
//!
//! Deserialized with serde (unknown keys and missing fields are errors), then checked by
//! [`RotorConfig::validate`], whose errors name the field and the value (`shaft[2].length = -0.1`).

use serde::Deserialize;

/// Beam theory of the shaft elements.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Theory {
    /// Bending only, translational inertia only.
    EulerBernoulli,
    /// Euler-Bernoulli with rotary inertia (and gyroscopics).
    Rayleigh,
    /// Rotary inertia and shear deformation.
    #[default]
    Timoshenko,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub name: String,
    /// Young's modulus [Pa].
    #[serde(rename = "E")]
    pub e: f64,
    /// Density [kg/m^3].
    pub rho: f64,
    /// Poisson's ratio.
    pub nu: f64,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShaftSegment {
    pub length: f64,
    pub outer_diameter: f64,
    #[serde(default)]
    pub inner_diameter: f64,
    /// Number of equal elements; absent when the description gives `node_x`.
    pub elements: Option<usize>,
    pub material: String,
    /// Axial force in the segment [N], tension positive (thesis 2.32: the axial-load stiffness).
    #[serde(default)]
    pub axial_force: f64,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Disk {
    pub name: Option<String>,
    /// 1-based node number.
    pub node: usize,
    pub mass: f64,
    #[serde(rename = "Id")]
    pub id: f64,
    #[serde(rename = "Ip")]
    pub ip: f64,
    /// Axial offset of the centre of mass from the node [m].
    #[serde(default)]
    pub offset: f64,
    /// Unbalance eccentricity [m] and phase [rad].
    #[serde(default)]
    pub eps: f64,
    #[serde(default)]
    pub eps_phase: f64,
}

/// A linear bearing on the translations of a node: force on the rotor at `node`
/// `-[k_zz k_zy; k_yz k_yy] [r_z; r_y]_s - [d_zz d_zy; d_yz d_yy] [v_z; v_y]_s + k_s [r_z; r_y]`,
/// where `_s` is the motion at `sensor_node` (default: `node`). With a sensor node and `k_s`
/// this is the PD-controlled magnetic bearing of thesis (2.43)-(2.45): PD law on the sensor
/// displacement, the magnet's negative stiffness `k_s` at the bearing node.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Bearing {
    pub node: usize,
    pub sensor_node: Option<usize>,
    /// Negative stiffness magnitude at `node` [N/m] (an AMB's `k_s`), >= 0.
    #[serde(default)]
    pub k_s: f64,
    pub k: Option<f64>,
    pub d: Option<f64>,
    pub kzz: Option<f64>,
    pub kyy: Option<f64>,
    #[serde(default)]
    pub kzy: f64,
    #[serde(default)]
    pub kyz: f64,
    pub dzz: Option<f64>,
    pub dyy: Option<f64>,
    #[serde(default)]
    pub dzy: f64,
    #[serde(default)]
    pub dyz: f64,
}

impl Bearing {
    /// Stiffness `[[k_zz, k_zy], [k_yz, k_yy]]`.
    pub fn stiffness(&self) -> [[f64; 2]; 2] {
        let k = self.k.unwrap_or(0.0);
        [[self.kzz.unwrap_or(k), self.kzy], [self.kyz, self.kyy.unwrap_or(k)]]
    }

    /// Damping `[[d_zz, d_zy], [d_yz, d_yy]]`.
    pub fn damping(&self) -> [[f64; 2]; 2] {
        let d = self.d.unwrap_or(0.0);
        [[self.dzz.unwrap_or(d), self.dzy], [self.dyz, self.dyy.unwrap_or(d)]]
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Amb,
    Sensor,
    Aux,
    Load,
    Disk,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Station {
    pub name: String,
    pub node: usize,
    pub role: Role,
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RotorConfig {
    #[serde(default)]
    pub theory: Theory,
    /// Transverse shear factor kappa; default from the section (hollow circular).
    pub shear_factor: Option<f64>,
    /// Internal (rotating) viscous damping coefficient eta_v [s] of the shaft (2.35).
    #[serde(default)]
    pub eta_v: f64,
    /// Internal hysteretic loss factor eta_h of the shaft (2.35); not implemented yet, must be 0.
    #[serde(default)]
    pub eta_h: f64,
    #[serde(default)]
    pub materials: Vec<Material>,
    /// Explicit node positions [m], ascending. With them, the shaft segments give lengths only
    /// and every segment end must be one of these positions; without, each segment has
    /// `elements` equal elements.
    pub node_x: Option<Vec<f64>>,
    #[serde(default)]
    pub shaft: Vec<ShaftSegment>,
    #[serde(default)]
    pub disks: Vec<Disk>,
    #[serde(default)]
    pub bearings: Vec<Bearing>,
    #[serde(default)]
    pub stations: Vec<Station>,
    /// Modal reduction of the time-domain model (the FMU); analyses use the full model.
    pub reduction: Option<ReductionConfig>,
    /// Auxiliary-bearing contacts the rotor FMU integrates itself (`[[model.contacts]]`).
    #[serde(default)]
    pub contacts: Vec<ContactConfig>,
}

/// `[[model.contacts]]`: an auxiliary bearing at an `aux` station, integrated inside the rotor
/// FMU (docs/CONTACT.md, "Contact inside the rotor FMU"). The keys are the parameter names of
/// the `contact` FMU; absent keys take the defaults of [`crate::contact`] (Keogh-Cole on
/// steel, `mu = 0.15`, `beta = 0.98` at 0.1 m/s).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Name of the station (role `aux`) the bearing surrounds.
    pub station: String,
    /// Radial clearance `s_c` [m].
    pub clearance: f64,
    pub mu: Option<f64>,
    #[serde(rename = "rz_AJ", default)]
    pub rz_aj: f64,
    #[serde(rename = "ry_AJ", default)]
    pub ry_aj: f64,
    #[serde(rename = "R_s")]
    pub journal_radius: Option<f64>,
    pub v_eps: Option<f64>,
    /// 1 Keogh-Cole (2.17), 2 linear penalty, 3 Hunt-Crossley (the `contact` FMU's `law`).
    pub law: Option<i64>,
    #[serde(rename = "E")]
    pub e_modulus: Option<f64>,
    pub nu: Option<f64>,
    #[serde(rename = "l_AJ")]
    pub length: Option<f64>,
    pub k_c: Option<f64>,
    pub n_c: Option<f64>,
    pub beta: Option<f64>,
    pub v_impact: Option<f64>,
    pub d_c: Option<f64>,
}

/// Penalty-law defaults, as in the `contact` FMU: the Keogh-Cole secant stiffness at 10 um
/// (10.6 kN / 10 um ~ 1e9 N/m) and the Hertzian exponent 3/2.
pub const DEFAULT_PENALTY_STIFFNESS: f64 = 1e9;
pub const DEFAULT_HUNT_CROSSLEY_EXPONENT: f64 = 1.5;

impl ContactConfig {
    /// The contact law parameters, defaults filled in; the error names the field.
    pub fn parameters(&self) -> Result<crate::contact::ContactParameters, String> {
        use crate::contact::{hysteretic_damping_for_restitution, ContactParameters, RadialLaw};
        let defaults = ContactParameters::disk();
        let RadialLaw::KeoghCole { e_modulus, poisson, length } = defaults.law else { unreachable!("the default law is Keogh-Cole") };
        let beta = self.beta.unwrap_or(crate::contact::THESIS_RESTITUTION);
        let v_impact = self.v_impact.unwrap_or(crate::contact::DEFAULT_IMPACT_SPEED);
        if !(beta.is_finite() && beta > 0.0 && beta <= 1.0) {
            return Err(format!("beta = {beta}: must lie in (0, 1]"));
        }
        positive("v_impact", v_impact)?;
        let k_c = self.k_c.unwrap_or(DEFAULT_PENALTY_STIFFNESS);
        let law = match self.law.unwrap_or(1) {
            1 => RadialLaw::KeoghCole { e_modulus: self.e_modulus.unwrap_or(e_modulus), poisson: self.nu.unwrap_or(poisson), length: self.length.unwrap_or(length) },
            2 => RadialLaw::Linear { stiffness: k_c },
            3 => RadialLaw::HuntCrossley { stiffness: k_c, exponent: self.n_c.unwrap_or(DEFAULT_HUNT_CROSSLEY_EXPONENT) },
            other => return Err(format!("law = {other}: must be 1 (Keogh-Cole), 2 (linear) or 3 (Hunt-Crossley)")),
        };
        let params = ContactParameters {
            clearance: self.clearance,
            centre: [self.rz_aj, self.ry_aj],
            journal_radius: self.journal_radius.unwrap_or(defaults.journal_radius),
            mu: self.mu.unwrap_or(defaults.mu),
            v_eps: self.v_eps.unwrap_or(defaults.v_eps),
            law,
            alpha_c: hysteretic_damping_for_restitution(beta, v_impact),
            d_c: self.d_c.unwrap_or(0.0),
        };
        params.validate().map_err(|e| e.to_string())?;
        Ok(params)
    }
}

/// `[model.reduction]`: `modes = N` or `cutoff_hz = f` (not both); absent: all modes.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReductionConfig {
    pub modes: Option<usize>,
    pub cutoff_hz: Option<f64>,
}

/// A name usable in FMU variable names (`<name>.Fz`): letters, digits, '_', no leading digit.
fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && !name.starts_with(|c: char| c.is_ascii_digit())
}

fn positive(field: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("{field} = {value}: must be a finite number > 0"))
    }
}

fn non_negative(field: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(format!("{field} = {value}: must be a finite number >= 0"))
    }
}

fn finite(field: &str, value: f64) -> Result<(), String> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("{field} = {value}: must be finite"))
    }
}

impl RotorConfig {
    /// Parses the `[model]` table of a description file.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let file: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        let model = file.get("model").ok_or("missing the [model] table")?.clone();
        let config: RotorConfig = model.try_into().map_err(|e: toml::de::Error| format!("[model]: {e}"))?;
        config.validate()?;
        Ok(config)
    }

    /// Number of nodes of the mesh.
    pub fn node_count(&self) -> usize {
        self.elements().len() + 1
    }

    /// The shaft elements in order: (index of their segment, length). Call after `validate`.
    pub fn elements(&self) -> Vec<(usize, f64)> {
        match &self.node_x {
            Some(x) => {
                // Each element belongs to the segment that contains its midpoint.
                let mut ends = Vec::with_capacity(self.shaft.len());
                let mut end = x[0];
                for s in &self.shaft {
                    end += s.length;
                    ends.push(end);
                }
                x.windows(2)
                    .map(|w| {
                        let mid = 0.5 * (w[0] + w[1]);
                        (ends.iter().position(|&e| mid < e).unwrap_or(self.shaft.len() - 1), w[1] - w[0])
                    })
                    .collect()
            }
            None => self
                .shaft
                .iter()
                .enumerate()
                .flat_map(|(i, s)| {
                    let n = s.elements.unwrap_or(0);
                    std::iter::repeat_n((i, s.length / n.max(1) as f64), n)
                })
                .collect(),
        }
    }

    /// Tolerance for matching segment ends to node positions: 1e-9 of the shaft length.
    fn position_tolerance(&self) -> f64 {
        1e-9 * self.shaft.iter().map(|s| s.length).sum::<f64>().max(1e-3)
    }

    fn validate_node_positions(&self, x: &[f64]) -> Result<(), String> {
        if x.len() < 2 {
            return Err(format!("node_x: {} position(s): give at least two, or use elements per segment", x.len()));
        }
        for (i, v) in x.iter().enumerate() {
            finite(&format!("node_x[{i}]"), *v)?;
            if i > 0 && *v <= x[i - 1] {
                return Err(format!("node_x[{i}] = {v}: must be greater than node_x[{}] = {}", i - 1, x[i - 1]));
            }
        }
        let tolerance = self.position_tolerance();
        let mut end = x[0];
        for (i, s) in self.shaft.iter().enumerate() {
            if s.elements.is_some() {
                return Err(format!("shaft[{i}].elements: give node_x or elements per segment, not both"));
            }
            end += s.length;
            let nearest = x.iter().cloned().min_by(|a, b| (a - end).abs().total_cmp(&(b - end).abs())).expect("two or more");
            if (nearest - end).abs() > tolerance {
                return Err(format!("shaft[{i}]: ends at x = {end} m, which is not in node_x (nearest: {nearest} m)"));
            }
        }
        let last = *x.last().expect("two or more");
        if (end - last).abs() > tolerance {
            return Err(format!("node_x: the last node is at {last} m but the shaft segments end at {end} m"));
        }
        Ok(())
    }

    /// Checks every value; the error names the field and the value.
    pub fn validate(&self) -> Result<(), String> {
        if self.shaft.is_empty() && self.disks.is_empty() {
            return Err("shaft: no segments and no disks: the rotor has no mass".into());
        }
        if let Some(kappa) = self.shear_factor {
            if !(kappa.is_finite() && kappa > 0.0 && kappa <= 1.0) {
                return Err(format!("shear_factor = {kappa}: must lie in (0, 1]"));
            }
        }
        non_negative("eta_v", self.eta_v)?;
        if self.eta_h != 0.0 {
            // Zorzi and Nelson's hysteretic model needs a damping part that depends on the whirl
            // frequency; with the circulatory part alone it would destabilise at any speed.
            return Err(format!("eta_h = {}: hysteretic internal damping is not implemented yet; use eta_v", self.eta_h));
        }
        for (i, m) in self.materials.iter().enumerate() {
            positive(&format!("materials[{i}].E"), m.e)?;
            positive(&format!("materials[{i}].rho"), m.rho)?;
            if !(m.nu.is_finite() && m.nu > -1.0 && m.nu < 0.5) {
                return Err(format!("materials[{i}].nu = {}: must lie in (-1, 0.5)", m.nu));
            }
            if self.materials[..i].iter().any(|o| o.name == m.name) {
                return Err(format!("materials[{i}].name = \"{}\": defined twice", m.name));
            }
        }
        for (i, s) in self.shaft.iter().enumerate() {
            positive(&format!("shaft[{i}].length"), s.length)?;
            positive(&format!("shaft[{i}].outer_diameter"), s.outer_diameter)?;
            non_negative(&format!("shaft[{i}].inner_diameter"), s.inner_diameter)?;
            if s.inner_diameter >= s.outer_diameter {
                return Err(format!(
                    "shaft[{i}].inner_diameter = {}: must be smaller than outer_diameter = {}",
                    s.inner_diameter, s.outer_diameter
                ));
            }
            finite(&format!("shaft[{i}].axial_force"), s.axial_force)?;
            match (s.elements, &self.node_x) {
                (Some(0), _) => return Err(format!("shaft[{i}].elements = 0: must be at least 1")),
                (None, None) => return Err(format!("shaft[{i}].elements: missing (the number of elements of the segment; or give node_x)")),
                _ => {}
            }
            if !self.materials.iter().any(|m| m.name == s.material) {
                return Err(format!("shaft[{i}].material = \"{}\": no such material", s.material));
            }
        }
        if let Some(x) = &self.node_x {
            if self.shaft.is_empty() {
                return Err("node_x: given without shaft segments".into());
            }
            self.validate_node_positions(x)?;
        }
        let nodes = self.node_count();
        let node_ok = |field: String, node: usize| -> Result<(), String> {
            if (1..=nodes).contains(&node) {
                Ok(())
            } else {
                Err(format!("{field} = {node}: the mesh has nodes 1 to {nodes}"))
            }
        };
        for (i, d) in self.disks.iter().enumerate() {
            node_ok(format!("disks[{i}].node"), d.node)?;
            if let Some(name) = &d.name {
                if !valid_name(name) {
                    return Err(format!("disks[{i}].name = \"{name}\": use letters, digits and '_', not starting with a digit"));
                }
                if self.disks[..i].iter().any(|o| o.name.as_deref() == Some(name)) {
                    return Err(format!("disks[{i}].name = \"{name}\": defined twice"));
                }
            }
            positive(&format!("disks[{i}].mass"), d.mass)?;
            non_negative(&format!("disks[{i}].Id"), d.id)?;
            non_negative(&format!("disks[{i}].Ip"), d.ip)?;
            finite(&format!("disks[{i}].offset"), d.offset)?;
            non_negative(&format!("disks[{i}].eps"), d.eps)?;
            finite(&format!("disks[{i}].eps_phase"), d.eps_phase)?;
        }
        for (i, b) in self.bearings.iter().enumerate() {
            node_ok(format!("bearings[{i}].node"), b.node)?;
            if let Some(sensor) = b.sensor_node {
                node_ok(format!("bearings[{i}].sensor_node"), sensor)?;
            }
            non_negative(&format!("bearings[{i}].k_s"), b.k_s)?;
            for (name, v) in [("k", b.k), ("d", b.d), ("kzz", b.kzz), ("kyy", b.kyy), ("dzz", b.dzz), ("dyy", b.dyy)] {
                if let Some(v) = v {
                    non_negative(&format!("bearings[{i}].{name}"), v)?;
                }
            }
            finite(&format!("bearings[{i}].kzy"), b.kzy)?;
            finite(&format!("bearings[{i}].kyz"), b.kyz)?;
            finite(&format!("bearings[{i}].dzy"), b.dzy)?;
            finite(&format!("bearings[{i}].dyz"), b.dyz)?;
        }
        if let Some(r) = &self.reduction {
            match (r.modes, r.cutoff_hz) {
                (Some(0), _) => return Err("reduction.modes = 0: must be at least 1".into()),
                (Some(_), Some(_)) => return Err("reduction: give modes or cutoff_hz, not both".into()),
                (None, Some(f)) => positive("reduction.cutoff_hz", f)?,
                _ => {}
            }
        }
        for (i, s) in self.stations.iter().enumerate() {
            node_ok(format!("stations[{i}].node"), s.node)?;
            if !valid_name(&s.name) {
                return Err(format!("stations[{i}].name = \"{}\": use letters, digits and '_', not starting with a digit", s.name));
            }
            if s.name == "base" {
                return Err(format!("stations[{i}].name = \"base\": reserved for the housing motion inputs (base.rz, ...)"));
            }
            if self.stations[..i].iter().any(|o| o.name == s.name) {
                return Err(format!("stations[{i}].name = \"{}\": defined twice", s.name));
            }
        }
        for (i, c) in self.contacts.iter().enumerate() {
            match self.stations.iter().find(|s| s.name == c.station) {
                None => return Err(format!("contacts[{i}].station = \"{}\": no such station", c.station)),
                Some(s) if s.role != Role::Aux => {
                    return Err(format!("contacts[{i}].station = \"{}\": the station's role is {:?}, a contact needs role \"aux\"", c.station, s.role))
                }
                Some(_) => {}
            }
            if self.contacts[..i].iter().any(|o| o.station == c.station) {
                return Err(format!("contacts[{i}].station = \"{}\": two contacts on one station", c.station));
            }
            c.parameters().map_err(|e| format!("contacts[{i}]: {e}"))?;
        }
        Ok(())
    }
}
