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
//!   or samples come within [`GAP_MARGIN`] of the clearance, or that follows a contact not yet
//!   released, is redone in contact mode. This finds an orbit that crosses the clearance and
//!   comes back within one step.
//! - In contact mode the chunk is sub-stepped at `dt = tau / 2^k`, `k` the smallest with
//!   `dt omega_ref <= phase / 2` (`omega_ref` from the stiffness at 1 % of the clearance,
//!   `phase` = [`DEFAULT_PHASE_PER_SUB_STEP`]). If at a kick `dt sqrt(k(u) (1 + alpha_c u') /
//!   m_eff)` exceeds `phase` (a deeper impact than the reference), or the kick's fixed point does
//!   not converge, the chunk restarts from its first state with `dt / 2`, down to
//!   [`MAX_REFINEMENTS`] halvings; beyond that, or for a penetration beyond the law's range or a
//!   non-finite state, the step fails and the state is the one before the step.
//! - Onset and release are located by root finding on the gap. Between two kicks the flow is
//!   free, so the station orbit between the last kick (its motion just after the kick, kept in
//!   an [`EventTrack`]) and the current midpoint is the cubic Hermite curve through both; the gap
//!   changes sign on it at onset or release, and bisection on that curve gives the instant `t*`.
//!   The midpoint rule would charge a whole cell `F(t_k) dt` (or nothing) across the kink of the
//!   force there, an impulse error of order `F' dt^2` per event, first order overall. Instead the
//!   force near the event is modelled as `F(t_k) ((t - t*) / sigma)^p`, `sigma = t_k - t*`,
//!   `p = u F'(u) / F(u)` the local exponent of the elastic law (1 linear, `n_c`
//!   Hunt-Crossley, `(L-1)/(L-2)` ~ 1.03 Keogh-Cole), and integrated exactly over the contact part
//!   of the cells: the onset kick carries the impulse from `t*` to the end of its cell, and at the
//!   first kick after a release the impulse already charged to the last contact cell is
//!   corrected to the integral up to `t*`. The correction is applied at that kick (up to one
//!   sub-step late: a position error of order `F dt^2 / m`, the velocity right). This needs a
//!   force continuous at onset and release, so it is used without viscous contact damping
//!   (`d_c = 0`, all the configurations); with `d_c > 0` the force jumps at onset and the
//!   midpoint rule is kept.
//! - Every kick's impulse `I` changes the kinetic energy by exactly `I . (v + dV / 2)`, which is
//!   what is recorded as work, so the energy books close for the event impulses too.

use super::reduced::RotorStepper;
use crate::contact::{Contact, ContactForce, ContactGeometry, RadialLaw};

/// Largest `dt omega_c` of a contact sub-step (accuracy, not stability: the splitting is stable to
/// 2). 0.1 resolves an impact by `pi / 0.1 ~ 30` sub-steps; the restitution error this leaves
/// (<= 5.3e-6, 2.7e-4 of the loss `1 - beta`) is measured in `rotorsim/tests/rotor_contact.rs`.
/// With onset and release root-located this is more accurate than 0.05 was without (1.5e-5), at
/// half the cost.
pub const DEFAULT_PHASE_PER_SUB_STEP: f64 = 0.1;
/// Halvings of the contact sub-step allowed beyond its reference size before a step fails.
pub const MAX_REFINEMENTS: u32 = 8;
/// A free-flight chunk whose interpolated orbit comes within this fraction of the clearance is
/// redone in contact mode (covers the Hermite interpolation error, 3e-3 of the amplitude).
pub const GAP_MARGIN: f64 = 0.01;
/// Fixed-point iterations of one implicit kick.
const KICK_ITERATIONS: usize = 60;
/// Bisection steps locating an event on the Hermite orbit (to `2^-60` of the interval).
const EVENT_BISECTIONS: usize = 60;
/// An event closer than this fraction of a sub-step to the kick is charged by the midpoint rule
/// (the power-law model divides by that distance; the force there is near zero anyway).
const EVENT_MIN_FRACTION: f64 = 1e-9;

/// What the event location of one contact remembers of its last kick (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventTrack {
    /// Time since the last kick (or the end of the last free chunk) [s]; NaN: none yet.
    pub age: f64,
    /// Station motion relative to the housing `[rz, ry, vz, vy]` just after that kick.
    pub motion: [f64; 4],
    /// The station was in contact at that kick.
    pub in_contact: bool,
    /// Force on the rotor at that kick and the duration it was charged for [N], [s].
    pub force: [f64; 2],
    pub weight: f64,
    /// Sub-step of that kick [s].
    pub cell: f64,
    /// Local exponent `p` of the elastic law at that kick.
    pub exponent: f64,
    /// Time from the located onset to that kick, if it was the onset kick [s]; else NaN.
    pub onset_lead: f64,
}

impl EventTrack {
    /// Values per track in a serialised state.
    pub const LEN: usize = 12;
    const NONE: EventTrack = EventTrack { age: f64::NAN, motion: [0.0; 4], in_contact: false, force: [0.0; 2], weight: 0.0, cell: 0.0, exponent: 1.0, onset_lead: f64::NAN };

    fn free(motion: [f64; 4]) -> Self {
        EventTrack { age: 0.0, motion, ..Self::NONE }
    }

    pub fn save(&self, out: &mut [f64]) {
        let m = self.motion;
        out[..Self::LEN].copy_from_slice(&[
            self.age, m[0], m[1], m[2], m[3], f64::from(u8::from(self.in_contact)), self.force[0], self.force[1], self.weight, self.cell, self.exponent, self.onset_lead,
        ]);
    }

    /// From [`Self::save`]'s layout; refuses values no step could have left.
    pub fn restore(s: &[f64]) -> Result<Self, String> {
        if s.len() < Self::LEN {
            return Err("truncated contact event data in the rotor state".into());
        }
        let finite = s[1..11].iter().all(|x| x.is_finite());
        if !finite || !(s[11].is_nan() || s[11] >= 0.0) || !(s[0].is_nan() || s[0] >= 0.0) || !(s[5] == 0.0 || s[5] == 1.0) || s[8] < 0.0 || s[9] < 0.0 || s[10] <= 0.0 {
            return Err("inconsistent contact event data in the rotor state".into());
        }
        Ok(EventTrack {
            age: s[0],
            motion: [s[1], s[2], s[3], s[4]],
            in_contact: s[5] == 1.0,
            force: [s[6], s[7]],
            weight: s[8],
            cell: s[9],
            exponent: s[10],
            onset_lead: s[11],
        })
    }
}

/// The fraction `s` in (0, 1) where the gap on the cubic Hermite orbit from `a` (at 0) to `b`
/// (at `duration`) changes sign, `gap(a)` and `gap(b)` of opposite signs (bisection).
fn event_fraction(a: [f64; 4], b: [f64; 4], duration: f64, centre: [f64; 2], clearance: f64) -> f64 {
    let gap = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
        let z = h00 * a[0] + h10 * duration * a[2] + h01 * b[0] + h11 * duration * b[2];
        let y = h00 * a[1] + h10 * duration * a[3] + h01 * b[1] + h11 * duration * b[3];
        (z - centre[0]).hypot(y - centre[1]) - clearance
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    let outside_at_lo = gap(0.0) > 0.0;
    for _ in 0..EVENT_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if (gap(mid) > 0.0) == outside_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `int_0^{sigma + extra} ((t / sigma)^p) dt`: the duration a force `F (t / sigma)^p`, equal to
/// `F` at `t = sigma` after the event, must be charged for to give its impulse up to `sigma + extra`.
fn power_law_weight(sigma: f64, extra: f64, exponent: f64) -> f64 {
    sigma / (exponent + 1.0) * ((sigma + extra) / sigma).powf(exponent + 1.0)
}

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
    kick_geometry: Vec<ContactGeometry>,
    active: Vec<bool>,
    /// Event location per contact (module documentation), and its copies at the step and
    /// chunk starts for restarts.
    pub tracks: Vec<EventTrack>,
    tracks_step_start: Vec<EventTrack>,
    tracks_chunk_start: Vec<EventTrack>,
    /// Duration each contact's force is charged for in the current kick, and the fixed release
    /// corrections [N s].
    kick_weight: Vec<f64>,
    kick_correction: Vec<[f64; 2]>,
    kick_onset_lead: Vec<f64>,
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

/// The contacts of a description's `[[model.contacts]]`, each with the active DOF indices
/// `(rz, ry)` of its station in `model` (the argument of [`ContactRotorStepper::new`]).
pub fn contacts_of(config: &super::RotorConfig, model: &super::RotorModel) -> Result<Vec<(Contact, usize, usize)>, String> {
    config
        .contacts
        .iter()
        .map(|c| {
            let station = model.station(&c.station).ok_or_else(|| format!("contact station {} not in the model", c.station))?;
            let contact = Contact::new(c.parameters()?).map_err(|e| e.to_string())?;
            Ok((contact, station.rz, station.ry))
        })
        .collect()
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
            kick_geometry: vec![ContactGeometry::default(); count],
            active: vec![false; count],
            tracks: vec![EventTrack::NONE; count],
            tracks_step_start: vec![EventTrack::NONE; count],
            tracks_chunk_start: vec![EventTrack::NONE; count],
            kick_weight: vec![0.0; count],
            kick_correction: vec![[0.0; 2]; count],
            kick_onset_lead: vec![f64::NAN; count],
        }
    }

    /// Absolute `[rz, ry, vz, vy]` of contact `j`'s station.
    fn motion(&self, j: usize) -> [f64; 4] {
        let c = &self.contacts[j];
        let (eta, rate) = self.linear.state().split_at(self.linear.rotor.modes);
        // The four sums in one loop: four independent chains of additions instead of four
        // chains one after the other (each addition waits for the previous one), once per
        // contact sub-step. Each sum is still taken in mode order from -0.0, as `Iterator::sum`
        // does, so the results are the same to the bit.
        let mut m = [-0.0f64; 4];
        for (((&z, &y), &q), &dq) in c.shape_z.iter().zip(&c.shape_y).zip(eta).zip(rate) {
            m[0] += z * q;
            m[1] += y * q;
            m[2] += z * dq;
            m[3] += y * dq;
        }
        m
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

    /// Forgets the last kicks (after the state was set from outside): the next onset or
    /// release is charged by the midpoint rule.
    pub fn reset_tracks(&mut self) {
        self.tracks.iter_mut().for_each(|t| *t = EventTrack::NONE);
    }

    fn relative_motion(&self, j: usize, housing: [f64; 4]) -> [f64; 4] {
        let m = self.motion(j);
        [m[0] - housing[0], m[1] - housing[1], m[2] - housing[2], m[3] - housing[3]]
    }

    /// Advances by `h` (module documentation). On failure the state is that before the step
    /// and the error says why.
    pub fn step(&mut self, h: f64, inputs: StepInputs) -> Result<(), String> {
        self.stats = StepStats::default();
        self.step_start.copy_from_slice(self.linear.state());
        let (angle, work) = (self.linear.angle, self.contact_work);
        self.impulse_start.copy_from_slice(&self.impulse);
        self.tracks_step_start.copy_from_slice(&self.tracks);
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
            self.tracks.copy_from_slice(&self.tracks_step_start);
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
            self.tracks_chunk_start.copy_from_slice(&self.tracks);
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
            if self.tracks.iter().any(|t| t.in_contact) || self.near_contact(tau, inputs.housing) {
                self.linear.set_state(&self.chunk_start);
                self.linear.angle = angle;
                self.contact_chunk(tau, inputs).map_err(|e| format!("{e} (in sub-interval {chunk} of {chunks} of the step)"))?;
            } else {
                for j in 0..self.contacts.len() {
                    self.tracks[j] = EventTrack::free(self.relative_motion(j, inputs.housing));
                }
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
                    self.tracks.copy_from_slice(&self.tracks_chunk_start);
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
            me.tracks.iter_mut().for_each(|t| t.age += length);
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

    /// The implicit-midpoint contact kick at the current (midpoint) positions, with the onset
    /// and release of each contact located on its orbit since the last kick.
    fn kick(&mut self, dt: f64, omega: f64, housing: [f64; 4]) -> Result<(), KickError> {
        let count = self.contacts.len();
        let mut any = false;
        for j in 0..count {
            self.kick_motion[j] = self.relative_motion(j, housing);
            let m = self.kick_motion[j];
            if !m.iter().all(|x| x.is_finite()) {
                return Err(KickError::Fatal("the rotor state is no longer finite".into()));
            }
            let c = &self.contacts[j];
            let p = c.contact.parameters();
            // The position is fixed during the kick: the penetration and the elastic force once.
            let geometry = c.contact.geometry([m[0], m[1]]);
            self.kick_geometry[j] = geometry;
            self.active[j] = geometry.penetration > 0.0;
            if geometry.penetration > c.max_penetration {
                return Err(KickError::Fatal(format!("penetration {:.3e} m beyond the range {:.3e} m of the contact law", geometry.penetration, c.max_penetration)));
            }
            self.kick_velocity[j] = [0.0; 2];
            self.kick_force[j] = [0.0; 2];
            self.kick_weight[j] = dt;
            self.kick_onset_lead[j] = f64::NAN;
            self.kick_correction[j] = [0.0; 2];
            let track = self.tracks[j];
            // A located event needs a force continuous there (no viscous jump) and a last kick.
            let locate = p.d_c == 0.0 && track.age > 0.0 && track.in_contact != self.active[j];
            if locate {
                let s = event_fraction(track.motion, self.kick_motion[j], track.age, p.centre, p.clearance);
                if self.active[j] {
                    // Onset at `sigma` before this kick: charge from there to the end of the cell.
                    let sigma = (1.0 - s) * track.age;
                    if sigma > EVENT_MIN_FRACTION * dt {
                        let exponent = local_exponent(&geometry);
                        self.kick_weight[j] = power_law_weight(sigma, 0.5 * dt, exponent);
                        self.kick_onset_lead[j] = sigma;
                    }
                } else {
                    // Released `sigma` after the last kick: replace the impulse charged to that
                    // kick's cell by the integral up to the release.
                    let sigma = s * track.age;
                    if sigma > EVENT_MIN_FRACTION * track.cell {
                        let charged_correctly = if track.onset_lead.is_nan() {
                            power_law_weight(sigma, 0.5 * track.cell, track.exponent)
                        } else {
                            // Onset and release around one kick: the two power laws meeting there.
                            (track.onset_lead + sigma) / (track.exponent + 1.0)
                        };
                        let correction = charged_correctly - track.weight;
                        self.kick_correction[j] = [track.force[0] * correction, track.force[1] * correction];
                    }
                }
            }
            any |= self.active[j] || self.kick_correction[j] != [0.0; 2];
        }
        if any {
            self.solve_kick(dt, omega)?;
            self.apply_kick(housing);
        }
        for j in 0..count {
            let m = self.kick_motion[j];
            let dv = self.kick_velocity[j];
            self.tracks[j] = EventTrack {
                age: 0.0,
                motion: [m[0], m[1], m[2] + dv[0], m[3] + dv[1]],
                in_contact: self.active[j],
                force: self.kick_force[j],
                weight: if self.active[j] { self.kick_weight[j] } else { 0.0 },
                cell: dt,
                exponent: if self.active[j] { local_exponent(&self.kick_geometry[j]) } else { 1.0 },
                onset_lead: self.kick_onset_lead[j],
            };
        }
        Ok(())
    }

    /// Fixed point of the implicit-midpoint kick: `dV_i = sum_j G_ij (F_j(r_j, v_j + dV_j / 2)
    /// w_j + C_j)`, `w_j` the charged durations, `C_j` the fixed release corrections.
    fn solve_kick(&mut self, dt: f64, omega: f64) -> Result<(), KickError> {
        let count = self.contacts.len();
        for _ in 0..KICK_ITERATIONS {
            for j in (0..count).filter(|&j| self.active[j]) {
                let c = &self.contacts[j];
                let [_, _, vz, vy] = self.kick_motion[j];
                let dv = self.kick_velocity[j];
                let v = [vz + 0.5 * dv[0], vy + 0.5 * dv[1]];
                if !(v[0].is_finite() && v[1].is_finite()) {
                    return Err(KickError::Refine);
                }
                let geometry = &self.kick_geometry[j];
                let force = c.contact.force_at(geometry, v, omega);
                // Accuracy of the sub-step: the local contact frequency, damping included.
                let p = c.contact.parameters();
                let rate = v[0] * geometry.cos + v[1] * geometry.sin;
                let stiffness = geometry.stiffness * (1.0 + p.alpha_c * rate).max(1.0);
                let damping = p.d_c + geometry.elastic * p.alpha_c + p.mu * force.radial / p.v_eps;
                if dt * (stiffness / c.apparent_mass).sqrt() > self.phase_per_sub_step || self.kick_weight[j] * damping / c.apparent_mass > 0.5 {
                    return Err(KickError::Refine);
                }
                self.kick_force[j] = force.on_rotor;
            }
            let mut change = 0.0f64;
            let mut size = 0.0f64;
            for i in 0..count {
                let mut dv = [0.0; 2];
                for j in 0..count {
                    let impulse = self.impulse_of(j);
                    if impulse == [0.0; 2] {
                        continue;
                    }
                    let g = self.mobility[i * count + j];
                    dv[0] += g[0][0] * impulse[0] + g[0][1] * impulse[1];
                    dv[1] += g[1][0] * impulse[0] + g[1][1] * impulse[1];
                }
                let old = self.kick_velocity[i];
                change = change.max((dv[0] - old[0]).abs()).max((dv[1] - old[1]).abs());
                size = size.max(dv[0].abs()).max(dv[1].abs()).max(self.kick_motion[i][2].abs()).max(self.kick_motion[i][3].abs());
                self.kick_velocity[i] = dv;
            }
            if change <= 1e-13 * size {
                return Ok(());
            }
        }
        Err(KickError::Refine)
    }

    /// Impulse of contact `j` in the current kick [N s].
    fn impulse_of(&self, j: usize) -> [f64; 2] {
        let c = self.kick_correction[j];
        if self.active[j] {
            let (f, w) = (self.kick_force[j], self.kick_weight[j]);
            [f[0] * w + c[0], f[1] * w + c[1]]
        } else {
            c
        }
    }

    /// Applies the solved kick: `eta' += sum_j Phi_j^T I_j`; the kinetic energy changes by
    /// exactly `sum_j I_j . (v_j + dV_j / 2)` (absolute velocities), the recorded work.
    fn apply_kick(&mut self, housing: [f64; 4]) {
        let n = self.linear.rotor.modes;
        for j in 0..self.contacts.len() {
            let impulse = self.impulse_of(j);
            if impulse == [0.0; 2] {
                continue;
            }
            let c = &self.contacts[j];
            for (k, rate) in self.linear.state_mut()[n..].iter_mut().enumerate() {
                *rate += c.shape_z[k] * impulse[0] + c.shape_y[k] * impulse[1];
            }
            let [_, _, vz, vy] = self.kick_motion[j];
            let dv = self.kick_velocity[j];
            let v = [vz + housing[2] + 0.5 * dv[0], vy + housing[3] + 0.5 * dv[1]];
            self.contact_work += impulse[0] * v[0] + impulse[1] * v[1];
            self.impulse[j][0] += impulse[0];
            self.impulse[j][1] += impulse[1];
            if self.active[j] {
                self.stats.contact_kicks += 1;
            }
        }
    }
}

/// `u F'(u) / F(u)` of the elastic law at a contact position (1 for the linear law), kept in
/// [0.5, 4] against round-off at the smallest penetrations.
fn local_exponent(geometry: &ContactGeometry) -> f64 {
    if geometry.elastic <= 0.0 || geometry.penetration <= 0.0 {
        return 1.0;
    }
    (geometry.penetration * geometry.stiffness / geometry.elastic).clamp(0.5, 4.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_event_track_survives_its_serialisation_and_nonsense_is_refused() {
        let track = EventTrack { age: 3e-6, motion: [8e-4, 1e-5, 0.1, -0.2], in_contact: true, force: [-700.0, 20.0], weight: 2e-6, cell: 2e-6, exponent: 1.03, onset_lead: 5e-7 };
        let mut slot = [0.0; EventTrack::LEN];
        track.save(&mut slot);
        assert_eq!(EventTrack::restore(&slot).unwrap(), track);
        EventTrack::NONE.save(&mut slot);
        assert!(EventTrack::restore(&slot).unwrap().age.is_nan());
        for (index, bad) in [(0, -1.0), (3, f64::NAN), (5, 0.5), (9, -1e-6), (10, 0.0), (11, -1.0)] {
            track.save(&mut slot);
            slot[index] = bad;
            assert!(EventTrack::restore(&slot).is_err(), "value {bad} at {index} accepted");
        }
        assert!(EventTrack::restore(&slot[..5]).is_err());
    }

    #[test]
    fn the_power_law_weight_integrates_the_force_model_exactly() {
        // Linear force through zero at the event: int_0^{s+e} F t/s dt = F (s+e)^2 / (2 s).
        let (sigma, extra) = (0.3e-6, 1e-6);
        assert!((power_law_weight(sigma, extra, 1.0) - (sigma + extra).powi(2) / (2.0 * sigma)).abs() < 1e-18);
        // Onset at the cell start (sigma = dt/2): the midpoint rule's dt, exact for a linear force.
        assert!((power_law_weight(0.5e-6, 0.5e-6, 1.0) - 1e-6).abs() < 1e-18);
        // p = 1.5 against the closed form s/(p+1) ((s+e)/s)^(p+1).
        let w = power_law_weight(sigma, extra, 1.5);
        let reference = sigma / 2.5 * ((sigma + extra) / sigma).powf(2.5);
        assert!((w / reference - 1.0).abs() < 1e-14);
    }

    #[test]
    fn the_event_is_found_on_the_hermite_orbit() {
        // Straight radial flight along z at 0.1 m/s from 0.79 mm to 0.81 mm over 0.2 ms: the
        // cubic Hermite curve of a straight uniform motion is that motion, the gap closes at
        // exactly the half.
        let (a, b) = ([0.79e-3, 0.0, 0.1, 0.0], [0.81e-3, 0.0, 0.1, 0.0]);
        let s = event_fraction(a, b, 2e-4, [0.0; 2], 0.8e-3);
        assert!((s - 0.5).abs() < 1e-12, "{s}");
        // And the release the other way.
        let s = event_fraction(b, [0.79e-3, 0.0, -0.1, 0.0], 2e-4, [0.0; 2], 0.8e-3);
        assert!(s > 0.0 && s < 1.0);
    }
}
