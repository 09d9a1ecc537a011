//! One FMI 3.0 instance: the state machine, get/set with every check, stepping, FMU states.
//! Safe code only; the C boundary is in `export.rs`. The values, the model and the snapshot
//! format are the FMI 2.0 layer's (`fmi2::variables::Values`, `fmi2::model::Model`,
//! `fmi2::snapshot`), so both interfaces run the same model code on the same data.

use crate::states::{Function, State};
use crate::variables::{decode, fmi3_type, Decoded, TIME_NAME, TIME_VR};
use fmi2::instance::{CallResult, Fail, TIME_TOLERANCE};
use fmi2::logging::{Logger, Status};
use fmi2::model::{Context, Model};
use fmi2::snapshot::{self, Snapshot};
use fmi2::variables::{BaseType, SetPhase, Type, Values, Variable, VariableIndex};
use std::path::PathBuf;

fn time_tolerance(t: f64) -> f64 {
    TIME_TOLERANCE * t.abs().max(1.0)
}

/// What a value reference names.
#[derive(Debug, Clone, Copy)]
pub enum Target {
    /// The independent variable `time` (read only).
    Time,
    Var(&'static Variable),
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) values: Values,
    pub(crate) model: M,
    pub(crate) outputs_stale: bool,
    index: VariableIndex,
    resource_location: Option<PathBuf>,
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, resource_location: Option<PathBuf>) -> Self {
        let vars = M::info().variables;
        if let Err(e) = crate::variables::check_mapping(vars) {
            panic!("invalid variable table for FMI 3.0: {e}");
        }
        Instance {
            logger,
            state: State::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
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
                "{} was called in state {}, but the FMI 3.0 standard allows it only in: {}.",
                f.name(),
                self.state.name(),
                f.allowed_names()
            )))
        }
    }

    /// Runs a call: state check, the operation, the status's message and state transition
    /// (fmi3Error → Error, fmi3Fatal → Fatal; FMI 3.0 §2.2.4).
    pub fn call(&mut self, f: Function, op: impl FnOnce(&mut Self) -> CallResult) -> Status {
        match self.check_state(f).and_then(|_| op(self)) {
            Ok(()) => Status::Ok,
            Err(fail) => {
                self.logger.status(fail.status, &fail.message);
                match fail.status {
                    _ if self.state == State::Fatal => {}
                    Status::Error => self.state = State::Error,
                    Status::Fatal => self.state = State::Fatal,
                    _ => {}
                }
                fail.status
            }
        }
    }

    // ---- life cycle (FMI 3.0 §2.3.2, §2.3.3) ----------------------------------------------

    /// `fmi3EnterInitializationMode`: the experiment's start and stop time (FMI 3.0 has no
    /// separate setup call) and the start of initialization.
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        if !start.is_finite() {
            return Err(Fail::error(format!(
                "fmi3EnterInitializationMode: startTime = {start} is not a finite number."
            )));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(Fail::error(format!(
                    "fmi3EnterInitializationMode: stopTime = {stop} must be a finite number not below startTime = {start}."
                )));
            }
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.outputs_stale = true;
        self.state = State::InitializationMode;
        Ok(())
    }

    /// `fmi3ExitInitializationMode`: the model validates its parameters and starts; without
    /// event mode the instance goes straight to Step Mode (FMI 3.0 §4.2.1).
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let ctx = Context::new(&self.logger, self.resource_location.as_deref());
        self.model
            .initialize(&mut self.values, self.start_time, &ctx)
            .map_err(|m| {
                Fail::error(format!(
                    "fmi3ExitInitializationMode: {} cannot start: {m}",
                    M::info().model_identifier
                ))
            })?;
        self.outputs_stale = false;
        self.state = State::StepMode;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.state = State::Terminated;
        Ok(())
    }

    /// `fmi3Reset`: back to Instantiated with every start value (logging settings are kept).
    pub fn reset(&mut self) -> CallResult {
        self.values = Values::from_start(M::info().variables);
        self.model = M::new();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.outputs_stale = true;
        self.state = State::Instantiated;
        Ok(())
    }

    // ---- get/set (FMI 3.0 §2.2.7.2) ------------------------------------------------------

    /// What `vr` names, for a function of the type `access` ("Float64", "Int32", "Int64",
    /// "Boolean", or a type this FMU has no variables of).
    pub fn lookup(&self, f: Function, access: &str, vr: u32) -> CallResult<Target> {
        let target = match decode(vr) {
            Some(Decoded::Time) => Some(Target::Time),
            Some(Decoded::Declared(base, n)) => self
                .index
                .of(base)
                .get(n as usize)
                .copied()
                .flatten()
                .map(|pos| Target::Var(&M::info().variables[pos])),
            None => None,
        };
        let Some(target) = target else {
            return Err(Fail::error(format!(
                "{}: value reference {vr} is unknown: no variable of {} has it (see modelDescription.xml).",
                f.name(),
                self.name()
            )));
        };
        let (name, element, own) = match target {
            Target::Time => (TIME_NAME, "Float64", "Float64"),
            Target::Var(v) => (v.name, fmi3_type(v).element(), fmi3_type(v).access()),
        };
        if own != access {
            return Err(Fail::error(format!(
                "{}: value reference {vr} is the {element} variable {name}, which is read and written with fmi3Get{own} and fmi3Set{own}, not with the {access} functions.",
                f.name()
            )));
        }
        Ok(target)
    }

    fn lookup_all(&self, f: Function, access: &str, vrs: &[u32]) -> CallResult<Vec<Target>> {
        vrs.iter().map(|&vr| self.lookup(f, access, vr)).collect()
    }

    /// Checks the value references of a type this FMU declares no variable of: each one is an
    /// error (an empty list is a valid call that does nothing).
    pub fn check_no_variables(&self, f: Function, access: &str, vrs: &[u32]) -> CallResult {
        self.lookup_all(f, access, vrs).map(|_| ())
    }

    fn refresh_initial_outputs(&mut self) {
        if self.state == State::InitializationMode && self.outputs_stale {
            self.model.init_outputs(&mut self.values, self.start_time);
            self.outputs_stale = false;
        }
    }

    pub fn get_float64(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let targets = self.lookup_all(Function::GetFloat64, "Float64", vrs)?;
        self.refresh_initial_outputs();
        for (o, t) in out.iter_mut().zip(targets) {
            *o = match t {
                Target::Time => self.time,
                Target::Var(v) => self.values.real[v.vr as usize],
            };
        }
        Ok(())
    }

    fn declared(t: Target) -> &'static Variable {
        match t {
            Target::Var(v) => v,
            Target::Time => unreachable!("time is a Float64 variable"),
        }
    }

    pub fn get_int32(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        let targets = self.lookup_all(Function::GetInt32, "Int32", vrs)?;
        self.refresh_initial_outputs();
        for (o, t) in out.iter_mut().zip(targets) {
            *o = self.values.integer[Self::declared(t).vr as usize];
        }
        Ok(())
    }

    /// Enumerations (FMI 3.0 §2.2.7.2: "fmi3SetInt64 and fmi3GetInt64 must be used").
    pub fn get_int64(&mut self, vrs: &[u32], out: &mut [i64]) -> CallResult {
        let targets = self.lookup_all(Function::GetInt64, "Int64", vrs)?;
        self.refresh_initial_outputs();
        for (o, t) in out.iter_mut().zip(targets) {
            *o = i64::from(self.values.integer[Self::declared(t).vr as usize]);
        }
        Ok(())
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        let targets = self.lookup_all(Function::GetBoolean, "Boolean", vrs)?;
        self.refresh_initial_outputs();
        for (o, t) in out.iter_mut().zip(targets) {
            *o = self.values.boolean[Self::declared(t).vr as usize];
        }
        Ok(())
    }

    fn set_phase(&self) -> SetPhase {
        match self.state {
            State::Instantiated => SetPhase::Instantiated,
            State::InitializationMode => SetPhase::InitializationMode,
            _ => SetPhase::StepComplete,
        }
    }

    /// Which variables may be set in which state (FMI 3.0 §2.3, the conditions of
    /// `fmi3Set{VariableType}`): the same rules as FMI 2.0's, Step Mode taking the place of
    /// stepComplete.
    fn settable(&self, f: Function, t: Target) -> CallResult<&'static Variable> {
        let var = match t {
            Target::Time => {
                return Err(Fail::error(format!(
                    "{}: the variable {TIME_NAME} (value reference {TIME_VR}) cannot be set: it is the independent variable, which the FMU advances itself in fmi3DoStep.",
                    f.name()
                )))
            }
            Target::Var(v) => v,
        };
        if var.kind.settable_in(self.set_phase()) {
            return Ok(var);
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
            crate::variables::vr3(var)
        )))
    }

    fn settable_all(
        &self,
        f: Function,
        access: &str,
        vrs: &[u32],
    ) -> CallResult<Vec<&'static Variable>> {
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            let t = self.lookup(f, access, vr)?;
            out.push(self.settable(f, t)?);
        }
        Ok(out)
    }

    pub fn set_float64(&mut self, vrs: &[u32], vals: &[f64]) -> CallResult {
        let vars = self.settable_all(Function::SetFloat64, "Float64", vrs)?;
        // Validate everything first: a rejected call changes nothing.
        for (var, &v) in vars.iter().zip(vals) {
            if !v.is_finite() {
                return Err(Fail::error(format!(
                    "fmi3SetFloat64: {} = {v} was rejected: the value must be a finite number.",
                    var.name
                )));
            }
            if let Type::Real { min, max, unit, .. } = var.ty {
                if min.is_some_and(|lo| v < lo) || max.is_some_and(|hi| v > hi) {
                    return Err(Fail::error(format!(
                        "fmi3SetFloat64: {} = {v} {unit} was rejected: it is outside the declared range [{}, {}].",
                        var.name,
                        min.map_or("-inf".into(), |x| x.to_string()),
                        max.map_or("inf".into(), |x| x.to_string())
                    )));
                }
            }
        }
        for (var, &v) in vars.iter().zip(vals) {
            self.values.real[var.vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_int32(&mut self, vrs: &[u32], vals: &[i32]) -> CallResult {
        let vars = self.settable_all(Function::SetInt32, "Int32", vrs)?;
        for (var, &v) in vars.iter().zip(vals) {
            if let Type::Integer { min, max, .. } = var.ty {
                if min.is_some_and(|lo| v < lo) || max.is_some_and(|hi| v > hi) {
                    return Err(Fail::error(format!(
                        "fmi3SetInt32: {} = {v} was rejected: it is outside the declared range [{}, {}].",
                        var.name,
                        min.map_or("-inf".into(), |x| x.to_string()),
                        max.map_or("inf".into(), |x| x.to_string())
                    )));
                }
            }
        }
        for (var, &v) in vars.iter().zip(vals) {
            self.values.integer[var.vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    /// Enumerations, by their item values.
    pub fn set_int64(&mut self, vrs: &[u32], vals: &[i64]) -> CallResult {
        let vars = self.settable_all(Function::SetInt64, "Int64", vrs)?;
        let mut items = Vec::with_capacity(vals.len());
        for (var, &v) in vars.iter().zip(vals) {
            let Type::Enumeration { ty, .. } = var.ty else {
                unreachable!("Int64 value references name Enumeration variables");
            };
            match i32::try_from(v).ok().filter(|x| ty.item_name(*x).is_some()) {
                Some(x) => items.push(x),
                None => {
                    let list: Vec<String> = ty
                        .items
                        .iter()
                        .map(|(n, val, _)| format!("{val} ({n})"))
                        .collect();
                    return Err(Fail::error(format!(
                        "fmi3SetInt64: {} = {v} was rejected: it is not an item of the enumeration {} ({}).",
                        var.name,
                        ty.name,
                        list.join(", ")
                    )));
                }
            }
        }
        for (var, x) in vars.iter().zip(items) {
            self.values.integer[var.vr as usize] = x;
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[bool]) -> CallResult {
        let vars = self.settable_all(Function::SetBoolean, "Boolean", vrs)?;
        for (var, &v) in vars.iter().zip(vals) {
            self.values.boolean[var.vr as usize] = v;
        }
        self.outputs_stale = true;
        Ok(())
    }

    // ---- stepping (FMI 3.0 §4.2.1, fmi3DoStep) ---------------------------------------------

    /// One communication step; returns the time reached (`lastSuccessfulTime`, which is
    /// always the end of the step: this FMU never returns early).
    pub fn do_step(&mut self, current: f64, h: f64) -> CallResult<f64> {
        if !(h.is_finite() && h > 0.0) {
            return Err(Fail::error(format!(
                "fmi3DoStep: communicationStepSize = {h} but it must be a positive finite number."
            )));
        }
        if !current.is_finite() || (current - self.time).abs() > time_tolerance(self.time) {
            return Err(Fail::error(format!(
                "fmi3DoStep: currentCommunicationPoint = {current} but the FMU is at t = {} (the difference {:e} exceeds the relative tolerance {TIME_TOLERANCE:e}).",
                self.time,
                current - self.time
            )));
        }
        let t_end = current + h;
        if let Some(stop) = self.stop_time {
            if t_end > stop + time_tolerance(stop) {
                return Err(Fail::error(format!(
                    "fmi3DoStep: the step from t = {current} by {h} would end at t = {t_end}, past the stop time {stop} set in fmi3EnterInitializationMode."
                )));
            }
        }
        let h_eff = t_end - self.time;
        if h_eff <= 0.0 {
            return Err(Fail::error(format!(
                "fmi3DoStep: communicationStepSize = {h} is too small to advance from t = {}.",
                self.time
            )));
        }
        let ctx = Context::new(&self.logger, self.resource_location.as_deref());
        self.model
            .do_step(&mut self.values, self.time, h_eff, &ctx)
            .map_err(|m| Fail::error(format!("fmi3DoStep: {m}")))?;
        self.time = t_end;
        Ok(t_end)
    }

    // ---- FMU states (FMI 3.0 §2.2.7.4), in the FMI 2.0 layer's snapshot format ---------------

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state.to_fmi2(),
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.time,
            outputs_stale: self.outputs_stale,
            values: self.values.clone(),
            model: self.model.clone(),
        }
    }

    /// Restores a snapshot (one [`Instance::deserialize`] accepted, or one of
    /// [`Instance::snapshot`]), including the state-machine state it was taken in.
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.state = State::from_fmi2(s.state).unwrap_or(State::Error);
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.outputs_stale = s.outputs_stale;
        self.values.clone_from(&s.values);
        self.model = s.model.clone();
    }

    pub fn serialize(&self, s: &Snapshot<M>) -> Vec<u8> {
        snapshot::serialize(s)
    }

    /// Reads a serialized FMU state. The format is the FMI 2.0 layer's, tagged with the same
    /// model GUID, so a state serialized by the FMI 2.0 binary of the same model is read too,
    /// unless its state-machine state has no FMI 3.0 counterpart.
    pub fn deserialize(&self, bytes: &[u8]) -> CallResult<Snapshot<M>> {
        let s = snapshot::deserialize::<M>(bytes)
            .map_err(|m| Fail::error(format!("fmi3DeserializeFMUState: {m}")))?;
        if State::from_fmi2(s.state).is_none() {
            return Err(Fail::error(format!(
                "fmi3DeserializeFMUState: the serialized state was taken in the FMI 2.0 state {}, which FMI 3.0 has no counterpart of.",
                s.state.name()
            )));
        }
        Ok(s)
    }
}
