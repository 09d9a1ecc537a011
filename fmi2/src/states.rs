//! The FMI 2.0 co-simulation state machine (FMI 2.0.4 §4.2.5, figure "Calling sequence of
//! Co-Simulation C functions" and the table of allowed calls), as one table: a row per function.

/// A state of a co-simulation slave instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

impl State {
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
    pub fn from_bits(bits: u32) -> Option<State> {
        State::ALL.into_iter().find(|s| *s as u32 == bits)
    }
}

/// The instance functions of the FMI 2.0 co-simulation interface (the two platform queries
/// need no instance and are allowed everywhere).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const INST: u32 = State::Instantiated as u32;
const INIT: u32 = State::InitializationMode as u32;
const DONE: u32 = State::StepComplete as u32;
const BUSY: u32 = State::StepInProgress as u32;
const FAIL: u32 = State::StepFailed as u32;
const CANC: u32 = State::StepCanceled as u32;
const TERM: u32 = State::Terminated as u32;
const ERR: u32 = State::Error as u32;

/// Every state except fatal (what "any state after instantiation" means in the standard).
const LIVE: u32 = INST | INIT | DONE | BUSY | FAIL | CANC | TERM | ERR;

impl Function {
    pub const ALL: [Function; 31] = [
        Function::SetDebugLogging,
        Function::FreeInstance,
        Function::SetupExperiment,
        Function::EnterInitializationMode,
        Function::ExitInitializationMode,
        Function::Terminate,
        Function::Reset,
        Function::GetReal,
        Function::GetInteger,
        Function::GetBoolean,
        Function::GetString,
        Function::SetReal,
        Function::SetInteger,
        Function::SetBoolean,
        Function::SetString,
        Function::GetFMUstate,
        Function::SetFMUstate,
        Function::FreeFMUstate,
        Function::SerializedFMUstateSize,
        Function::SerializeFMUstate,
        Function::DeSerializeFMUstate,
        Function::GetDirectionalDerivative,
        Function::SetRealInputDerivatives,
        Function::GetRealOutputDerivatives,
        Function::DoStep,
        Function::CancelStep,
        Function::GetStatus,
        Function::GetRealStatus,
        Function::GetIntegerStatus,
        Function::GetBooleanStatus,
        Function::GetStringStatus,
    ];

    /// The table: which states each function may be called in.
    pub const fn allowed(self) -> u32 {
        match self {
            Function::SetDebugLogging => LIVE,
            // Freeing after fatal is not in the standard's table, but it is the only way for the
            // importer to release the memory, and harmless.
            Function::FreeInstance => LIVE | State::Fatal as u32,
            Function::Reset => LIVE & !BUSY,
            Function::SetupExperiment | Function::EnterInitializationMode => INST,
            Function::ExitInitializationMode => INIT,
            Function::Terminate => DONE | FAIL,
            Function::GetReal
            | Function::GetInteger
            | Function::GetBoolean
            | Function::GetString => INIT | DONE | FAIL | CANC | TERM | ERR,
            Function::SetReal
            | Function::SetInteger
            | Function::SetBoolean
            | Function::SetString => INST | INIT | DONE,
            Function::GetFMUstate
            | Function::SetFMUstate
            | Function::FreeFMUstate
            | Function::SerializedFMUstateSize
            | Function::SerializeFMUstate
            | Function::DeSerializeFMUstate => LIVE & !BUSY,
            Function::GetDirectionalDerivative => INIT | DONE | FAIL | CANC | TERM | ERR,
            Function::SetRealInputDerivatives => INST | INIT | DONE,
            Function::GetRealOutputDerivatives => DONE | FAIL | CANC | TERM,
            Function::DoStep => DONE,
            Function::CancelStep => BUSY,
            Function::GetStatus
            | Function::GetRealStatus
            | Function::GetIntegerStatus
            | Function::GetBooleanStatus
            | Function::GetStringStatus => DONE | BUSY | FAIL | TERM,
        }
    }

    pub fn allowed_in(self, state: State) -> bool {
        self.allowed() & state as u32 != 0
    }

    pub fn name(self) -> &'static str {
        match self {
            Function::SetDebugLogging => "fmi2SetDebugLogging",
            Function::FreeInstance => "fmi2FreeInstance",
            Function::SetupExperiment => "fmi2SetupExperiment",
            Function::EnterInitializationMode => "fmi2EnterInitializationMode",
            Function::ExitInitializationMode => "fmi2ExitInitializationMode",
            Function::Terminate => "fmi2Terminate",
            Function::Reset => "fmi2Reset",
            Function::GetReal => "fmi2GetReal",
            Function::GetInteger => "fmi2GetInteger",
            Function::GetBoolean => "fmi2GetBoolean",
            Function::GetString => "fmi2GetString",
            Function::SetReal => "fmi2SetReal",
            Function::SetInteger => "fmi2SetInteger",
            Function::SetBoolean => "fmi2SetBoolean",
            Function::SetString => "fmi2SetString",
            Function::GetFMUstate => "fmi2GetFMUstate",
            Function::SetFMUstate => "fmi2SetFMUstate",
            Function::FreeFMUstate => "fmi2FreeFMUstate",
            Function::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Function::SerializeFMUstate => "fmi2SerializeFMUstate",
            Function::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Function::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Function::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Function::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Function::DoStep => "fmi2DoStep",
            Function::CancelStep => "fmi2CancelStep",
            Function::GetStatus => "fmi2GetStatus",
            Function::GetRealStatus => "fmi2GetRealStatus",
            Function::GetIntegerStatus => "fmi2GetIntegerStatus",
            Function::GetBooleanStatus => "fmi2GetBooleanStatus",
            Function::GetStringStatus => "fmi2GetStringStatus",
        }
    }

    /// Names of the states this function is allowed in, for error messages.
    pub fn allowed_names(self) -> String {
        State::ALL
            .iter()
            .filter(|s| self.allowed_in(**s))
            .map(|s| s.name())
            .collect::<Vec<_>>()
            .join(", ")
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
                f == Function::FreeInstance,
                "{}",
                f.name()
            );
        }
    }

    #[test]
    fn do_step_only_in_step_complete() {
        for s in State::ALL {
            assert_eq!(
                Function::DoStep.allowed_in(s),
                s == State::StepComplete,
                "{}",
                s.name()
            );
        }
    }
}
