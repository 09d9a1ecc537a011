//! The C boundary, and the only module with `unsafe` code.
//!
//! Every exported function reads the same way: panic boundary, null and length checks, state
//! check, delegate to the safe [`Instance`], map the result to an `fmi3Status`. The exported
//! symbols themselves are generated in each FMU crate by [`fmi3_export!`](crate::fmi3_export),
//! because a cdylib does not reliably re-export `#[no_mangle]` functions of an rlib.

#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::ffi::*;
use crate::instance::Instance;
use crate::states::{Function, State};
use fmi2::instance::{CallResult, Fail};
use fmi2::logging::{Category, LogSink, Logger, Status, LOG_ALL};
use fmi2::model::Model;
use fmi2::snapshot::Snapshot;
use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr;

/// Generates the 75 functions of `fmi3Functions.h` (FMI 3.0 §2.5: "The FMU must implement all
/// API functions declared in fmi3Functions.h", also those of interface types it does not support) for a
/// model type in a module `fmi3_exports`, as unmangled C symbols. Invoke it in the FMU's own
/// `cdylib` crate only (`fmus/*3/src/lib.rs`), for the reason `fmi2_export!` gives.
///
/// `fmi3_export!(@module NAME, MODEL, TYPES, [ATTRS])` generates them from another set of C type
/// aliases (the ABI test uses the `fmi-sys` crate's bindgen output of the standard headers).
#[macro_export]
macro_rules! fmi3_export {
    ($model:ty) => {
        $crate::fmi3_export!(@module fmi3_exports, $model, $crate::ffi, [no_mangle]);
    };
    (@module $name:ident, $model:ty, $types:path, [$($attr:meta),*]) => {
        /// The FMI 3.0 entry points of this FMU.
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments, unused_imports)]
        pub mod $name {
            use super::*;
            use $types as t;
            use $crate::export as x;
            use $crate::states::Function as F;
            type M = $model;
            type VR = t::fmi3ValueReference;

            $(#[$attr])* pub unsafe extern "C" fn fmi3GetVersion() -> *const ::std::os::raw::c_char { x::version() }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetDebugLogging(instance: t::fmi3Instance, loggingOn: t::fmi3Boolean, nCategories: usize, categories: *const t::fmi3String) -> t::fmi3Status {
                x::set_debug_logging::<M>(instance, loggingOn, nCategories, categories) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3InstantiateModelExchange(instanceName: t::fmi3String, instantiationToken: t::fmi3String, resourcePath: t::fmi3String, visible: t::fmi3Boolean, loggingOn: t::fmi3Boolean, instanceEnvironment: t::fmi3InstanceEnvironment, logMessage: t::fmi3LogMessageCallback) -> t::fmi3Instance {
                let _ = (instantiationToken, resourcePath, visible, loggingOn);
                x::refuse_interface::<M>("fmi3InstantiateModelExchange", "Model Exchange", instanceName, instanceEnvironment, logMessage)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3InstantiateCoSimulation(instanceName: t::fmi3String, instantiationToken: t::fmi3String, resourcePath: t::fmi3String, visible: t::fmi3Boolean, loggingOn: t::fmi3Boolean, eventModeUsed: t::fmi3Boolean, earlyReturnAllowed: t::fmi3Boolean, requiredIntermediateVariables: *const VR, nRequiredIntermediateVariables: usize, instanceEnvironment: t::fmi3InstanceEnvironment, logMessage: t::fmi3LogMessageCallback, intermediateUpdate: t::fmi3IntermediateUpdateCallback) -> t::fmi3Instance {
                let _ = (visible, intermediateUpdate);
                x::instantiate_co_simulation::<M>(instanceName, instantiationToken, resourcePath, loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, instanceEnvironment, logMessage)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(instanceName: t::fmi3String, instantiationToken: t::fmi3String, resourcePath: t::fmi3String, visible: t::fmi3Boolean, loggingOn: t::fmi3Boolean, instanceEnvironment: t::fmi3InstanceEnvironment, logMessage: t::fmi3LogMessageCallback, clockUpdate: t::fmi3ClockUpdateCallback, lockPreemption: t::fmi3LockPreemptionCallback, unlockPreemption: t::fmi3UnlockPreemptionCallback) -> t::fmi3Instance {
                let _ = (instantiationToken, resourcePath, visible, loggingOn, clockUpdate, lockPreemption, unlockPreemption);
                x::refuse_interface::<M>("fmi3InstantiateScheduledExecution", "Scheduled Execution", instanceName, instanceEnvironment, logMessage)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3FreeInstance(instance: t::fmi3Instance) { x::free_instance::<M>(instance) }
            $(#[$attr])* pub unsafe extern "C" fn fmi3EnterInitializationMode(instance: t::fmi3Instance, toleranceDefined: t::fmi3Boolean, tolerance: t::fmi3Float64, startTime: t::fmi3Float64, stopTimeDefined: t::fmi3Boolean, stopTime: t::fmi3Float64) -> t::fmi3Status {
                let _ = (toleranceDefined, tolerance);
                x::enter_initialization_mode::<M>(instance, startTime, stopTimeDefined, stopTime) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: t::fmi3Instance) -> t::fmi3Status { x::simple::<M>(instance, F::ExitInitializationMode) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3EnterEventMode(instance: t::fmi3Instance) -> t::fmi3Status { x::simple::<M>(instance, F::EnterEventMode) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3Terminate(instance: t::fmi3Instance) -> t::fmi3Status { x::simple::<M>(instance, F::Terminate) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3Reset(instance: t::fmi3Instance) -> t::fmi3Status { x::simple::<M>(instance, F::Reset) as _ }

            $(#[$attr])* pub unsafe extern "C" fn fmi3GetFloat32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Float32, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetFloat32, "Float32", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetFloat64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Float64, nValues: usize) -> t::fmi3Status { x::get_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetInt8(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Int8, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetInt8, "Int8", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetUInt8(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3UInt8, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetUInt8, "UInt8", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetInt16(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Int16, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetInt16, "Int16", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetUInt16(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3UInt16, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetUInt16, "UInt16", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetInt32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Int32, nValues: usize) -> t::fmi3Status { x::get_int32::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetUInt32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3UInt32, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetUInt32, "UInt32", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetInt64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Int64, nValues: usize) -> t::fmi3Status { x::get_int64::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetUInt64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3UInt64, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetUInt64, "UInt64", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetBoolean(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Boolean, nValues: usize) -> t::fmi3Status { x::get_boolean::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetString(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3String, nValues: usize) -> t::fmi3Status { x::get_none::<M, _>(instance, F::GetString, "String", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetBinary(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, valueSizes: *mut usize, values: *mut t::fmi3Binary, nValues: usize) -> t::fmi3Status {
                x::get_binary::<M>(instance, valueReferences, nValueReferences, valueSizes, values.cast(), nValues) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetClock(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *mut t::fmi3Clock) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, values);
                x::not_provided::<M>(instance, F::GetClock, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetFloat32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Float32, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetFloat32, "Float32", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetFloat64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Float64, nValues: usize) -> t::fmi3Status { x::set_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetInt8(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Int8, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetInt8, "Int8", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetUInt8(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3UInt8, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetUInt8, "UInt8", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetInt16(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Int16, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetInt16, "Int16", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetUInt16(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3UInt16, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetUInt16, "UInt16", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetInt32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Int32, nValues: usize) -> t::fmi3Status { x::set_int32::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetUInt32(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3UInt32, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetUInt32, "UInt32", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetInt64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Int64, nValues: usize) -> t::fmi3Status { x::set_int64::<M>(instance, valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetUInt64(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3UInt64, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetUInt64, "UInt64", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetBoolean(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Boolean, nValues: usize) -> t::fmi3Status { x::set_boolean::<M>(instance, valueReferences, nValueReferences, values.cast(), nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetString(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3String, nValues: usize) -> t::fmi3Status { x::set_none::<M, _>(instance, F::SetString, "String", valueReferences, nValueReferences, values, nValues) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetBinary(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, valueSizes: *const usize, values: *const t::fmi3Binary, nValues: usize) -> t::fmi3Status {
                x::set_binary::<M>(instance, valueReferences, nValueReferences, valueSizes, values.cast(), nValues) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetClock(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, values: *const t::fmi3Clock) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, values);
                x::not_provided::<M>(instance, F::SetClock, x::NO_CLOCKS) as _
            }

            $(#[$attr])* pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(instance: t::fmi3Instance, valueReference: VR, nDependencies: *mut usize) -> t::fmi3Status {
                let _ = (valueReference, nDependencies);
                x::not_provided::<M>(instance, F::GetNumberOfVariableDependencies, x::NO_DEPENDENCIES) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetVariableDependencies(instance: t::fmi3Instance, dependent: VR, elementIndicesOfDependent: *mut usize, independents: *mut VR, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut t::fmi3DependencyKind, nDependencies: usize) -> t::fmi3Status {
                let _ = (dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds, nDependencies);
                x::not_provided::<M>(instance, F::GetVariableDependencies, x::NO_DEPENDENCIES) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetFMUState(instance: t::fmi3Instance, FMUState: *mut t::fmi3FMUState) -> t::fmi3Status { x::get_fmu_state::<M>(instance, FMUState) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetFMUState(instance: t::fmi3Instance, FMUState: t::fmi3FMUState) -> t::fmi3Status { x::set_fmu_state::<M>(instance, FMUState) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3FreeFMUState(instance: t::fmi3Instance, FMUState: *mut t::fmi3FMUState) -> t::fmi3Status { x::free_fmu_state::<M>(instance, FMUState) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SerializedFMUStateSize(instance: t::fmi3Instance, FMUState: t::fmi3FMUState, size: *mut usize) -> t::fmi3Status { x::serialized_fmu_state_size::<M>(instance, FMUState, size) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SerializeFMUState(instance: t::fmi3Instance, FMUState: t::fmi3FMUState, serializedState: *mut t::fmi3Byte, size: usize) -> t::fmi3Status { x::serialize_fmu_state::<M>(instance, FMUState, serializedState, size) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3DeserializeFMUState(instance: t::fmi3Instance, serializedState: *const t::fmi3Byte, size: usize, FMUState: *mut t::fmi3FMUState) -> t::fmi3Status { x::deserialize_fmu_state::<M>(instance, serializedState, size, FMUState) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetDirectionalDerivative(instance: t::fmi3Instance, unknowns: *const VR, nUnknowns: usize, knowns: *const VR, nKnowns: usize, seed: *const t::fmi3Float64, nSeed: usize, sensitivity: *mut t::fmi3Float64, nSensitivity: usize) -> t::fmi3Status {
                let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
                x::not_provided::<M>(instance, F::GetDirectionalDerivative, "directional derivatives are not provided (providesDirectionalDerivatives=\"false\")") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetAdjointDerivative(instance: t::fmi3Instance, unknowns: *const VR, nUnknowns: usize, knowns: *const VR, nKnowns: usize, seed: *const t::fmi3Float64, nSeed: usize, sensitivity: *mut t::fmi3Float64, nSensitivity: usize) -> t::fmi3Status {
                let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity);
                x::not_provided::<M>(instance, F::GetAdjointDerivative, "adjoint derivatives are not provided (providesAdjointDerivatives=\"false\")") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: t::fmi3Instance) -> t::fmi3Status {
                x::not_provided::<M>(instance, F::EnterConfigurationMode, "this FMU has no structural parameters, so there is nothing to configure") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: t::fmi3Instance) -> t::fmi3Status {
                x::not_provided::<M>(instance, F::ExitConfigurationMode, "this FMU has no structural parameters, so it never enters Configuration Mode") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetIntervalDecimal(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, intervals: *mut t::fmi3Float64, qualifiers: *mut t::fmi3IntervalQualifier) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, intervals, qualifiers);
                x::not_provided::<M>(instance, F::GetIntervalDecimal, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetIntervalFraction(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, counters: *mut t::fmi3UInt64, resolutions: *mut t::fmi3UInt64, qualifiers: *mut t::fmi3IntervalQualifier) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, counters, resolutions, qualifiers);
                x::not_provided::<M>(instance, F::GetIntervalFraction, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetShiftDecimal(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, shifts: *mut t::fmi3Float64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, shifts);
                x::not_provided::<M>(instance, F::GetShiftDecimal, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetShiftFraction(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, counters: *mut t::fmi3UInt64, resolutions: *mut t::fmi3UInt64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, counters, resolutions);
                x::not_provided::<M>(instance, F::GetShiftFraction, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetIntervalDecimal(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, intervals: *const t::fmi3Float64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, intervals);
                x::not_provided::<M>(instance, F::SetIntervalDecimal, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetIntervalFraction(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, counters: *const t::fmi3UInt64, resolutions: *const t::fmi3UInt64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, counters, resolutions);
                x::not_provided::<M>(instance, F::SetIntervalFraction, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetShiftDecimal(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, shifts: *const t::fmi3Float64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, shifts);
                x::not_provided::<M>(instance, F::SetShiftDecimal, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetShiftFraction(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, counters: *const t::fmi3UInt64, resolutions: *const t::fmi3UInt64) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, counters, resolutions);
                x::not_provided::<M>(instance, F::SetShiftFraction, x::NO_CLOCKS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: t::fmi3Instance) -> t::fmi3Status {
                x::not_provided::<M>(instance, F::EvaluateDiscreteStates, x::NO_EVENTS) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3UpdateDiscreteStates(instance: t::fmi3Instance, discreteStatesNeedUpdate: *mut t::fmi3Boolean, terminateSimulation: *mut t::fmi3Boolean, nominalsOfContinuousStatesChanged: *mut t::fmi3Boolean, valuesOfContinuousStatesChanged: *mut t::fmi3Boolean, nextEventTimeDefined: *mut t::fmi3Boolean, nextEventTime: *mut t::fmi3Float64) -> t::fmi3Status {
                let _ = (discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime);
                x::not_provided::<M>(instance, F::UpdateDiscreteStates, x::NO_EVENTS) as _
            }

            $(#[$attr])* pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: t::fmi3Instance) -> t::fmi3Status { x::not_provided::<M>(instance, F::EnterContinuousTimeMode, x::NO_ME) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3CompletedIntegratorStep(instance: t::fmi3Instance, noSetFMUStatePriorToCurrentPoint: t::fmi3Boolean, enterEventMode: *mut t::fmi3Boolean, terminateSimulation: *mut t::fmi3Boolean) -> t::fmi3Status {
                let _ = (noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation);
                x::not_provided::<M>(instance, F::CompletedIntegratorStep, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetTime(instance: t::fmi3Instance, time: t::fmi3Float64) -> t::fmi3Status { let _ = time; x::not_provided::<M>(instance, F::SetTime, x::NO_ME) as _ }
            $(#[$attr])* pub unsafe extern "C" fn fmi3SetContinuousStates(instance: t::fmi3Instance, continuousStates: *const t::fmi3Float64, nContinuousStates: usize) -> t::fmi3Status {
                let _ = (continuousStates, nContinuousStates);
                x::not_provided::<M>(instance, F::SetContinuousStates, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(instance: t::fmi3Instance, derivatives: *mut t::fmi3Float64, nContinuousStates: usize) -> t::fmi3Status {
                let _ = (derivatives, nContinuousStates);
                x::not_provided::<M>(instance, F::GetContinuousStateDerivatives, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetEventIndicators(instance: t::fmi3Instance, eventIndicators: *mut t::fmi3Float64, nEventIndicators: usize) -> t::fmi3Status {
                let _ = (eventIndicators, nEventIndicators);
                x::not_provided::<M>(instance, F::GetEventIndicators, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetContinuousStates(instance: t::fmi3Instance, continuousStates: *mut t::fmi3Float64, nContinuousStates: usize) -> t::fmi3Status {
                let _ = (continuousStates, nContinuousStates);
                x::not_provided::<M>(instance, F::GetContinuousStates, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(instance: t::fmi3Instance, nominals: *mut t::fmi3Float64, nContinuousStates: usize) -> t::fmi3Status {
                let _ = (nominals, nContinuousStates);
                x::not_provided::<M>(instance, F::GetNominalsOfContinuousStates, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(instance: t::fmi3Instance, nEventIndicators: *mut usize) -> t::fmi3Status {
                let _ = nEventIndicators;
                x::not_provided::<M>(instance, F::GetNumberOfEventIndicators, x::NO_ME) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(instance: t::fmi3Instance, nContinuousStates: *mut usize) -> t::fmi3Status {
                let _ = nContinuousStates;
                x::not_provided::<M>(instance, F::GetNumberOfContinuousStates, x::NO_ME) as _
            }

            $(#[$attr])* pub unsafe extern "C" fn fmi3EnterStepMode(instance: t::fmi3Instance) -> t::fmi3Status {
                x::not_provided::<M>(instance, F::EnterStepMode, "without event mode the FMU enters Step Mode in fmi3ExitInitializationMode") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3GetOutputDerivatives(instance: t::fmi3Instance, valueReferences: *const VR, nValueReferences: usize, orders: *const t::fmi3Int32, values: *mut t::fmi3Float64, nValues: usize) -> t::fmi3Status {
                let _ = (valueReferences, nValueReferences, orders, values, nValues);
                x::not_provided::<M>(instance, F::GetOutputDerivatives, "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")") as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3DoStep(instance: t::fmi3Instance, currentCommunicationPoint: t::fmi3Float64, communicationStepSize: t::fmi3Float64, noSetFMUStatePriorToCurrentPoint: t::fmi3Boolean, eventHandlingNeeded: *mut t::fmi3Boolean, terminateSimulation: *mut t::fmi3Boolean, earlyReturn: *mut t::fmi3Boolean, lastSuccessfulTime: *mut t::fmi3Float64) -> t::fmi3Status {
                let _ = noSetFMUStatePriorToCurrentPoint;
                x::do_step::<M>(instance, currentCommunicationPoint, communicationStepSize, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) as _
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi3ActivateModelPartition(instance: t::fmi3Instance, clockReference: VR, activationTime: t::fmi3Float64) -> t::fmi3Status {
                let _ = (clockReference, activationTime);
                x::not_provided::<M>(instance, F::ActivateModelPartition, "this FMU is a Co-Simulation FMU and has no model partitions (no Scheduled Execution interface)") as _
            }
        }
    };
}

/// Why the clock functions fail.
pub const NO_CLOCKS: &str = "this FMU declares no clocks";
/// Why the dependency queries fail.
pub const NO_DEPENDENCIES: &str =
    "variable dependencies are not provided (providesPerElementDependencies=\"false\")";
/// Why the event-mode functions fail.
pub const NO_EVENTS: &str =
    "this FMU has no event mode (hasEventMode=\"false\"); its discrete states change only in fmi3DoStep";
/// Why the Model Exchange functions fail.
pub const NO_ME: &str =
    "this FMU is a Co-Simulation FMU only and provides no Model Exchange interface";

// ---- instance and state boxes ------------------------------------------------------------

/// What an `fmi3Instance` points to; the model tag at offset 0 (`repr(C)`) as in the FMI 2.0
/// layer, with another salt, so an FMI 2.0 component of the same model is refused too.
#[repr(C)]
struct Component<M: Model> {
    tag: u64,
    inst: Instance<M>,
}

/// What an `fmi3FMUState` points to.
#[repr(C)]
struct StateBox<M: Model> {
    tag: u64,
    snap: Snapshot<M>,
}

const INSTANCE_TAG_SALT: u64 = 0x0f13_0000_0f13_0000;
const STATE_TAG_SALT: u64 = 0x5a5a_0f13_5a5a_0f13;

fn tag_of<M: Model>() -> u64 {
    (fmi2::snapshot::fnv1a(M::info().model_identifier.as_bytes()) ^ INSTANCE_TAG_SALT) | 1
}

unsafe fn component<'a, M: Model>(c: fmi3Instance) -> Option<&'a mut Component<M>> {
    let comp = (c as *mut Component<M>).as_mut()?;
    (comp.tag == tag_of::<M>()).then_some(comp)
}

unsafe fn state_box<'a, M: Model>(s: fmi3FMUState) -> Option<&'a mut StateBox<M>> {
    let b = (s as *mut StateBox<M>).as_mut()?;
    (b.tag == tag_of::<M>() ^ STATE_TAG_SALT).then_some(b)
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "an unknown panic".into()
    }
}

/// The common frame of every instance function: the pointer check, the panic boundary, the
/// state-machine check and the status mapping.
unsafe fn with<M: Model>(
    c: fmi3Instance,
    f: Function,
    op: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi3Status {
    let Some(comp) = component::<M>(c) else {
        // Nothing to log through: there is no valid instance.
        return fmi3Error;
    };
    let inst = &mut comp.inst;
    match catch_unwind(AssertUnwindSafe(|| inst.call(f, op))) {
        Ok(status) => status as fmi3Status,
        Err(p) => {
            inst.state = State::Fatal;
            let msg = format!(
                "{}: internal error: {}. The instance is unusable; free it with fmi3FreeInstance.",
                f.name(),
                panic_message(p.as_ref())
            );
            let _ = catch_unwind(AssertUnwindSafe(|| inst.logger.status(Status::Fatal, &msg)));
            fmi3Fatal
        }
    }
}

/// Builds a slice from a C array, refusing NULL with n > 0.
unsafe fn slice<'a, T>(p: *const T, n: usize, f: Function, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(Fail::error(format!(
            "{}: the argument {what} is NULL although {n} values were announced.",
            f.name()
        )));
    }
    Ok(std::slice::from_raw_parts(p, n))
}

unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    f: Function,
    what: &str,
) -> CallResult<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(Fail::error(format!(
            "{}: the argument {what} is NULL although {n} values were announced.",
            f.name()
        )));
    }
    Ok(std::slice::from_raw_parts_mut(p, n))
}

unsafe fn out_ptr<'a, T>(p: *mut T, f: Function, what: &str) -> CallResult<&'a mut T> {
    p.as_mut()
        .ok_or_else(|| Fail::error(format!("{}: the argument {what} is NULL.", f.name())))
}

unsafe fn c_str<'a>(p: *const c_char) -> Option<std::borrow::Cow<'a, str>> {
    (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy())
}

/// Every variable of this layer is a scalar, so `nValues` must equal `nValueReferences`
/// (FMI 3.0 §2.2.7.2: nValues is the total number of elements).
fn check_counts(f: Function, n_vr: usize, n_values: usize) -> CallResult {
    if n_values == n_vr {
        Ok(())
    } else {
        Err(Fail::error(format!(
            "{}: nValues = {n_values} but the {n_vr} value references name {n_vr} scalar variables (this FMU has no arrays), so nValues must be {n_vr}.",
            f.name()
        )))
    }
}

// ---- the importer's logger -----------------------------------------------------------------

type LogFn = unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// `fmi3LogMessageCallback` of the importer (FMI 3.0 §2.3.1); `None`: the importer gave no
/// callback, messages are dropped.
struct CallbackSink {
    log: Option<LogFn>,
    env: fmi3InstanceEnvironment,
}

// SAFETY: the importer's callback and environment pointer are opaque values handed back to
// the importer; FMI requires the callback to be usable from whichever thread uses the instance.
unsafe impl Send for CallbackSink {}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NUL bytes replaced")
}

impl LogSink for CallbackSink {
    fn emit(&self, _instance_name: &str, status: Status, category: &str, message: &str) {
        let Some(log) = self.log else { return };
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: the importer's callback with NUL-terminated strings that outlive the call.
        unsafe {
            log(
                self.env,
                status as fmi3Status,
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

/// An instance's logger with FMI 3.0's default categories (§2.2.4 "Status Returned by Functions
/// and Logging Mechanism"): with `loggingOn` every category; without it only the messages of
/// fmi3Error and fmi3Fatal, which the standard asks for whatever the logging settings, and no
/// warnings, discards or notices. `fmi3SetDebugLogging` changes any of them.
pub fn logger(name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Logger {
    let mut logger = Logger::new(name, sink, logging_on);
    if !logging_on {
        let quiet = [
            Category::StatusWarning.name(),
            Category::StatusDiscard.name(),
        ];
        logger
            .set_debug_logging(false, &quiet)
            .expect("both are declared categories");
    }
    logger
}

// ---- functions without an instance ------------------------------------------------------------

pub unsafe fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: this FMU offers
/// the Co-Simulation interface only; the call is explained to the logger and returns NULL.
pub unsafe fn refuse_interface<M: Model>(
    function: &str,
    interface: &str,
    instance_name: fmi3String,
    env: fmi3InstanceEnvironment,
    log: Option<LogFn>,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let name = c_str(instance_name)
            .map(|s| s.into_owned())
            .unwrap_or_default();
        let logger = logger(name, Box::new(CallbackSink { log, env }), false);
        logger.status(
            Status::Error,
            &format!(
                "{function}: {} is a Co-Simulation FMU only; it has no {interface} interface (use fmi3InstantiateCoSimulation).",
                M::info().model_identifier
            ),
        );
    }));
    ptr::null_mut()
}

/// `fmi3InstantiateCoSimulation` (FMI 3.0 §2.3.1). Refuses a NULL or empty instance name,
/// another instantiation token, event mode and required intermediate variables (this FMU
/// declares neither); `earlyReturnAllowed` is accepted (it never returns early).
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log: Option<LogFn>,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = c_str(instance_name).map(|s| s.into_owned());
        let logger = logger(
            name.clone().unwrap_or_default(),
            Box::new(CallbackSink { log, env }),
            logging_on,
        );
        let info = M::info();
        let fail = |msg: String| {
            logger.status(Status::Error, &msg);
            ptr::null_mut()
        };
        if !name.as_deref().is_some_and(|n| !n.trim().is_empty()) {
            return fail(format!(
                "fmi3InstantiateCoSimulation: the instance name is NULL or empty; {} needs a name to report messages under.",
                info.model_identifier
            ));
        }
        let expected = fmi2::model::guid_of(info);
        let given = c_str(token).map(|s| s.into_owned());
        if given.as_deref() != Some(expected.as_str()) {
            return fail(format!(
                "fmi3InstantiateCoSimulation: instantiationToken = {} but this binary of {} has the token {expected}; the modelDescription.xml does not belong to this binary.",
                given.as_deref().unwrap_or("NULL"),
                info.model_identifier
            ));
        }
        if event_mode_used {
            return fail(format!(
                "fmi3InstantiateCoSimulation: eventModeUsed = true was requested, but {} has no event mode (hasEventMode=\"false\" in its model description).",
                info.model_identifier
            ));
        }
        if n_required > 0 {
            return fail(format!(
                "fmi3InstantiateCoSimulation: {n_required} required intermediate variables were given (the first {}), but {} provides no intermediate update (providesIntermediateUpdate=\"false\"), so it can give none.",
                if required.is_null() { "NULL".to_string() } else { (*required).to_string() },
                info.model_identifier
            ));
        }
        // FMI 3.0 §2.3.1: resourcePath is a native path (with a trailing separator), not a URI.
        let resources = c_str(resource_path)
            .filter(|p| !p.is_empty())
            .map(|p| PathBuf::from(p.into_owned()));
        let comp = Box::new(Component {
            tag: tag_of::<M>(),
            inst: Instance::<M>::new(logger, resources),
        });
        Box::into_raw(comp) as fmi3Instance
    }));
    result.unwrap_or(ptr::null_mut())
}

pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(comp) = component::<M>(c) {
            comp.tag = 0;
            drop(Box::from_raw(comp as *mut Component<M>));
        }
    }));
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    let f = Function::SetDebugLogging;
    with::<M>(c, f, |inst| {
        let cats = slice(categories, n, f, "categories")?;
        let mut names = Vec::with_capacity(n);
        for (i, &p) in cats.iter().enumerate() {
            let Some(s) = c_str(p) else {
                return Err(Fail::error(format!(
                    "fmi3SetDebugLogging: category number {i} is NULL."
                )));
            };
            let s = s.into_owned();
            if s != LOG_ALL && !Category::ALL.iter().any(|c| c.name() == s) {
                return Err(Fail::error(format!(
                    "fmi3SetDebugLogging: the log category \"{s}\" is not declared by this FMU (declared: {}, {LOG_ALL}).",
                    Category::ALL.map(|c| c.name()).join(", ")
                )));
            }
            names.push(s);
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        inst.logger
            .set_debug_logging(on, &refs)
            .map_err(Fail::error)
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    start: fmi3Float64,
    stop_defined: fmi3Boolean,
    stop: fmi3Float64,
) -> fmi3Status {
    with::<M>(c, Function::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode(start, stop_defined.then_some(stop))
    })
}

/// The functions without arguments besides the instance.
pub unsafe fn simple<M: Model>(c: fmi3Instance, f: Function) -> fmi3Status {
    with::<M>(c, f, |inst| match f {
        Function::ExitInitializationMode => inst.exit_initialization_mode(),
        Function::Terminate => inst.terminate(),
        Function::Reset => inst.reset(),
        Function::EnterEventMode => Err(Fail::error(format!("{}: {NO_EVENTS}.", f.name()))),
        _ => unreachable!("simple() is called for the functions above only"),
    })
}

pub unsafe fn not_provided<M: Model>(c: fmi3Instance, f: Function, why: &str) -> fmi3Status {
    with::<M>(c, f, |_| Err(Fail::error(format!("{}: {why}.", f.name()))))
}

// ---- get/set ------------------------------------------------------------------------------

/// A get function of a type this FMU declares no variable of.
pub unsafe fn get_none<M: Model, T>(
    c: fmi3Instance,
    f: Function,
    access: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n_values: usize,
) -> fmi3Status {
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        slice_mut(values, n_values, f, "values")?;
        inst.check_no_variables(f, access, vrs)
    })
}

/// A set function of a type this FMU declares no variable of.
pub unsafe fn set_none<M: Model, T>(
    c: fmi3Instance,
    f: Function,
    access: &str,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
) -> fmi3Status {
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        slice(values, n_values, f, "values")?;
        inst.check_no_variables(f, access, vrs)
    })
}

pub unsafe fn get_binary<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    sizes: *mut usize,
    values: *mut fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    let f = Function::GetBinary;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        slice_mut(sizes, n_values, f, "valueSizes")?;
        slice_mut(values, n_values, f, "values")?;
        inst.check_no_variables(f, "Binary", vrs)
    })
}

pub unsafe fn set_binary<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    sizes: *const usize,
    values: *const fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    let f = Function::SetBinary;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        slice(sizes, n_values, f, "valueSizes")?;
        slice(values, n_values, f, "values")?;
        inst.check_no_variables(f, "Binary", vrs)
    })
}

/// The frame of the typed get functions: the arrays, their lengths, then the instance.
unsafe fn get_typed<M: Model, T>(
    c: fmi3Instance,
    f: Function,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut T,
    n_values: usize,
    op: impl FnOnce(&mut Instance<M>, &[u32], &mut [T]) -> CallResult,
) -> fmi3Status {
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        let out = slice_mut(values, n_values, f, "values")?;
        op(inst, vrs, out)
    })
}

/// The frame of the typed set functions.
unsafe fn set_typed<M: Model, T>(
    c: fmi3Instance,
    f: Function,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const T,
    n_values: usize,
    op: impl FnOnce(&mut Instance<M>, &[u32], &[T]) -> CallResult,
) -> fmi3Status {
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "valueReferences")?;
        check_counts(f, nvr, n_values)?;
        let vals = slice(values, n_values, f, "values")?;
        op(inst, vrs, vals)
    })
}

pub unsafe fn get_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n: usize,
) -> fmi3Status {
    get_typed::<M, _>(c, Function::GetFloat64, vr, nvr, values, n, |i, v, o| {
        i.get_float64(v, o)
    })
}

pub unsafe fn get_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n: usize,
) -> fmi3Status {
    get_typed::<M, _>(c, Function::GetInt32, vr, nvr, values, n, |i, v, o| {
        i.get_int32(v, o)
    })
}

pub unsafe fn get_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int64,
    n: usize,
) -> fmi3Status {
    get_typed::<M, _>(c, Function::GetInt64, vr, nvr, values, n, |i, v, o| {
        i.get_int64(v, o)
    })
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n: usize,
) -> fmi3Status {
    // Written as whole `bool`s (0 or 1): the caller's buffer is never read.
    get_typed::<M, _>(c, Function::GetBoolean, vr, nvr, values, n, |i, v, o| {
        i.get_boolean(v, o)
    })
}

pub unsafe fn set_float64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n: usize,
) -> fmi3Status {
    set_typed::<M, _>(c, Function::SetFloat64, vr, nvr, values, n, |i, v, x| {
        i.set_float64(v, x)
    })
}

pub unsafe fn set_int32<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n: usize,
) -> fmi3Status {
    set_typed::<M, _>(c, Function::SetInt32, vr, nvr, values, n, |i, v, x| {
        i.set_int32(v, x)
    })
}

pub unsafe fn set_int64<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    n: usize,
) -> fmi3Status {
    set_typed::<M, _>(c, Function::SetInt64, vr, nvr, values, n, |i, v, x| {
        i.set_int64(v, x)
    })
}

/// `values` as bytes: a C `bool` array may hold any byte, and any non-zero byte is true.
pub unsafe fn set_boolean<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const u8,
    n: usize,
) -> fmi3Status {
    set_typed::<M, _>(c, Function::SetBoolean, vr, nvr, values, n, |i, v, x| {
        let bools: Vec<bool> = x.iter().map(|&b| b != 0).collect();
        i.set_boolean(v, &bools)
    })
}

// ---- FMU states ------------------------------------------------------------------------------

pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    let f = Function::GetFMUState;
    with::<M>(c, f, |inst| {
        let slot = out_ptr(state, f, "FMUState")?;
        let snap = inst.snapshot();
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(StateBox {
                tag: tag_of::<M>() ^ STATE_TAG_SALT,
                snap,
            })) as fmi3FMUState;
        } else {
            // A state returned earlier: overwrite it in place (FMI 3.0 §2.2.7.4).
            let b = state_box::<M>(*slot).ok_or_else(|| {
                Fail::error(
                    "fmi3GetFMUState: *FMUState is neither NULL nor an FMU state of this FMU.",
                )
            })?;
            b.snap = snap;
        }
        Ok(())
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    let f = Function::SetFMUState;
    with::<M>(c, f, |inst| {
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error("fmi3SetFMUState: FMUState is NULL or not an FMU state of this FMU.")
        })?;
        inst.restore(&b.snap);
        Ok(())
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    let f = Function::FreeFMUState;
    with::<M>(c, f, |_inst| {
        let Some(slot) = state.as_mut() else {
            return Ok(());
        };
        if slot.is_null() {
            return Ok(());
        }
        let b = state_box::<M>(*slot).ok_or_else(|| {
            Fail::error("fmi3FreeFMUState: *FMUState is not an FMU state of this FMU.")
        })?;
        b.tag = 0;
        drop(Box::from_raw(b as *mut StateBox<M>));
        *slot = ptr::null_mut();
        Ok(())
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    let f = Function::SerializedFMUStateSize;
    with::<M>(c, f, |inst| {
        let out = out_ptr(size, f, "size")?;
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error(
                "fmi3SerializedFMUStateSize: FMUState is NULL or not an FMU state of this FMU.",
            )
        })?;
        *out = inst.serialize(&b.snap).len();
        Ok(())
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    buf: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    let f = Function::SerializeFMUState;
    with::<M>(c, f, |inst| {
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error("fmi3SerializeFMUState: FMUState is NULL or not an FMU state of this FMU.")
        })?;
        let bytes = inst.serialize(&b.snap);
        if size < bytes.len() {
            return Err(Fail::error(format!(
                "fmi3SerializeFMUState: the buffer holds {size} bytes but the state needs {} (ask fmi3SerializedFMUStateSize).",
                bytes.len()
            )));
        }
        let out = slice_mut(buf, bytes.len(), f, "serializedState")?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    buf: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    let f = Function::DeserializeFMUState;
    with::<M>(c, f, |inst| {
        let slot = out_ptr(state, f, "FMUState")?;
        let bytes = slice(buf, size, f, "serializedState")?;
        let snap = inst.deserialize(bytes)?;
        match state_box::<M>(*slot) {
            Some(b) => b.snap = snap,
            None => {
                *slot = Box::into_raw(Box::new(StateBox {
                    tag: tag_of::<M>() ^ STATE_TAG_SALT,
                    snap,
                })) as fmi3FMUState
            }
        }
        Ok(())
    })
}

// ---- stepping ----------------------------------------------------------------------------------

/// `fmi3DoStep` (FMI 3.0 §4.2.1): the step always completes, so `eventHandlingNeeded`,
/// `terminateSimulation` and `earlyReturn` are false and `lastSuccessfulTime` is its end.
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    let f = Function::DoStep;
    with::<M>(c, f, |inst| {
        let ev = out_ptr(event_handling_needed, f, "eventHandlingNeeded")?;
        let term = out_ptr(terminate_simulation, f, "terminateSimulation")?;
        let early = out_ptr(early_return, f, "earlyReturn")?;
        let last = out_ptr(last_successful_time, f, "lastSuccessfulTime")?;
        *ev = false;
        *term = false;
        *early = false;
        *last = inst.time();
        *last = inst.do_step(t, h)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Drop;
    impl LogSink for Drop {
        fn emit(&self, _: &str, _: Status, _: &str, _: &str) {}
    }

    #[test]
    fn without_logging_on_only_errors_and_fatal_errors_are_logged() {
        let quiet = logger("a".into(), Box::new(Drop), false);
        for (c, on) in [
            (Category::Events, false),
            (Category::StatusWarning, false),
            (Category::StatusDiscard, false),
            (Category::StatusError, true),
            (Category::StatusFatal, true),
        ] {
            assert_eq!(quiet.is_enabled(c), on, "{}", c.name());
        }
        let loud = logger("a".into(), Box::new(Drop), true);
        assert!(Category::ALL.iter().all(|c| loud.is_enabled(*c)));
    }
}
