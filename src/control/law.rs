//! The interface every position-control algorithm implements, one translational axis at a time.
//!
//! The paper designs its controller "taking the X-axis channel as an example, the controller
//! design for other channels is similar" (text before eq. 18); every comparison controller in
//! the paper is per-axis as well. A law sees only what the paper's method sees: the measured
//! position of its axis and the reference (position, velocity, acceleration). It returns the
//! virtual control `u` of eq. (3) along its axis — a force in newtons, world frame — which the
//! allocation (`allocation.rs`) turns into the total thrust and the desired roll and pitch.

use fmi2::persist::Persist;

/// Which translational axis a law controls (world frame, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];
    pub fn index(self) -> usize {
        self as usize
    }
    pub fn name(self) -> &'static str {
        ["x", "y", "z"][self as usize]
    }
}

/// Reference for one axis, world frame.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisReference {
    /// Desired position, m.
    pub pos: f64,
    /// Desired velocity, m/s.
    pub vel: f64,
    /// Desired acceleration (feed-forward ẍ_d of eq. 21), m/s².
    pub acc: f64,
}

/// The fixed facts a law is built with; identical for every algorithm, which keeps the
/// comparison fair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisContext {
    pub axis: Axis,
    /// Sample period, s.
    pub dt: f64,
    /// Nominal input gain G of eq. (3) along this axis, 1/kg (1/m for the nominal mass).
    pub nominal_gain: f64,
    /// Acceleration the law has to counter with no disturbance at all, m/s²: g on z (the
    /// weight), 0 on x and y. Laws with an observer fold it into the lumped disturbance; the
    /// others compensate it explicitly.
    pub gravity: f64,
}

/// What a law knows about its axis after a sample (0 where a law has no such quantity).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisEstimates {
    /// Estimated position, m.
    pub pos: f64,
    /// Estimated velocity, m/s.
    pub vel: f64,
    /// Estimated lumped disturbance acceleration, m/s², *without* gravity (for z: Z3 + g), so it
    /// compares directly with the plant's true disturbance output.
    pub disturbance: f64,
    /// Estimated input gain Ĝ, 1/kg (the nominal gain for laws that do not learn it).
    pub gain: f64,
    /// Euclidean norm of the adaptive network weights (eso_rbf's Ŵ), 1/kg, or 0.
    pub weight_norm: f64,
    /// Adaptive switching gain (adfoc's ρ̂), m/s², or 0.
    pub switching_gain: f64,
}

/// What the vehicle's own sensors say about one axis at a sample, world frame (z up): the
/// measured acceleration and the actuator state, for the laws that control the increment of
/// acceleration (INDI). Built by the controller from the accelerometer and the rotors
/// ([`Controller::sample`](super::controller::Controller::sample)).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisSensing {
    /// Measured acceleration along this axis, m/s², gravity excluded (0 at hover): `R f − g e_z`
    /// with `f` the accelerometer's specific force (body frame) and `R` the measured attitude.
    pub acc: f64,
    /// The thrust force along this axis the rotors produce now, N: the collective thrust
    /// (`actuator_feedback`: the controller's first-order model of the commanded rotors, or the
    /// sum of the rotor-thrust telemetry) along the measured body z axis.
    pub force: f64,
    /// Whether an accelerometer is connected: false when its three inputs read exactly 0
    /// (an unconnected input; a real accelerometer never reads an exact zero vector), in which
    /// case `acc` means nothing.
    pub accelerometer: bool,
}

fmi2::persist_fields!(AxisSensing {
    acc,
    force,
    accelerometer
});

/// One position-control algorithm on one axis.
pub trait AxisLaw: Persist + Send + Sync + std::fmt::Debug {
    /// Returns to the start state. `pos` is the first measured position (m) and `reference` the
    /// first reference, so observers and filters can start without an artificial transient.
    fn reset(&mut self, pos: f64, reference: &AxisReference);

    /// The sensors of the coming sample, given just before [`AxisLaw::update`]. Most laws see
    /// only the position and ignore it (the default); the laws that use measured acceleration
    /// and the actuator state read it here.
    fn sense(&mut self, _sensing: &AxisSensing) {}

    /// Whether the law reads [`AxisLaw::sense`]; the controller builds the sensing (a rotation
    /// of the accelerometer per sample) only for a law that does.
    fn senses(&self) -> bool {
        false
    }

    /// One sample: the measured position (m) and the reference give the virtual control along
    /// this axis (N, world frame; on z it includes the weight support).
    fn update(&mut self, pos: f64, reference: &AxisReference) -> f64;

    /// The virtual control actually applied during the coming sample (N), after the tilt and
    /// thrust limits and projected through the measured attitude. Called once after each
    /// `update`; observers integrate with it so saturation does not show up as disturbance.
    fn applied(&mut self, u_applied: f64);

    /// Current estimates, for the FMU's outputs.
    fn estimates(&self) -> AxisEstimates;

    /// A boxed copy (FMU states are snapshots of the whole controller).
    fn clone_box(&self) -> Box<dyn AxisLaw>;

    /// A message the law wants logged once (e.g. "the projection of Ĝ activated at t = …"),
    /// taken by the caller; `None` most of the time.
    fn take_notice(&mut self) -> Option<String> {
        None
    }
}

impl Clone for Box<dyn AxisLaw> {
    fn clone(&self) -> Self {
        self.clone_box()
    }
}

/// `Err("Parameter NAME = VALUE is invalid: WHY")` unless `ok`: the full-sentence form every
/// law's parameter check reports.
pub fn require(ok: bool, name: &str, value: f64, why: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("Parameter {name} = {value} is invalid: {why}"))
    }
}

/// [`require`] for a parameter that must be a finite positive number.
pub fn require_positive(name: &str, value: f64, why: &str) -> Result<(), String> {
    require(value.is_finite() && value > 0.0, name, value, why)
}
