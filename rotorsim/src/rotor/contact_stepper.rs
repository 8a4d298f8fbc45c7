//! Auxiliary-bearing contact integrated inside the rotor (issue 4 part 3; docs/CONTACT.md,
//! "Contact inside the rotor FMU"; thesis 2.2.4, eqs. 2.17-2.21).
//!
//! # Why inside
//! Through a master, the contact force is held over each communication step; that multiplies
//! every rebound speed by about `exp(pi h omega_c / 4)` (docs/CONTACT.md), which exceeds the
//! designed loss `1 - beta = 0.02` unless `h ~ 1e-7 s`. Here the force is applied inside the step
//! on sub-steps sized from the contact stiffness.
//!
//! # Scheme: Strang splitting, exact linear flow + implicit-midpoint contact kick
//! The modal model `x' = A(Omega) x + [0; p(t) + Phi_c^T F_c]` splits into the linear part,
//! integrated exactly by [`RotorStepper`] (with the held inputs and the rotating unbalance), and
//! the contact force, which acts on the velocities only (mass-normalised modes: a force `F` at a
//! station changes `eta'` by `Phi_s^T F dt`). One sub-step of length `dt` is
//! `drift(dt/2) kick(dt) drift(dt/2)`; consecutive half drifts merge, so `n` sub-steps cost
//! `n + 1` exact flows. The kick is implicit midpoint in the station velocities,
//! `dV_i = sum_j G_ij F_j(r_j, v_j + dV_j / 2) dt`, `G_ij = Phi_i Phi_j^T` (the 2x2 station
//! mobilities), solved by fixed-point iteration (contraction `dt d_eff / m_eff ~ 1e-3 .. 1e-1`).
//!
//! Why this integrator: the linear part (bearings, gyroscopics, up to the highest retained mode)
//! stays exact at any sub-step, so only the contact frequency `omega_c = sqrt(k_c / m_eff)`
//! limits the sub-step; the splitting is symmetric (second order, time-reversible for the
//! elastic force), so the elastic contact energy is not pumped up from impact to impact as in
//! the explicit coupling; and the kick changes the kinetic energy by exactly
//! `sum_j F_j . v_avg_j dt`, the work recorded in [`ContactRotorStepper::contact_work`]: energy
//! bookkeeping closes to rounding. An implicit Runge-Kutta method on the full modal state would
//! cost a factorisation per sub-step and lose the exactness of the linear part.
//!
//! # Sub-step sizes, onset and release
//! Every sub-step is `h / 2^k` (a ladder of cached step matrices, no allocation in steady
//! stepping; sums of such sub-steps land exactly on `t + h` in floating point).
//! - Free flight is checked on chunks of `h / 2^L`, `L` the smallest with
//!   `(h / 2^L) omega_check <= 1`, `omega_check = max(|Omega|, highest retained frequency)`: each
//!   chunk is one exact flow; the station orbit is interpolated by cubic Hermite through the
//!   positions and velocities at both ends (error ~ `(omega tau)^4 / 384` of the amplitude,
//!   3e-3 at `omega tau = 1`), sampled at a quarter, half and three quarters; a chunk whose end
//!   or samples come within [`GAP_MARGIN`] of the clearance is redone in contact mode. This finds
//!   an orbit that crosses the clearance and comes back within one step.
//! - In contact mode the chunk is sub-stepped at `dt = tau / 2^k`, `k` the smallest with
//!   `dt omega_ref <= phase / 2` (`omega_ref` from the stiffness at 1 % of the clearance,
//!   `phase` = [`DEFAULT_PHASE_PER_SUB_STEP`]). Before the gap closes the kick is zero and the
//!   flow exact, so onset (and release) are located to within one sub-step `dt` by bisection-free
//!   root bracketing on the gap at the sub-step midpoints. If at a kick `dt sqrt(k(u) (1 +
//!   alpha_c u') / m_eff)` exceeds `phase` (a deeper impact than the reference), or the kick's
//!   fixed point does not converge, the chunk restarts from its first state with `dt / 2`, down
//!   to [`MAX_REFINEMENTS`] halvings; beyond that, or for a penetration beyond the law's range or
//!   a non-finite state, the step fails and the state is the one before the step.

use super::reduced::RotorStepper;
use crate::contact::{Contact, ContactForce, RadialLaw};

/// Largest `dt omega_c` of a contact sub-step (accuracy, not stability: the splitting is stable to
/// 2). 0.05 resolves an impact by `pi / 0.05 ~ 60` sub-steps; the restitution error this leaves
/// is measured in `rotorsim/tests/rotor_contact.rs`.
pub const DEFAULT_PHASE_PER_SUB_STEP: f64 = 0.05;
/// Halvings of the contact sub-step allowed beyond its reference size before a step fails.
pub const MAX_REFINEMENTS: u32 = 8;
/// A free-flight chunk whose interpolated orbit comes within this fraction of the clearance is
/// redone in contact mode (covers the Hermite interpolation error, 3e-3 of the amplitude).
pub const GAP_MARGIN: f64 = 0.01;
/// Fixed-point iterations of one implicit kick.
const KICK_ITERATIONS: usize = 60;

/// One auxiliary bearing at a station of the reduced rotor.
#[derive(Clone, Debug)]
pub struct StationContact {
    pub contact: Contact,
    /// Mode-shape rows of the station's r_z and r_y (N each).
    shape_z: Vec<f64>,
    shape_y: Vec<f64>,
    /// Apparent mass at the station, `1 / sum phi^2`, the smaller of the two directions [kg].
    pub apparent_mass: f64,
    /// Contact frequency `sqrt(k(0.01 s_c) / m_eff)` [rad/s] that sets the sub-step.
    pub reference_frequency: f64,
    /// Deepest penetration the law describes (Keogh-Cole: its validity limit; penalty laws: the
    /// clearance) [m]; deeper is a failed step.
    pub max_penetration: f64,
}

/// Work counters of the last step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStats {
    /// Exact linear flows (free chunks and contact drifts).
    pub flows: usize,
    /// Contact sub-steps (kicks, zero or not).
    pub sub_steps: usize,
    /// Kicks with a nonzero force.
    pub contact_kicks: usize,
    /// Chunks redone with a halved sub-step.
    pub refinements: usize,
}

enum KickError {
    /// Sub-step too coarse for this contact state: halve it.
    Refine,
    Fatal(String),
}

/// The rotor with its auxiliary-bearing contacts (module documentation).
pub struct ContactRotorStepper {
    pub linear: RotorStepper,
    pub contacts: Vec<StationContact>,
    /// `G_ij = Phi_i Phi_j^T`, row-major over contact pairs.
    mobility: Vec<[[f64; 2]; 2]>,
    /// Contact state at the end of the last step (for the outputs).
    pub forces: Vec<ContactForce>,
    /// Work done on the rotor by all contact forces since the start [J].
    pub contact_work: f64,
    /// Impulse `int F dt` of each contact force on the rotor since the start [N s].
    pub impulse: Vec<[f64; 2]>,
    pub stats: StepStats,
    /// Largest `dt omega_c` of a contact sub-step.
    pub phase_per_sub_step: f64,
    highest_frequency: f64,
    // Scratch (preallocated: stepping allocates nothing).
    step_start: Vec<f64>,
    chunk_start: Vec<f64>,
    chunk_motion: Vec<[f64; 4]>,
    impulse_start: Vec<[f64; 2]>,
    impulse_chunk: Vec<[f64; 2]>,
    kick_force: Vec<[f64; 2]>,
    kick_velocity: Vec<[f64; 2]>,
    kick_motion: Vec<[f64; 4]>,
    active: Vec<bool>,
}

/// Held inputs of one communication step.
#[derive(Clone, Copy)]
pub struct StepInputs<'a> {
    pub omega: f64,
    pub omega_dot: f64,
    pub modal_force: &'a [f64],
    pub unbalance: &'a [(f64, f64)],
    /// Housing motion `[rz, ry, vz, vy]` (the rings move with it).
    pub housing: [f64; 4],
}

impl ContactRotorStepper {
    /// `contacts`: the contact and the active DOF indices `(rz, ry)` of its station.
    pub fn new(linear: RotorStepper, contacts: Vec<(Contact, usize, usize)>) -> Self {
        let n = linear.rotor.modes;
        let b = &linear.rotor.basis;
        let contacts: Vec<StationContact> = contacts
            .into_iter()
            .map(|(contact, rz, ry)| {
                let shape_z: Vec<f64> = (0..n).map(|k| b[(rz, k)]).collect();
                let shape_y: Vec<f64> = (0..n).map(|k| b[(ry, k)]).collect();
                let sum = |s: &[f64]| s.iter().map(|x| x * x).sum::<f64>();
                let apparent_mass = 1.0 / sum(&shape_z).max(sum(&shape_y));
                let p = contact.parameters();
                let max_penetration = match p.law {
                    RadialLaw::KeoghCole { e_modulus, poisson, length } => crate::contact::KeoghCole::new(e_modulus, poisson, length, p.clearance).penetration_limit(),
                    _ => p.clearance,
                };
                let reference_frequency = (contact.stiffness(0.01 * p.clearance) / apparent_mass).sqrt();
                StationContact { contact, shape_z, shape_y, apparent_mass, reference_frequency, max_penetration }
            })
            .collect();
        let count = contacts.len();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let mut mobility = Vec::with_capacity(count * count);
        for i in &contacts {
            for j in &contacts {
                mobility.push([[dot(&i.shape_z, &j.shape_z), dot(&i.shape_z, &j.shape_y)], [dot(&i.shape_y, &j.shape_z), dot(&i.shape_y, &j.shape_y)]]);
            }
        }
        let highest_frequency = linear.rotor.frequencies.iter().cloned().fold(0.0, f64::max);
        let size = linear.state().len();
        ContactRotorStepper {
            linear,
            contacts,
            mobility,
            forces: vec![ContactForce::default(); count],
            contact_work: 0.0,
            impulse: vec![[0.0; 2]; count],
            stats: StepStats::default(),
            phase_per_sub_step: DEFAULT_PHASE_PER_SUB_STEP,
            highest_frequency,
            step_start: vec![0.0; size],
            chunk_start: vec![0.0; size],
            chunk_motion: vec![[0.0; 4]; count],
            impulse_start: vec![[0.0; 2]; count],
            impulse_chunk: vec![[0.0; 2]; count],
            kick_force: vec![[0.0; 2]; count],
            kick_velocity: vec![[0.0; 2]; count],
            kick_motion: vec![[0.0; 4]; count],
            active: vec![false; count],
        }
    }

    /// Absolute `[rz, ry, vz, vy]` of contact `j`'s station.
    fn motion(&self, j: usize) -> [f64; 4] {
        let c = &self.contacts[j];
        let (eta, rate) = self.linear.state().split_at(self.linear.rotor.modes);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        [dot(&c.shape_z, eta), dot(&c.shape_y, eta), dot(&c.shape_z, rate), dot(&c.shape_y, rate)]
    }

    /// Radial distance of a point from ring `j`'s centre, relative to the housing.
    fn radius(&self, j: usize, housing: [f64; 4], z: f64, y: f64) -> f64 {
        let centre = self.contacts[j].contact.parameters().centre;
        (z - housing[0] - centre[0]).hypot(y - housing[1] - centre[1])
    }

    /// Re-evaluates the contact outputs from the current state (after a restore or a changed
    /// housing input).
    pub fn update_forces(&mut self, omega: f64, housing: [f64; 4]) -> Result<(), String> {
        for j in 0..self.contacts.len() {
            let m = self.motion(j);
            let r = [m[0] - housing[0], m[1] - housing[1]];
            let v = [m[2] - housing[2], m[3] - housing[3]];
            self.forces[j] = self.contacts[j].contact.force(r, v, omega).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Advances by `h` (module documentation). On failure the state is that before the step
    /// and the error says why.
    pub fn step(&mut self, h: f64, inputs: StepInputs) -> Result<(), String> {
        self.stats = StepStats::default();
        self.step_start.copy_from_slice(self.linear.state());
        let (angle, work) = (self.linear.angle, self.contact_work);
        self.impulse_start.copy_from_slice(&self.impulse);
        let result = if self.contacts.is_empty() {
            self.linear.step(inputs.omega, inputs.omega_dot, h, inputs.modal_force, inputs.unbalance);
            self.stats.flows = 1;
            Ok(())
        } else {
            self.advance(h, inputs)
        };
        let result = result.and_then(|()| {
            if self.linear.state().iter().all(|x| x.is_finite()) {
                self.update_forces(inputs.omega, inputs.housing)
            } else {
                Err("the rotor state is no longer finite (inputs far outside the model's range)".into())
            }
        });
        if result.is_err() {
            self.linear.set_state(&self.step_start);
            self.linear.angle = angle;
            self.contact_work = work;
            self.impulse.copy_from_slice(&self.impulse_start);
            self.update_forces(inputs.omega, inputs.housing).ok();
        }
        result
    }

    fn advance(&mut self, h: f64, inputs: StepInputs) -> Result<(), String> {
        let check = inputs.omega.abs().max(self.highest_frequency);
        let levels = (h * check).log2().ceil().max(0.0) as u32;
        if levels > 30 {
            return Err(format!("communication step {h} s is too long for the contact check ({levels} levels)"));
        }
        let chunks = 1usize << levels;
        let tau = h / chunks as f64;
        for chunk in 0..chunks {
            self.chunk_start.copy_from_slice(self.linear.state());
            let angle = self.linear.angle;
            for j in 0..self.contacts.len() {
                self.chunk_motion[j] = self.motion(j);
            }
            if chunks == 1 {
                // One exact step of the whole length: during a ramp this may use the speed table.
                self.linear.step(inputs.omega, inputs.omega_dot, tau, inputs.modal_force, inputs.unbalance);
            } else {
                self.linear.sub_step(inputs.omega, inputs.omega_dot, tau, inputs.modal_force, inputs.unbalance);
            }
            self.stats.flows += 1;
            if self.near_contact(tau, inputs.housing) {
                self.linear.set_state(&self.chunk_start);
                self.linear.angle = angle;
                self.contact_chunk(tau, inputs).map_err(|e| format!("{e} (in sub-interval {chunk} of {chunks} of the step)"))?;
            }
        }
        Ok(())
    }

    /// Whether the chunk just taken from `chunk_motion` to the current state may have touched a
    /// ring: end inside the margin or a Hermite sample of the orbit beyond it.
    fn near_contact(&self, tau: f64, housing: [f64; 4]) -> bool {
        (0..self.contacts.len()).any(|j| {
            let limit = (1.0 - GAP_MARGIN) * self.contacts[j].contact.parameters().clearance;
            let (a, b) = (self.chunk_motion[j], self.motion(j));
            if self.radius(j, housing, a[0], a[1]) > limit || self.radius(j, housing, b[0], b[1]) > limit {
                return true;
            }
            [0.25, 0.5, 0.75].iter().any(|&s: &f64| {
                // Cubic Hermite basis on [0, 1].
                let (s2, s3) = (s * s, s * s * s);
                let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
                let z = h00 * a[0] + h10 * tau * a[2] + h01 * b[0] + h11 * tau * b[2];
                let y = h00 * a[1] + h10 * tau * a[3] + h01 * b[1] + h11 * tau * b[3];
                self.radius(j, housing, z, y) > limit
            })
        })
    }

    /// Integrates one chunk with contact sub-steps, halving them on demand.
    fn contact_chunk(&mut self, tau: f64, inputs: StepInputs) -> Result<(), String> {
        let reference = self.contacts.iter().map(|c| c.reference_frequency).fold(0.0, f64::max);
        let mut level = (tau * reference / (0.5 * self.phase_per_sub_step)).log2().ceil().max(0.0) as u32;
        let (angle, work) = (self.linear.angle, self.contact_work);
        self.impulse_chunk.copy_from_slice(&self.impulse);
        for refinement in 0..=MAX_REFINEMENTS {
            if level > 40 {
                break;
            }
            match self.strang(tau, level, inputs) {
                Ok(()) => return Ok(()),
                Err(KickError::Fatal(message)) => return Err(message),
                Err(KickError::Refine) => {
                    self.linear.set_state(&self.chunk_start);
                    self.linear.angle = angle;
                    self.contact_work = work;
                    self.impulse.copy_from_slice(&self.impulse_chunk);
                    if refinement < MAX_REFINEMENTS {
                        self.stats.refinements += 1;
                        level += 1;
                    }
                }
            }
        }
        Err(format!(
            "contact sub-step {:.3e} s still too coarse after {MAX_REFINEMENTS} halvings (deep penetration or stiff friction)",
            tau / (1u64 << level.min(62)) as f64
        ))
    }

    /// `2^level` Strang sub-steps over `tau`: `drift(dt/2) [kick(dt) drift(dt)]... kick(dt) drift(dt/2)`.
    fn strang(&mut self, tau: f64, level: u32, inputs: StepInputs) -> Result<(), KickError> {
        let n = 1usize << level;
        let dt = tau / n as f64;
        let drift = |me: &mut Self, length: f64| {
            me.linear.sub_step(inputs.omega, inputs.omega_dot, length, inputs.modal_force, inputs.unbalance);
            me.stats.flows += 1;
        };
        drift(self, 0.5 * dt);
        for i in 0..n {
            self.kick(dt, inputs.omega, inputs.housing)?;
            self.stats.sub_steps += 1;
            drift(self, if i + 1 == n { 0.5 * dt } else { dt });
        }
        if self.linear.state().iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(KickError::Fatal("the rotor state is no longer finite".into()))
        }
    }

    /// The implicit-midpoint contact kick at the current (midpoint) positions.
    fn kick(&mut self, dt: f64, omega: f64, housing: [f64; 4]) -> Result<(), KickError> {
        let count = self.contacts.len();
        let mut any = false;
        for j in 0..count {
            let m = self.motion(j);
            self.kick_motion[j] = [m[0] - housing[0], m[1] - housing[1], m[2] - housing[2], m[3] - housing[3]];
            let p = self.contacts[j].contact.parameters();
            let radius = (self.kick_motion[j][0] - p.centre[0]).hypot(self.kick_motion[j][1] - p.centre[1]);
            self.active[j] = radius > p.clearance;
            any |= self.active[j];
            self.kick_velocity[j] = [0.0; 2];
            self.kick_force[j] = [0.0; 2];
        }
        if !any {
            return Ok(());
        }
        let mut converged = false;
        for _ in 0..KICK_ITERATIONS {
            for j in (0..count).filter(|&j| self.active[j]) {
                let c = &self.contacts[j];
                let [rz, ry, vz, vy] = self.kick_motion[j];
                let dv = self.kick_velocity[j];
                let v = [vz + 0.5 * dv[0], vy + 0.5 * dv[1]];
                let force = c.contact.force([rz, ry], v, omega).map_err(|e| KickError::Fatal(e.to_string()))?;
                if force.penetration > c.max_penetration {
                    return Err(KickError::Fatal(format!(
                        "penetration {:.3e} m beyond the range {:.3e} m of the contact law",
                        force.penetration, c.max_penetration
                    )));
                }
                // Accuracy of the sub-step: the local contact frequency, damping included.
                let p = c.contact.parameters();
                let rate = v[0] * force.angle.cos() + v[1] * force.angle.sin();
                let stiffness = c.contact.stiffness(force.penetration) * (1.0 + p.alpha_c * rate).max(1.0);
                let damping = p.d_c + c.contact.elastic_force(force.penetration) * p.alpha_c + p.mu * force.radial / p.v_eps;
                if dt * (stiffness / c.apparent_mass).sqrt() > self.phase_per_sub_step || dt * damping / c.apparent_mass > 0.5 {
                    return Err(KickError::Refine);
                }
                self.kick_force[j] = force.on_rotor;
            }
            let mut change = 0.0f64;
            let mut size = 0.0f64;
            for i in 0..count {
                let mut dv = [0.0; 2];
                for j in (0..count).filter(|&j| self.active[j]) {
                    let g = self.mobility[i * count + j];
                    let f = self.kick_force[j];
                    dv[0] += (g[0][0] * f[0] + g[0][1] * f[1]) * dt;
                    dv[1] += (g[1][0] * f[0] + g[1][1] * f[1]) * dt;
                }
                let old = self.kick_velocity[i];
                change = change.max((dv[0] - old[0]).abs()).max((dv[1] - old[1]).abs());
                size = size.max(dv[0].abs()).max(dv[1].abs()).max(self.kick_motion[i][2].abs()).max(self.kick_motion[i][3].abs());
                self.kick_velocity[i] = dv;
            }
            if change <= 1e-13 * size {
                converged = true;
                break;
            }
        }
        if !converged {
            return Err(KickError::Refine);
        }
        // Apply: eta' += sum_j Phi_j^T F_j dt; the kinetic energy changes by exactly
        // sum_j F_j . (v_j + dV_j / 2) dt (absolute velocities), the recorded work.
        let n = self.linear.rotor.modes;
        for j in (0..count).filter(|&j| self.active[j]) {
            let c = &self.contacts[j];
            let f = self.kick_force[j];
            for (k, rate) in self.linear.state_mut()[n..].iter_mut().enumerate() {
                *rate += (c.shape_z[k] * f[0] + c.shape_y[k] * f[1]) * dt;
            }
            let [_, _, vz, vy] = self.kick_motion[j];
            let dv = self.kick_velocity[j];
            let v = [vz + housing[2] + 0.5 * dv[0], vy + housing[3] + 0.5 * dv[1]];
            self.contact_work += (f[0] * v[0] + f[1] * v[1]) * dt;
            self.impulse[j][0] += f[0] * dt;
            self.impulse[j][1] += f[1] * dt;
            self.stats.contact_kicks += 1;
        }
        Ok(())
    }
}
