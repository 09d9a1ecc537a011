//! The FMI 3.0 co-simulation state machine (FMI 3.0 §4.2 "State Machine for Co-Simulation",
//! and §2.3 "State Machine and Semantics" with the functions allowed in each state), as
//! one table: a row per function.
//!
//! This FMU never uses event mode, configuration mode, clocks or intermediate update
//! (`hasEventMode`, `providesIntermediateUpdate` and `canReturnEarlyAfterIntermediateUpdate`
//! are false in its model description), so of the standard's states it reaches
//! *Instantiated*, *Initialization Mode*, *Step Mode* and *Terminated*, plus the two error
//! states of §2.2.4: after `fmi3Error` the instance accepts only what the standard lets an
//! importer do to recover or inspect (get, the FMU-state functions, reset, free), after
//! `fmi3Fatal` only `fmi3FreeInstance`.

/// A state of a co-simulation instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepMode = 1 << 2,
    Terminated = 1 << 3,
    Error = 1 << 4,
    Fatal = 1 << 5,
}

impl State {
    pub const ALL: [State; 6] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepMode,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "Initialization Mode",
            State::StepMode => "Step Mode",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }

    /// The FMI 2.0 layer's state with the same meaning, under which an FMU state is stored in
    /// the shared snapshot format (`fmi2::snapshot`).
    pub fn to_fmi2(self) -> fmi2::states::State {
        use fmi2::states::State as S2;
        match self {
            State::Instantiated => S2::Instantiated,
            State::InitializationMode => S2::InitializationMode,
            State::StepMode => S2::StepComplete,
            State::Terminated => S2::Terminated,
            State::Error => S2::Error,
            State::Fatal => S2::Fatal,
        }
    }

    /// The inverse of [`State::to_fmi2`]; `None` for the FMI 2.0 states that FMI 3.0 has no
    /// counterpart of (stepInProgress, stepFailed, stepCanceled).
    pub fn from_fmi2(s: fmi2::states::State) -> Option<State> {
        use fmi2::states::State as S2;
        match s {
            S2::Instantiated => Some(State::Instantiated),
            S2::InitializationMode => Some(State::InitializationMode),
            S2::StepComplete => Some(State::StepMode),
            S2::Terminated => Some(State::Terminated),
            S2::Error => Some(State::Error),
            S2::Fatal => Some(State::Fatal),
            S2::StepInProgress | S2::StepFailed | S2::StepCanceled => None,
        }
    }
}

/// Declares the instance functions of FMI 3.0 (`fmi3Functions.h`; `fmi3GetVersion` and the
/// three instantiate functions need no instance) with their C names.
macro_rules! functions {
    ($($f:ident),* $(,)?) => {
        /// An FMI 3.0 function that takes an instance.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Function { $($f),* }
        impl Function {
            pub const ALL: &'static [Function] = &[$(Function::$f),*];
            pub fn name(self) -> &'static str {
                match self { $(Function::$f => concat!("fmi3", stringify!($f))),* }
            }
        }
    };
}

functions! {
    SetDebugLogging, FreeInstance,
    EnterInitializationMode, ExitInitializationMode, EnterEventMode, Terminate, Reset,
    GetFloat32, GetFloat64, GetInt8, GetUInt8, GetInt16, GetUInt16, GetInt32, GetUInt32,
    GetInt64, GetUInt64, GetBoolean, GetString, GetBinary, GetClock,
    SetFloat32, SetFloat64, SetInt8, SetUInt8, SetInt16, SetUInt16, SetInt32, SetUInt32,
    SetInt64, SetUInt64, SetBoolean, SetString, SetBinary, SetClock,
    GetNumberOfVariableDependencies, GetVariableDependencies,
    GetFMUState, SetFMUState, FreeFMUState, SerializedFMUStateSize, SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative, GetAdjointDerivative,
    EnterConfigurationMode, ExitConfigurationMode,
    GetIntervalDecimal, GetIntervalFraction, GetShiftDecimal, GetShiftFraction,
    SetIntervalDecimal, SetIntervalFraction, SetShiftDecimal, SetShiftFraction,
    EvaluateDiscreteStates, UpdateDiscreteStates,
    EnterContinuousTimeMode, CompletedIntegratorStep, SetTime, SetContinuousStates,
    GetContinuousStateDerivatives, GetEventIndicators, GetContinuousStates,
    GetNominalsOfContinuousStates, GetNumberOfEventIndicators, GetNumberOfContinuousStates,
    EnterStepMode, GetOutputDerivatives, DoStep,
    ActivateModelPartition,
}

const INST: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const STEP: u32 = State::StepMode as u32;
const TERM: u32 = State::Terminated as u32;
const ERR: u32 = State::Error as u32;
const FATAL: u32 = State::Fatal as u32;

/// Every state except Fatal.
const LIVE: u32 = INST | INIT | STEP | TERM | ERR;
/// Where values may be read: after instantiation, for diagnosis also in Error (§2.2.4).
const GET: u32 = INIT | STEP | TERM | ERR;
/// Where values may be written (which variable in which state: [`crate::instance`]).
const SET: u32 = INST | INIT | STEP;
/// No state this FMU reaches: the function belongs to a mode it never enters (Event Mode,
/// Configuration Mode, Clock Activation Mode, Intermediate Update Mode).
const NONE: u32 = 0;

impl Function {
    /// The table: which states each function may be called in.
    pub const fn allowed(self) -> u32 {
        use Function::*;
        match self {
            SetDebugLogging => LIVE,
            // Freeing after fatal is the only way for the importer to release the memory.
            FreeInstance => LIVE | FATAL,
            Reset => LIVE,
            EnterInitializationMode => INST,
            ExitInitializationMode => INIT,
            Terminate => STEP,
            GetFloat32 | GetFloat64 | GetInt8 | GetUInt8 | GetInt16 | GetUInt16 | GetInt32
            | GetUInt32 | GetInt64 | GetUInt64 | GetBoolean | GetString | GetBinary => GET,
            SetFloat32 | SetFloat64 | SetInt8 | SetUInt8 | SetInt16 | SetUInt16 | SetInt32
            | SetUInt32 | SetInt64 | SetUInt64 | SetBoolean | SetString | SetBinary => SET,
            GetFMUState
            | SetFMUState
            | FreeFMUState
            | SerializedFMUStateSize
            | SerializeFMUState
            | DeserializeFMUState => LIVE,
            DoStep => STEP,
            // Not provided (each answers fmi3Error with a sentence saying why), in the states
            // where the standard allows the call.
            GetNumberOfVariableDependencies | GetVariableDependencies => LIVE,
            GetDirectionalDerivative | GetAdjointDerivative => INIT | STEP | TERM,
            GetOutputDerivatives => STEP | TERM,
            EnterEventMode => STEP,
            EnterConfigurationMode => INST | STEP,
            GetClock
            | SetClock
            | GetIntervalDecimal
            | GetIntervalFraction
            | GetShiftDecimal
            | GetShiftFraction
            | SetIntervalDecimal
            | SetIntervalFraction
            | SetShiftDecimal
            | SetShiftFraction
            | EvaluateDiscreteStates => LIVE,
            // Model Exchange and Scheduled Execution functions: this FMU is Co-Simulation only.
            EnterContinuousTimeMode
            | CompletedIntegratorStep
            | SetTime
            | SetContinuousStates
            | GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates
            | GetNumberOfEventIndicators
            | GetNumberOfContinuousStates
            | ActivateModelPartition => LIVE,
            ExitConfigurationMode | UpdateDiscreteStates | EnterStepMode => NONE,
        }
    }

    pub fn allowed_in(self, state: State) -> bool {
        self.allowed() & state as u32 != 0
    }

    /// Names of the states this function is allowed in, for error messages.
    pub fn allowed_names(self) -> String {
        let names: Vec<&str> = State::ALL
            .iter()
            .filter(|s| self.allowed_in(**s))
            .map(|s| s.name())
            .collect();
        if names.is_empty() {
            "none of the states this FMU reaches (it never enters Event Mode, Configuration Mode or Clock Activation Mode)".into()
        } else {
            names.join(", ")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_but_free_instance_is_allowed_after_fatal() {
        for f in Function::ALL {
            assert_eq!(
                f.allowed_in(State::Fatal),
                *f == Function::FreeInstance,
                "{}",
                f.name()
            );
        }
    }

    #[test]
    fn do_step_only_in_step_mode() {
        for s in State::ALL {
            assert_eq!(
                Function::DoStep.allowed_in(s),
                s == State::StepMode,
                "{}",
                s.name()
            );
        }
    }

    #[test]
    fn every_state_maps_to_fmi2_and_back() {
        for s in State::ALL {
            assert_eq!(State::from_fmi2(s.to_fmi2()), Some(s));
        }
        // The 75 functions of fmi3Functions.h but fmi3GetVersion and the three instantiate functions.
        assert_eq!(Function::ALL.len(), 71);
        assert_eq!(Function::GetFloat64.name(), "fmi3GetFloat64");
    }
}
