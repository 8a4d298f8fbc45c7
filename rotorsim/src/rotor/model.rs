//! Assembled rotor model (thesis 2.3.4-2.3.6, eqs. 2.37-2.49):
//! `M q'' + (C + Omega G) q' + K q = f`.
//!
//! DOFs per node, in this order: `r_z, psi_z, r_y, psi_y` (docs/ROTOR_CONFIG.md): `psi_z` is the
//! tilt of the cross-section in the x-z plane, positive like `dr_z/dx` (SPEC's `phi_y = -psi_z`),
//! `psi_y` the tilt in the x-y plane, positive like `dr_y/dx` (`phi_z = psi_y`).
//!
//! # Spin sense and the gyroscopic matrix
//! A positive `Omega` turns the rotor from +z towards +y (the thesis's `phi_x' = -Omega` about
//! x, eq. 2.30; its unbalance forces `F_z ~ cos`, `F_y ~ sin`). The angular momentum of a disk is
//! then `H = -I_p Omega n + I_d omega_perp` with `n = (1, psi_y, psi_z)` its axis, and Euler's law
//! with the virtual work of the tilts (`delta theta_y = -delta psi_z`, `delta theta_z =
//! delta psi_y`) gives
//!
//! `I_d psi_z'' + I_p Omega psi_y' = Q_psi_z`, `I_d psi_y'' - I_p Omega psi_z' = Q_psi_y`,
//!
//! so `G[psi_z, psi_y] = +I_p`, `G[psi_y, psi_z] = -I_p` (skew). A forward whirl (same sense as
//! the spin) then stiffens with speed, as it must; tests check the split against closed forms.
//!
//! DOFs without mass and stiffness (the tilts of a point-mass rotor without shaft) are removed.

use super::config::{RotorConfig, Role};
use super::element::BeamElement;
use faer::Mat;

/// Offsets of the four DOFs within a node.
pub const RZ: usize = 0;
pub const PSI_Z: usize = 1;
pub const RY: usize = 2;
pub const PSI_Y: usize = 3;
pub const DOFS_PER_NODE: usize = 4;

/// A named place on the rotor with the indices of its translations among the active DOFs.
#[derive(Clone, Debug, PartialEq)]
pub struct StationDofs {
    pub name: String,
    pub node: usize,
    pub role: Role,
    pub rz: usize,
    pub ry: usize,
}

/// A disk's unbalance: where it acts and how large it is.
#[derive(Clone, Debug, PartialEq)]
pub struct UnbalanceSource {
    pub name: Option<String>,
    pub node: usize,
    pub mass: f64,
    pub eps: f64,
    pub eps_phase: f64,
    /// Axial offset of the centre of mass: the force also gives a moment `offset F` on the tilt.
    pub offset: f64,
}

#[derive(Clone, Debug)]
pub struct RotorModel {
    pub node_x: Vec<f64>,
    pub mass: Mat<f64>,
    pub damping: Mat<f64>,
    pub stiffness: Mat<f64>,
    /// Skew; multiplied by Omega.
    pub gyroscopic: Mat<f64>,
    /// Skew circulatory matrix of the shaft's internal damping (2.35)-(2.36), multiplied by
    /// [`RotorModel::circulatory_factor`]: `K_c[z, y] = +K_b`, `K_c[y, z] = -K_b`.
    pub circulatory: Mat<f64>,
    pub eta_v: f64,
    /// Full DOF index (4 per node) of each active DOF.
    pub active: Vec<usize>,
    pub stations: Vec<StationDofs>,
    pub unbalances: Vec<UnbalanceSource>,
    pub total_mass: f64,
    /// Force on each active DOF per unit motion of the housing (2.50)-(2.53), in the order
    /// [`BASE_MOTION`]: the bearings act on the rotor's displacement relative to the base, so a
    /// housing translation `u_b` and velocity `v_b` add `K_b u_b + D_b v_b` to the rotor in
    /// absolute coordinates. Only bearings are attached to the base.
    pub base_influence: [Vec<f64>; 4],
}

/// The housing motions a rotor model responds to, in the order of
/// [`RotorModel::base_influence`]: translation along z and y [m], velocity along z and y [m/s].
pub const BASE_MOTION: [&str; 4] = ["rz", "ry", "vz", "vy"];

fn add4(m: &mut Mat<f64>, dofs: [usize; 4], e: &[[f64; 4]; 4], sign: f64, cols: [usize; 4]) {
    for r in 0..4 {
        for c in 0..4 {
            m[(dofs[r], cols[c])] += sign * e[r][c];
        }
    }
}

impl RotorModel {
    /// Assembles the model; `config` must have passed [`RotorConfig::validate`].
    pub fn assemble(config: &RotorConfig) -> Result<Self, String> {
        config.validate()?;
        let nodes = config.node_count();
        let n = DOFS_PER_NODE * nodes;
        let mut mass = Mat::<f64>::zeros(n, n);
        let mut stiffness = Mat::<f64>::zeros(n, n);
        let mut damping = Mat::<f64>::zeros(n, n);
        let mut gyroscopic = Mat::<f64>::zeros(n, n);
        let mut circulatory = Mat::<f64>::zeros(n, n);
        let mut node_x = vec![0.0];
        let mut total_mass = 0.0;
        let mut base_influence: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n]);
        let mut element = 0;
        if let Some(x) = &config.node_x {
            node_x[0] = x[0];
        }
        for (segment_index, l) in config.elements() {
            let segment = &config.shaft[segment_index];
            let material = config.materials.iter().find(|m| m.name == segment.material).expect("validated");
            let beam = BeamElement::new(segment, material, l, config.theory, config.shear_factor);
            {
                let (a, b) = (DOFS_PER_NODE * element, DOFS_PER_NODE * (element + 1));
                let z = [a + RZ, a + PSI_Z, b + RZ, b + PSI_Z];
                let y = [a + RY, a + PSI_Y, b + RY, b + PSI_Y];
                for plane in [z, y] {
                    add4(&mut mass, plane, &beam.mass, 1.0, plane);
                    add4(&mut stiffness, plane, &beam.stiffness, 1.0, plane);
                    // Internal viscous damping acts on the deformation rate seen in the
                    // rotating frame (2.35): eta_v K_b as damping in the fixed frame ...
                    add4(&mut damping, plane, &beam.bending, config.eta_v, plane);
                }
                // ... plus a circulatory force. With r = w_z + j w_y and the rotating-frame
                // coordinate r e^{-j Omega t}, F = -eta_v K_b (r' - j Omega r): the term
                // +j Omega eta_v K_b r is -Omega eta_v K_b w_y on z and +Omega eta_v K_b w_z on y.
                add4(&mut circulatory, z, &beam.bending, 1.0, y);
                add4(&mut circulatory, y, &beam.bending, -1.0, z);
                // Gyroscopic coupling, sign derived in the module documentation.
                add4(&mut gyroscopic, z, &beam.polar, 1.0, y);
                add4(&mut gyroscopic, y, &beam.polar, -1.0, z);
                total_mass += beam.mass_per_length * l;
                let x = *node_x.last().unwrap() + l;
                node_x.push(x);
                element += 1;
            }
        }
        for disk in &config.disks {
            let base = DOFS_PER_NODE * (disk.node - 1);
            // Centre of mass at x_node + offset: w_cm = w + offset psi (thin rigid disk).
            let o = disk.offset;
            for (w, psi) in [(base + RZ, base + PSI_Z), (base + RY, base + PSI_Y)] {
                mass[(w, w)] += disk.mass;
                mass[(w, psi)] += disk.mass * o;
                mass[(psi, w)] += disk.mass * o;
                mass[(psi, psi)] += disk.id + disk.mass * o * o;
            }
            gyroscopic[(base + PSI_Z, base + PSI_Y)] += disk.ip;
            gyroscopic[(base + PSI_Y, base + PSI_Z)] -= disk.ip;
            total_mass += disk.mass;
        }
        for bearing in &config.bearings {
            // The force acts at `node`; the spring and damper act on the displacement measured
            // at `sensor_node` (non-collocated PD bearing, thesis 2.43-2.45), by default `node`.
            let base = DOFS_PER_NODE * (bearing.node - 1);
            let rows = [base + RZ, base + RY];
            let sensed = DOFS_PER_NODE * (bearing.sensor_node.unwrap_or(bearing.node) - 1);
            let cols = [sensed + RZ, sensed + RY];
            let (k, d) = (bearing.stiffness(), bearing.damping());
            for r in 0..2 {
                for c in 0..2 {
                    stiffness[(rows[r], cols[c])] += k[r][c];
                    damping[(rows[r], cols[c])] += d[r][c];
                    // F = -k (r - u_b) - d (v - v_b): the base terms, +k u_b + d v_b.
                    base_influence[c][rows[r]] += k[r][c];
                    base_influence[2 + c][rows[r]] += d[r][c];
                }
                // The magnet's negative stiffness acts at the node itself: F = +k_s (r - u_b).
                stiffness[(rows[r], rows[r])] -= bearing.k_s;
                base_influence[r][rows[r]] -= bearing.k_s;
            }
        }

        // Remove DOFs that have neither mass nor stiffness (point-mass rotors).
        let row_empty = |m: &Mat<f64>, i: usize| (0..n).all(|j| m[(i, j)] == 0.0 && m[(j, i)] == 0.0);
        let active: Vec<usize> = (0..n).filter(|&i| !(row_empty(&mass, i) && row_empty(&stiffness, i))).collect();
        for &i in &active {
            if mass[(i, i)] <= 0.0 {
                return Err(format!(
                    "node {}: the {} DOF has stiffness but no mass (singular mass matrix); add a shaft or disk inertia there",
                    i / DOFS_PER_NODE + 1,
                    ["r_z", "psi_z", "r_y", "psi_y"][i % DOFS_PER_NODE]
                ));
            }
        }
        let pick = |m: &Mat<f64>| Mat::<f64>::from_fn(active.len(), active.len(), |r, c| m[(active[r], active[c])]);
        let position = |full: usize| -> Result<usize, String> {
            active.iter().position(|&a| a == full).ok_or_else(|| format!("node {}: its translations are not part of the model", full / DOFS_PER_NODE + 1))
        };
        let mut stations = Vec::new();
        for s in &config.stations {
            let base = DOFS_PER_NODE * (s.node - 1);
            stations.push(StationDofs { name: s.name.clone(), node: s.node, role: s.role, rz: position(base + RZ)?, ry: position(base + RY)? });
        }
        let unbalances = config
            .disks
            .iter()
            .map(|d| UnbalanceSource { name: d.name.clone(), node: d.node, mass: d.mass, eps: d.eps, eps_phase: d.eps_phase, offset: d.offset })
            .collect();
        let model = RotorModel {
            node_x,
            mass: pick(&mass),
            damping: pick(&damping),
            stiffness: pick(&stiffness),
            gyroscopic: pick(&gyroscopic),
            circulatory: pick(&circulatory),
            eta_v: config.eta_v,
            active: active.clone(),
            stations,
            unbalances,
            total_mass,
            base_influence: base_influence.map(|b| active.iter().map(|&i| b[i]).collect()),
        };
        Ok(model)
    }

    /// Factor of the circulatory matrix at speed `omega`: `eta_v Omega` (the viscous part of
    /// Zorzi and Nelson's model, 2.35; the hysteretic part is refused by the validation).
    pub fn circulatory_factor(&self, omega: f64) -> f64 {
        self.eta_v * omega
    }

    /// Stiffness at speed `omega`, including the circulatory term of internal damping.
    pub fn stiffness_at(&self, omega: f64) -> Mat<f64> {
        let f = self.circulatory_factor(omega);
        if f == 0.0 {
            return self.stiffness.clone();
        }
        let n = self.dof_count();
        Mat::<f64>::from_fn(n, n, |r, c| self.stiffness[(r, c)] + f * self.circulatory[(r, c)])
    }

    pub fn dof_count(&self) -> usize {
        self.active.len()
    }

    /// Index among the active DOFs of DOF `offset` (`RZ`, `PSI_Z`, ...) of 1-based `node`.
    pub fn dof(&self, node: usize, offset: usize) -> Option<usize> {
        let full = DOFS_PER_NODE * (node - 1) + offset;
        self.active.iter().position(|&a| a == full)
    }

    pub fn station(&self, name: &str) -> Option<&StationDofs> {
        self.stations.iter().find(|s| s.name == name)
    }

    /// A copy with the translations of the given 1-based nodes held at zero (pinned supports
    /// for analytic comparisons): their rows and columns are removed.
    pub fn with_pinned_nodes(&self, nodes: &[usize]) -> RotorModel {
        let fixed: Vec<usize> = nodes.iter().flat_map(|&n| [self.dof(n, RZ), self.dof(n, RY)]).flatten().collect();
        let keep: Vec<usize> = (0..self.dof_count()).filter(|i| !fixed.contains(i)).collect();
        let pick = |m: &Mat<f64>| Mat::<f64>::from_fn(keep.len(), keep.len(), |r, c| m[(keep[r], keep[c])]);
        RotorModel {
            node_x: self.node_x.clone(),
            mass: pick(&self.mass),
            damping: pick(&self.damping),
            stiffness: pick(&self.stiffness),
            gyroscopic: pick(&self.gyroscopic),
            circulatory: pick(&self.circulatory),
            eta_v: self.eta_v,
            active: keep.iter().map(|&i| self.active[i]).collect(),
            stations: Vec::new(),
            unbalances: self.unbalances.clone(),
            total_mass: self.total_mass,
            base_influence: self.base_influence.clone().map(|b| keep.iter().map(|&i| b[i]).collect()),
        }
    }

    /// Unbalance force amplitudes as complex phasors at speed `omega` (constant speed): the
    /// force is `Re(F e^{j Omega t})` with `F_z = m eps Omega^2 e^{j beta}` and
    /// `F_y = -j m eps Omega^2 e^{j beta}` (thesis 2.41-2.42: `F_z ~ cos(Omega t + beta)`,
    /// `F_y ~ sin(Omega t + beta)`). Returns (real, imaginary) parts per active DOF.
    pub fn unbalance_phasor(&self, omega: f64) -> (Vec<f64>, Vec<f64>) {
        let n = self.dof_count();
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        for u in &self.unbalances {
            let f = u.mass * u.eps * omega * omega;
            let (s, c) = u.eps_phase.sin_cos();
            let entries = [(RZ, PSI_Z, f * c, f * s), (RY, PSI_Y, f * s, -f * c)];
            for (w, psi, fr, fi) in entries {
                if let Some(i) = self.dof(u.node, w) {
                    re[i] += fr;
                    im[i] += fi;
                }
                if let Some(i) = self.dof(u.node, psi) {
                    re[i] += u.offset * fr;
                    im[i] += u.offset * fi;
                }
            }
        }
        (re, im)
    }
}
