//! One FMU instance: the state machine, get/set with every check, stepping, FMU states.
//! Safe code only; the C boundary is in `export.rs`.

use crate::logging::{Logger, Status};
use crate::model::{Context, Model};
use crate::snapshot::{self, Snapshot};
use crate::states::{Function, State};
use crate::variables::{BaseType, SetPhase, Type, Values, Variable, VariableIndex};
use std::path::PathBuf;

/// A failed call: the status to return and the message that explains it.
#[derive(Debug, Clone, PartialEq)]
pub struct Fail {
    pub status: Status,
    pub message: String,
}

impl Fail {
    pub fn error(message: impl Into<String>) -> Self {
        Fail {
            status: Status::Error,
            message: message.into(),
        }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Fail {
            status: Status::Discard,
            message: message.into(),
        }
    }
}

pub type CallResult<T = ()> = Result<T, Fail>;

/// Relative tolerance for comparing communication points: importers accumulate rounding
/// (0.1 + 0.2 != 0.3), so `currentCommunicationPoint` is accepted within 1e-9 relative
/// (absolute below t = 1 s) of the FMU's time.
pub const TIME_TOLERANCE: f64 = 1e-9;

fn time_tolerance(t: f64) -> f64 {
    TIME_TOLERANCE * t.abs().max(1.0)
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) last_successful_time: f64,
    pub(crate) values: Values,
    pub(crate) model: M,
    pub(crate) outputs_stale: bool,
    index: VariableIndex,
    resource_location: Option<PathBuf>,
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, resource_location: Option<PathBuf>) -> Self {
        let vars = M::info().variables;
        Instance {
            logger,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            values: Values::from_start(vars),
            model: M::new(),
            outputs_stale: true,
            index: VariableIndex::new(vars),
            resource_location,
        }
    }

    pub fn state(&self) -> State {
        self.state
    }
    pub fn time(&self) -> f64 {
        self.time
    }

    fn name(&self) -> &str {
        M::info().model_identifier
    }

    /// The state-machine check shared by every call.
    pub fn check_state(&self, f: Function) -> CallResult {
        if f.allowed_in(self.state) {
            Ok(())
        } else {
            Err(Fail::error(format!(
                "{} was called in state {}, but the FMI 2.0 standard allows it only in: {}.",
                f.name(),
                self.state.name(),
                f.allowed_names()
            )))
        }
    }

    /// Runs a call: state check, the operation, the status's message and state transition.
    pub fn call<T>(&mut self, f: Function, op: impl FnOnce(&mut Self) -> CallResult<T>) -> Status
    where
        T: Into<Status>,
    {
        let result = self.check_state(f).and_then(|_| op(self));
        match result {
            Ok(v) => v.into(),
            Err(fail) => {
                self.logger.status(fail.status, &fail.message);
                match fail.status {
                    // A refused call after fmi2Fatal leaves the instance fatal.
                    _ if self.state == State::Fatal => {}
                    Status::Error => self.state = State::Error,
                    Status::Fatal => self.state = State::Fatal,
                    Status::Discard if f == Function::DoStep => self.state = State::StepFailed,
                    _ => {}
                }
                fail.status
            }
        }
    }

    // ---- life cycle -------------------------------------------------------------------

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(Fail::error(format!(
                "fmi2SetupExperiment: startTime = {start} is not a finite number."
            )));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(Fail::error(format!(
                    "fmi2SetupExperiment: stopTime = {stop} must be a finite number not below startTime = {start}."
                )));
            }
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.last_successful_time = start;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.time = self.start_time;
        self.last_successful_time = self.start_time;
        self.outputs_stale = true;
        self.state = State::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let ctx = Context::new(&self.logger, self.resource_location.as_deref());
        self.model
            .initialize(&mut self.values, self.start_time, &ctx)
            .map_err(|m| {
                Fail::error(format!(
                    "fmi2ExitInitializationMode: {} cannot start: {m}",
                    M::info().model_identifier
                ))
            })?;
        self.outputs_stale = false;
        self.state = State::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.state = State::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to `instantiated` with every start value (logging settings are kept).
    pub fn reset(&mut self) -> CallResult {
        self.values = Values::from_start(M::info().variables);
        self.model = M::new();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.outputs_stale = true;
        self.state = State::Instantiated;
        Ok(())
    }

    // ---- get/set -------------------------------------------------------------------------

    fn variable(&self, f: Function, base: BaseType, vr: u32) -> CallResult<&'static Variable> {
        let list = self.index.of(base);
        match list.get(vr as usize).copied().flatten() {
            Some(pos) => Ok(&M::info().variables[pos]),
            None => Err(Fail::error(if list.is_empty() {
                format!(
                    "{}: value reference {vr} is unknown: {} has no {} variables.",
                    f.name(),
                    self.name(),
                    base.name()
                )
            } else {
                format!(
                    "{}: value reference {vr} is unknown: no {} variable of {} has it (they use {} value references between 0 and {}; see modelDescription.xml).",
                    f.name(),
                    base.name(),
                    self.name(),
                    list.iter().flatten().count(),
                    list.len() - 1
                )
            })),
        }
    }

    fn refresh_initial_outputs(&mut self) {
        if self.state == State::InitializationMode && self.outputs_stale {
            self.model.init_outputs(&mut self.values, self.start_time);
            self.outputs_stale = false;
        }
    }

    fn check_vrs(&self, f: Function, base: BaseType, vrs: &[u32]) -> CallResult {
        for &vr in vrs {
            self.variable(f, base, vr)?;
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.check_vrs(Function::GetReal, BaseType::Real, vrs)?;
        self.refresh_initial_outputs();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values.real[vr as usize];
        }
        Ok(())
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.check_vrs(Function::GetInteger, BaseType::Integer, vrs)?;
        self.refresh_initial_outputs();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values.integer[vr as usize];
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.check_vrs(Function::GetBoolean, BaseType::Boolean, vrs)?;
        self.refresh_initial_outputs();
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = self.values.boolean[vr as usize];
        }
        Ok(())
    }

    /// This layer declares no String variables: every value reference is unknown.
    pub fn check_string_vrs(&self, f: Function, vrs: &[u32]) -> CallResult {
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(Fail::error(format!(
                "{}: value reference {vr} is unknown: {} has no String variables.",
                f.name(),
                self.name()
            ))),
        }
    }

    fn set_phase(&self) -> SetPhase {
        match self.state {
            State::Instantiated => SetPhase::Instantiated,
            State::InitializationMode => SetPhase::InitializationMode,
            _ => SetPhase::StepComplete,
        }
    }

    fn check_settable(&self, f: Function, var: &Variable) -> CallResult {
        let phase = self.set_phase();
        if var.kind.settable_in(phase) {
            return Ok(());
        }
        let why = if var.kind.is_output() {
            "outputs are computed by the FMU and can never be set".to_string()
        } else {
            format!(
                "a {} {} may not be set in state {}",
                var.kind.variability(var.base_type() == BaseType::Real),
                var.kind.causality(),
                self.state.name()
            )
        };
        Err(Fail::error(format!(
            "{}: the variable {} (value reference {}) cannot be set: {why}.",
            f.name(),
            var.name,
            var.vr
        )))
    }

    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> CallResult {
        let f = Function::SetReal;
        // Validate everything first: a rejected call changes nothing.
        for (&vr, &v) in vrs.iter().zip(vals) {
            let var = self.variable(f, BaseType::Real, vr)?;
            self.check_settable(f, var)?;
            if !v.is_finite() {
                return Err(Fail::error(format!(
                    "fmi2SetReal: {} = {v} was rejected: the value must be a finite number.",
                    var.name
                )));
            }
            if let Type::Real { min, max, unit, .. } = var.ty {
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                if v < lo || v > hi {
                    return Err(Fail::error(format!(
                        "fmi2SetReal: {} = {v} {unit} was rejected: it is outside the declared range [{}, {}].",
                        var.name,
                        fmt_bound(min, "-inf"),
                        fmt_bound(max, "inf")
                    )));
                }
            }
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.values.real[vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        let f = Function::SetInteger;
        for (&vr, &v) in vrs.iter().zip(vals) {
            let var = self.variable(f, BaseType::Integer, vr)?;
            self.check_settable(f, var)?;
            match var.ty {
                Type::Integer { min, max, .. } => {
                    if min.is_some_and(|lo| v < lo) || max.is_some_and(|hi| v > hi) {
                        return Err(Fail::error(format!(
                            "fmi2SetInteger: {} = {v} was rejected: it is outside the declared range [{}, {}].",
                            var.name,
                            min.map_or("-inf".into(), |x| x.to_string()),
                            max.map_or("inf".into(), |x| x.to_string())
                        )));
                    }
                }
                Type::Enumeration { ty, .. } => {
                    if ty.item_name(v).is_none() {
                        let items: Vec<String> = ty
                            .items
                            .iter()
                            .map(|(n, val, _)| format!("{val} ({n})"))
                            .collect();
                        return Err(Fail::error(format!(
                            "fmi2SetInteger: {} = {v} was rejected: it is not an item of the enumeration {} ({}).",
                            var.name,
                            ty.name,
                            items.join(", ")
                        )));
                    }
                }
                _ => unreachable!("Integer value references index Integer variables"),
            }
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.values.integer[vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> CallResult {
        let f = Function::SetBoolean;
        for &vr in vrs {
            let var = self.variable(f, BaseType::Boolean, vr)?;
            self.check_settable(f, var)?;
        }
        for (&vr, &v) in vrs.iter().zip(vals) {
            self.values.boolean[vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    // ---- stepping --------------------------------------------------------------------------

    pub fn do_step(&mut self, current: f64, h: f64) -> CallResult {
        if !(h.is_finite() && h > 0.0) {
            return Err(Fail::error(format!(
                "fmi2DoStep: communicationStepSize = {h} but it must be a positive finite number."
            )));
        }
        if !current.is_finite() || (current - self.time).abs() > time_tolerance(self.time) {
            return Err(Fail::error(format!(
                "fmi2DoStep: currentCommunicationPoint = {current} but the FMU is at t = {} (the difference {:e} exceeds the relative tolerance {TIME_TOLERANCE:e}).",
                self.time,
                current - self.time
            )));
        }
        let t_end = current + h;
        if let Some(stop) = self.stop_time {
            if t_end > stop + time_tolerance(stop) {
                return Err(Fail::error(format!(
                    "fmi2DoStep: the step from t = {current} by {h} would end at t = {t_end}, past the stop time {stop} set in fmi2SetupExperiment."
                )));
            }
        }
        let h_eff = t_end - self.time;
        if h_eff <= 0.0 {
            return Err(Fail::error(format!(
                "fmi2DoStep: communicationStepSize = {h} is too small to advance from t = {}.",
                self.time
            )));
        }
        let ctx = Context::new(&self.logger, self.resource_location.as_deref());
        self.model
            .do_step(&mut self.values, self.time, h_eff, &ctx)
            .map_err(|m| Fail::error(format!("fmi2DoStep: {m}")))?;
        self.time = t_end;
        self.last_successful_time = t_end;
        Ok(())
    }

    // ---- FMU states --------------------------------------------------------------------------

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
            outputs_stale: self.outputs_stale,
            values: self.values.clone(),
            model: self.model.clone(),
        }
    }

    /// Restores a snapshot, including the state-machine state it was taken in.
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.state = s.state;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.outputs_stale = s.outputs_stale;
        self.values.clone_from(&s.values);
        self.model = s.model.clone();
    }

    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        snapshot::serialize(s)
    }

    pub fn deserialize(&self, bytes: &[u8]) -> CallResult<Snapshot<M>> {
        snapshot::deserialize::<M>(bytes)
            .map_err(|m| Fail::error(format!("fmi2DeSerializeFMUstate: {m}")))
    }
}

impl From<()> for Status {
    fn from(_: ()) -> Status {
        Status::Ok
    }
}

fn fmt_bound(b: Option<f64>, none: &str) -> String {
    b.map_or(none.to_string(), |v| v.to_string())
}
