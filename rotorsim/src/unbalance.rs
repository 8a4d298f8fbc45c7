//! Unbalance compensation (thesis 5.1.1, (5.1)-(5.6)) and the influence coefficients of
//! non-collocated recovery (5.8)-(5.10), from the models (SPEC.md section 10).
//!
//! Complex amplitudes are rotating-frame quantities, `w = (q_z + j q_y) e^{-j phi}`: a constant
//! `w` is a synchronous forward orbit. Forces are forces on the rotor (SPEC 2); the thesis's
//! `F_MB` (5.5) is a reaction force: its `F_a = F_MB` is, as a force on the rotor,
//! `F_a = -eps (j Omega d + k)`, the value of Table 5.1.

use crate::rotor::model::{RotorModel, StationDofs};
use crate::rotor::modal::harmonic_response;
use faer::c64;

/// A rigid disk on an isotropic spring-damper (thesis 4.3, 5.1): mass `m` [kg], damping `d`
/// [N s/m], stiffness `k` [N/m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskSystem {
    pub m: f64,
    pub d: f64,
    pub k: f64,
}

/// The synchronous forces of a disk with eccentricity `eps` (complex: magnitude and
/// rotating-frame angle) at speed `omega`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Compensation {
    /// Unbalance force `F_u = eps m Omega^2`.
    pub unbalance: c64,
    /// Compensation force for force-free rotation (5.4)-(5.6), `F_a = -eps (j Omega d + k)`.
    pub compensation: c64,
    /// Total synchronous disturbance with compensation, `F_d = F_u + F_a` (Table 5.1).
    pub disturbance: c64,
}

impl DiskSystem {
    /// Dynamic stiffness `-Omega^2 m + j Omega d + k`, the inverse of (5.1).
    pub fn dynamic_stiffness(&self, omega: f64) -> c64 {
        c64::new(self.k - omega * omega * self.m, omega * self.d)
    }

    /// (5.2): the eccentricity from the measured rotating-frame displacement `w`.
    pub fn eccentricity(&self, omega: f64, w: c64) -> c64 {
        w * self.dynamic_stiffness(omega) / (self.m * omega * omega)
    }

    /// (5.3)-(5.4): the force that moves the orbit from `w` to `-eps` (rotation about the mass
    /// centre), `F_a = -(eps + w)(-Omega^2 m + j Omega d + k)` with `eps` from (5.2).
    pub fn compensation_from_displacement(&self, omega: f64, w: c64) -> c64 {
        -(self.eccentricity(omega, w) + w) * self.dynamic_stiffness(omega)
    }

    /// (5.5)-(5.6) and Table 5.1 for a known eccentricity.
    pub fn compensation(&self, omega: f64, eps: c64) -> Compensation {
        let unbalance = eps * (self.m * omega * omega);
        let compensation = -eps * c64::new(self.k, omega * self.d);
        Compensation { unbalance, compensation, disturbance: unbalance + compensation }
    }
}

/// Rotating-frame receptance from a synchronous forward-rotating force at station `from` to the
/// displacement at station `to`, at speed `omega`: the force `Re(F e^{j Omega t})` along z and
/// `Re(-j F e^{j Omega t})` along y (i.e. `F_z + j F_y = F e^{j Omega t}`), and the forward
/// part `(X_z + j X_y) / 2` of the response (the whole response for an isotropic rotor).
pub fn forward_receptance(model: &RotorModel, omega: f64, from: &StationDofs, to: &StationDofs) -> c64 {
    let mut force = vec![c64::new(0.0, 0.0); model.dof_count()];
    force[from.rz] = c64::new(1.0, 0.0);
    force[from.ry] = c64::new(0.0, -1.0);
    let x = harmonic_response(model, omega, omega, &force);
    (x[to.rz] + c64::new(0.0, 1.0) * x[to.ry]) * 0.5
}

/// The transfer functions of (5.8)-(5.10) at speed `omega`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InfluenceCoefficients {
    /// `H_AJ,AJ`: contact station to itself [m/N].
    pub contact_contact: c64,
    /// `H_AJ,MB`: actuator station to contact station [m/N].
    pub contact_actuator: c64,
    /// `H_r = H_AJ,AJ / H_AJ,MB` (5.10): `F_r = -H_r F_d` cancels `F_d` at the contact station.
    pub h_r: c64,
}

/// (5.10) from the model; errors name a missing station.
pub fn influence_coefficients(model: &RotorModel, omega: f64, contact: &str, actuator: &str) -> Result<InfluenceCoefficients, String> {
    let station = |name: &str| model.station(name).ok_or_else(|| format!("no station \"{name}\" in the rotor model"));
    let (aj, mb) = (station(contact)?, station(actuator)?);
    let contact_contact = forward_receptance(model, omega, aj, aj);
    let contact_actuator = forward_receptance(model, omega, mb, aj);
    Ok(InfluenceCoefficients { contact_contact, contact_actuator, h_r: contact_contact / contact_actuator })
}

#[cfg(test)]
mod tests {
    use super::*;

    const DISK: DiskSystem = DiskSystem { m: 50.0, d: 1400.0, k: 1.0e6 };

    #[test]
    fn compensation_from_displacement_equals_the_closed_form() {
        // (5.4) from a displacement that (5.1) gives for a known eccentricity equals (5.6).
        let omega = 240.0;
        let eps = c64::new(0.1e-3, -0.2e-3);
        let w = eps * (DISK.m * omega * omega) / DISK.dynamic_stiffness(omega);
        let from_w = DISK.compensation_from_displacement(omega, w);
        let closed = DISK.compensation(omega, eps).compensation;
        assert!((from_w - closed).norm() < 1e-9 * closed.norm(), "{from_w:?} vs {closed:?}");
        assert!((DISK.eccentricity(omega, w) - eps).norm() < 1e-15);
    }
}
