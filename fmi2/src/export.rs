//! The C boundary, and the only module with `unsafe` code.
//!
//! Every exported function reads the same way: panic boundary, null and length checks, state
//! check, delegate to the safe [`Instance`], map the result to an `fmi2Status`. The exported
//! symbols themselves are generated in each FMU crate by [`fmi2_export!`](crate::fmi2_export),
//! because a cdylib does not reliably re-export `#[no_mangle]` functions of an rlib.

#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use crate::ffi::*;
use crate::instance::{CallResult, Fail, Instance};
use crate::logging::{Category, LogSink, Logger, Status};
use crate::model::Model;
use crate::snapshot::Snapshot;
use crate::states::{Function, State};
use std::ffi::{CStr, CString};
use std::os::raw::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr;

/// Generates the 34 FMI 2.0 co-simulation functions for a model type in a module
/// `fmi2_exports`, as unmangled C symbols. Invoke it in the FMU's own `cdylib` crate only
/// (`fmus/*/src/lib.rs`): two crates with the same unmangled symbols linked into one binary make
/// the linker pick one of them silently (or fail), so no library that tests or tools link may
/// carry the exports.
///
/// `fmi2_export!(@module NAME, MODEL, TYPES, [ATTRS])` generates them from another set of C type
/// aliases (the ABI test uses the `fmi-sys` crate's bindgen output of the standard headers).
#[macro_export]
macro_rules! fmi2_export {
    ($model:ty) => {
        $crate::fmi2_export!(@module fmi2_exports, $model, $crate::ffi, [no_mangle]);
    };
    (@module $name:ident, $model:ty, $types:path, [$($attr:meta),*]) => {
        /// The FMI 2.0 co-simulation entry points of this FMU.
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments, unused_imports)]
        pub mod $name {
            use super::*;
            use $types as t;
            use $crate::export as x;
            type M = $model;

            $(#[$attr])* pub unsafe extern "C" fn fmi2GetTypesPlatform() -> t::fmi2String { x::types_platform() }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetVersion() -> t::fmi2String { x::version() }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetDebugLogging(c: t::fmi2Component, loggingOn: t::fmi2Boolean, nCategories: usize, categories: *const t::fmi2String) -> t::fmi2Status {
                x::set_debug_logging::<M>(c, loggingOn, nCategories, categories)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2Instantiate(instanceName: t::fmi2String, fmuType: t::fmi2Type, fmuGUID: t::fmi2String, fmuResourceLocation: t::fmi2String, functions: *const t::fmi2CallbackFunctions, visible: t::fmi2Boolean, loggingOn: t::fmi2Boolean) -> t::fmi2Component {
                x::instantiate::<M>(instanceName, fmuType, fmuGUID, fmuResourceLocation, functions.cast(), visible, loggingOn)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2FreeInstance(c: t::fmi2Component) { x::free_instance::<M>(c) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetupExperiment(c: t::fmi2Component, toleranceDefined: t::fmi2Boolean, tolerance: t::fmi2Real, startTime: t::fmi2Real, stopTimeDefined: t::fmi2Boolean, stopTime: t::fmi2Real) -> t::fmi2Status {
                x::setup_experiment::<M>(c, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2EnterInitializationMode(c: t::fmi2Component) -> t::fmi2Status { x::enter_initialization_mode::<M>(c) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2ExitInitializationMode(c: t::fmi2Component) -> t::fmi2Status { x::exit_initialization_mode::<M>(c) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2Terminate(c: t::fmi2Component) -> t::fmi2Status { x::terminate::<M>(c) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2Reset(c: t::fmi2Component) -> t::fmi2Status { x::reset::<M>(c) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetReal(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *mut t::fmi2Real) -> t::fmi2Status { x::get_real::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetInteger(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *mut t::fmi2Integer) -> t::fmi2Status { x::get_integer::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetBoolean(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *mut t::fmi2Boolean) -> t::fmi2Status { x::get_boolean::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetString(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *mut t::fmi2String) -> t::fmi2Status { x::get_string::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetReal(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *const t::fmi2Real) -> t::fmi2Status { x::set_real::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetInteger(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *const t::fmi2Integer) -> t::fmi2Status { x::set_integer::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetBoolean(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *const t::fmi2Boolean) -> t::fmi2Status { x::set_boolean::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetString(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, value: *const t::fmi2String) -> t::fmi2Status { x::set_string::<M>(c, vr, nvr, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetFMUstate(c: t::fmi2Component, FMUstate: *mut t::fmi2FMUstate) -> t::fmi2Status { x::get_fmu_state::<M>(c, FMUstate) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetFMUstate(c: t::fmi2Component, FMUstate: t::fmi2FMUstate) -> t::fmi2Status { x::set_fmu_state::<M>(c, FMUstate) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2FreeFMUstate(c: t::fmi2Component, FMUstate: *mut t::fmi2FMUstate) -> t::fmi2Status { x::free_fmu_state::<M>(c, FMUstate) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: t::fmi2Component, FMUstate: t::fmi2FMUstate, size: *mut usize) -> t::fmi2Status { x::serialized_fmu_state_size::<M>(c, FMUstate, size) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SerializeFMUstate(c: t::fmi2Component, FMUstate: t::fmi2FMUstate, serializedState: *mut t::fmi2Byte, size: usize) -> t::fmi2Status { x::serialize_fmu_state::<M>(c, FMUstate, serializedState, size) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: t::fmi2Component, serializedState: *const t::fmi2Byte, size: usize, FMUstate: *mut t::fmi2FMUstate) -> t::fmi2Status { x::deserialize_fmu_state::<M>(c, serializedState, size, FMUstate) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: t::fmi2Component, vUnknown_ref: *const t::fmi2ValueReference, nUnknown: usize, vKnown_ref: *const t::fmi2ValueReference, nKnown: usize, dvKnown: *const t::fmi2Real, dvUnknown: *mut t::fmi2Real) -> t::fmi2Status {
                let _ = (vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
                x::not_provided::<M>(c, $crate::states::Function::GetDirectionalDerivative, "directional derivatives are not provided (providesDirectionalDerivative=\"false\")")
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, order: *const t::fmi2Integer, value: *const t::fmi2Real) -> t::fmi2Status {
                let _ = (vr, nvr, order, value);
                x::not_provided::<M>(c, $crate::states::Function::SetRealInputDerivatives, "input derivatives cannot be used (canInterpolateInputs=\"false\")")
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: t::fmi2Component, vr: *const t::fmi2ValueReference, nvr: usize, order: *const t::fmi2Integer, value: *mut t::fmi2Real) -> t::fmi2Status {
                let _ = (vr, nvr, order, value);
                x::not_provided::<M>(c, $crate::states::Function::GetRealOutputDerivatives, "output derivatives are not provided (maxOutputDerivativeOrder=\"0\")")
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2DoStep(c: t::fmi2Component, currentCommunicationPoint: t::fmi2Real, communicationStepSize: t::fmi2Real, noSetFMUStatePriorToCurrentPoint: t::fmi2Boolean) -> t::fmi2Status {
                x::do_step::<M>(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2CancelStep(c: t::fmi2Component) -> t::fmi2Status {
                x::not_provided::<M>(c, $crate::states::Function::CancelStep, "steps are never asynchronous, so there is no step to cancel")
            }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetStatus(c: t::fmi2Component, s: t::fmi2StatusKind, value: *mut t::fmi2Status) -> t::fmi2Status { x::get_status::<M>(c, s, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetRealStatus(c: t::fmi2Component, s: t::fmi2StatusKind, value: *mut t::fmi2Real) -> t::fmi2Status { x::get_real_status::<M>(c, s, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetIntegerStatus(c: t::fmi2Component, s: t::fmi2StatusKind, value: *mut t::fmi2Integer) -> t::fmi2Status { x::get_integer_status::<M>(c, s, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetBooleanStatus(c: t::fmi2Component, s: t::fmi2StatusKind, value: *mut t::fmi2Boolean) -> t::fmi2Status { x::get_boolean_status::<M>(c, s, value) }
            $(#[$attr])* pub unsafe extern "C" fn fmi2GetStringStatus(c: t::fmi2Component, s: t::fmi2StatusKind, value: *mut t::fmi2String) -> t::fmi2Status { x::get_string_status::<M>(c, s, value) }
        }
    };
}

// ---- instance and state boxes ------------------------------------------------------------

/// What an `fmi2Component` points to. The tag identifies the model so that a pointer of another
/// FMU (or a freed one whose tag was cleared) is refused instead of being used. `repr(C)` puts
/// the tag at offset 0 for every model: with Rust's layout it sat at a model-dependent offset, so
/// checking another FMU's (smaller) component read past the end of its allocation.
#[repr(C)]
struct Component<M: Model> {
    tag: u64,
    inst: Instance<M>,
}

/// What an `fmi2FMUstate` points to; the tag at offset 0 like [`Component`]'s.
#[repr(C)]
struct StateBox<M: Model> {
    tag: u64,
    snap: Snapshot<M>,
}

fn tag_of<M: Model>() -> u64 {
    crate::snapshot::fnv1a(M::info().model_identifier.as_bytes()) | 1
}

const STATE_TAG_SALT: u64 = 0x5a5a_0000_5a5a_0000;

unsafe fn component<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Component<M>> {
    let comp = (c as *mut Component<M>).as_mut()?;
    (comp.tag == tag_of::<M>()).then_some(comp)
}

unsafe fn state_box<'a, M: Model>(s: fmi2FMUstate) -> Option<&'a mut StateBox<M>> {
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
    c: fmi2Component,
    f: Function,
    op: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> fmi2Status {
    let Some(comp) = component::<M>(c) else {
        // Nothing to log through: there is no valid instance.
        return fmi2Error;
    };
    let inst = &mut comp.inst;
    match catch_unwind(AssertUnwindSafe(|| inst.call(f, op))) {
        Ok(status) => status as fmi2Status,
        Err(p) => {
            inst.state = State::Fatal;
            let msg = format!(
                "{}: internal error: {}. The instance is unusable; free it with fmi2FreeInstance.",
                f.name(),
                panic_message(p.as_ref())
            );
            let _ = catch_unwind(AssertUnwindSafe(|| inst.logger.status(Status::Fatal, &msg)));
            fmi2Fatal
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

// ---- the importer's logger -----------------------------------------------------------------

type LoggerFn = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

struct CallbackSink {
    logger: LoggerFn,
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: the importer's logger and environment pointer are opaque values handed back to the
// importer; FMI requires the logger to be callable from whichever thread uses the instance.
unsafe impl Send for CallbackSink {}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).expect("NUL bytes replaced")
}

impl LogSink for CallbackSink {
    fn emit(&self, _instance_name: &str, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: a non-NULL logger given to fmi2Instantiate; "%s" with one C string argument.
        unsafe {
            (self.logger)(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

// ---- functions without an instance ------------------------------------------------------------

pub unsafe fn types_platform() -> fmi2String {
    c"default".as_ptr()
}

pub unsafe fn version() -> fmi2String {
    c"2.0".as_ptr()
}

/// Decodes `fmuResourceLocation`: a `file:` URI (percent-encoded), or a plain path.
pub fn resource_path(uri: &str) -> Option<PathBuf> {
    let rest = if let Some(r) = uri.strip_prefix("file://") {
        // file://host/path or file:///path: drop the (empty or localhost) authority.
        match r.find('/') {
            Some(i) => &r[i..],
            None => return None,
        }
    } else if let Some(r) = uri.strip_prefix("file:") {
        r
    } else if uri.starts_with('/') {
        uri
    } else {
        return None;
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3)?;
            if !hex.iter().all(u8::is_ascii_hexdigit) {
                return None;
            }
            let hex = std::str::from_utf8(hex).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(out).ok()?))
}

pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let Some(functions) = functions.as_ref() else {
            return ptr::null_mut();
        };
        let Some(logger) = functions.logger else {
            return ptr::null_mut();
        };
        let name = c_str(instance_name).map(|s| s.into_owned());
        let sink = CallbackSink {
            logger,
            env: functions.componentEnvironment,
            name: c_string(name.as_deref().unwrap_or("")),
        };
        let log = Logger::new(
            name.clone().unwrap_or_default(),
            Box::new(sink),
            logging_on != 0,
        );
        let info = M::info();
        let fail = |msg: String| {
            log.status(Status::Error, &msg);
            ptr::null_mut()
        };
        let name = match name {
            Some(n) if !n.is_empty() => n,
            _ => {
                return fail(format!(
                    "fmi2Instantiate: the instance name is NULL or empty; {} needs a name to report messages under.",
                    info.model_identifier
                ))
            }
        };
        if fmu_type != fmi2CoSimulation {
            return fail(format!(
                "fmi2Instantiate: fmuType = {fmu_type} ({}) was requested, but {} is a Co-Simulation FMU only (fmi2CoSimulation = 1).",
                if fmu_type == fmi2ModelExchange { "fmi2ModelExchange" } else { "not a valid fmi2Type" },
                info.model_identifier
            ));
        }
        let expected = crate::model::guid_of(info);
        let given = c_str(guid).map(|s| s.into_owned());
        if given.as_deref() != Some(expected.as_str()) {
            return fail(format!(
                "fmi2Instantiate: fmuGUID = {} but this binary of {} has GUID {expected}; the modelDescription.xml does not belong to this binary.",
                given.as_deref().unwrap_or("NULL"),
                info.model_identifier
            ));
        }
        let resources = match c_str(resource_location) {
            None => None,
            Some(uri) => {
                let p = resource_path(&uri);
                if p.is_none() {
                    log.log(
                        Status::Warning,
                        Category::StatusWarning,
                        &format!("fmi2Instantiate: fmuResourceLocation = \"{uri}\" is not a file: URI; it is ignored (this FMU needs no resources)."),
                    );
                }
                p
            }
        };
        let _ = name;
        let comp = Box::new(Component {
            tag: tag_of::<M>(),
            inst: Instance::<M>::new(log, resources),
        });
        Box::into_raw(comp) as fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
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
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetDebugLogging;
    with::<M>(c, f, |inst| {
        let cats = slice(categories, n, f, "categories")?;
        let mut names = Vec::with_capacity(n);
        for (i, &p) in cats.iter().enumerate() {
            match c_str(p) {
                Some(s) => names.push(s.into_owned()),
                None => {
                    return Err(Fail::error(format!(
                        "fmi2SetDebugLogging: category number {i} is NULL."
                    )))
                }
            }
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        inst.logger
            .set_debug_logging(on != 0, &refs)
            .map_err(Fail::error)
    })
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start: fmi2Real,
    stop_defined: fmi2Boolean,
    stop: fmi2Real,
) -> fmi2Status {
    with::<M>(c, Function::SetupExperiment, |inst| {
        inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
    })
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, Function::EnterInitializationMode, |i| {
        i.enter_initialization_mode()
    })
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, Function::ExitInitializationMode, |i| {
        i.exit_initialization_mode()
    })
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, Function::Terminate, |i| i.terminate())
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    with::<M>(c, Function::Reset, |i| i.reset())
}

pub unsafe fn get_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetReal;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let out = slice_mut(value, nvr, f, "value")?;
        inst.get_real(vrs, out)
    })
}

pub unsafe fn get_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Function::GetInteger;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let out = slice_mut(value, nvr, f, "value")?;
        inst.get_integer(vrs, out)
    })
}

pub unsafe fn get_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Function::GetBoolean;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let out = slice_mut(value, nvr, f, "value")?;
        let mut bools = vec![false; nvr];
        inst.get_boolean(vrs, &mut bools)?;
        for (o, b) in out.iter_mut().zip(bools) {
            *o = if b { fmi2True } else { fmi2False };
        }
        Ok(())
    })
}

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetString;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        slice_mut(value, nvr, f, "value")?;
        inst.check_string_vrs(f, vrs)
    })
}

pub unsafe fn set_real<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    let f = Function::SetReal;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let vals = slice(value, nvr, f, "value")?;
        inst.set_real(vrs, vals)
    })
}

pub unsafe fn set_integer<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    let f = Function::SetInteger;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let vals = slice(value, nvr, f, "value")?;
        inst.set_integer(vrs, vals)
    })
}

pub unsafe fn set_boolean<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let f = Function::SetBoolean;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        let vals = slice(value, nvr, f, "value")?;
        let bools: Vec<bool> = vals.iter().map(|&b| b != fmi2False).collect();
        inst.set_boolean(vrs, &bools)
    })
}

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let f = Function::SetString;
    with::<M>(c, f, |inst| {
        let vrs = slice(vr, nvr, f, "vr")?;
        slice(value, nvr, f, "value")?;
        inst.check_string_vrs(f, vrs)
    })
}

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::GetFMUstate;
    with::<M>(c, f, |inst| {
        let slot = out_ptr(state, f, "FMUstate")?;
        let snap = inst.snapshot();
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(StateBox {
                tag: tag_of::<M>() ^ STATE_TAG_SALT,
                snap,
            })) as fmi2FMUstate;
        } else {
            // A state returned earlier: overwrite it in place (FMI 2.0 §2.1.8).
            let b = state_box::<M>(*slot).ok_or_else(|| {
                Fail::error(
                    "fmi2GetFMUstate: *FMUstate is neither NULL nor an FMU state of this FMU.",
                )
            })?;
            b.snap = snap;
        }
        Ok(())
    })
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    let f = Function::SetFMUstate;
    with::<M>(c, f, |inst| {
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error("fmi2SetFMUstate: FMUstate is NULL or not an FMU state of this FMU.")
        })?;
        inst.restore(&b.snap);
        Ok(())
    })
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    let f = Function::FreeFMUstate;
    with::<M>(c, f, |_inst| {
        let Some(slot) = state.as_mut() else {
            return Ok(());
        };
        if slot.is_null() {
            return Ok(());
        }
        let b = state_box::<M>(*slot).ok_or_else(|| {
            Fail::error("fmi2FreeFMUstate: *FMUstate is not an FMU state of this FMU.")
        })?;
        b.tag = 0;
        drop(Box::from_raw(b as *mut StateBox<M>));
        *slot = ptr::null_mut();
        Ok(())
    })
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    let f = Function::SerializedFMUstateSize;
    with::<M>(c, f, |inst| {
        let out = out_ptr(size, f, "size")?;
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error(
                "fmi2SerializedFMUstateSize: FMUstate is NULL or not an FMU state of this FMU.",
            )
        })?;
        *out = inst.serialize(&b.snap).len();
        Ok(())
    })
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    buf: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    let f = Function::SerializeFMUstate;
    with::<M>(c, f, |inst| {
        let b = state_box::<M>(state).ok_or_else(|| {
            Fail::error("fmi2SerializeFMUstate: FMUstate is NULL or not an FMU state of this FMU.")
        })?;
        let bytes = inst.serialize(&b.snap);
        if size < bytes.len() {
            return Err(Fail::error(format!(
                "fmi2SerializeFMUstate: the buffer holds {size} bytes but the state needs {} (ask fmi2SerializedFMUstateSize).",
                bytes.len()
            )));
        }
        let out = slice_mut(buf as *mut u8, bytes.len(), f, "serializedState")?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    buf: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    let f = Function::DeSerializeFMUstate;
    with::<M>(c, f, |inst| {
        let slot = out_ptr(state, f, "FMUstate")?;
        let bytes = slice(buf as *const u8, size, f, "serializedState")?;
        let snap = inst.deserialize(bytes)?;
        match state_box::<M>(*slot) {
            Some(b) => b.snap = snap,
            None => {
                *slot = Box::into_raw(Box::new(StateBox {
                    tag: tag_of::<M>() ^ STATE_TAG_SALT,
                    snap,
                })) as fmi2FMUstate
            }
        }
        Ok(())
    })
}

pub unsafe fn not_provided<M: Model>(c: fmi2Component, f: Function, why: &str) -> fmi2Status {
    with::<M>(c, f, |_| Err(Fail::error(format!("{}: {why}.", f.name()))))
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    with::<M>(c, Function::DoStep, |inst| inst.do_step(t, h))
}

fn no_async(f: Function, kind: fmi2StatusKind) -> Fail {
    Fail::discard(format!(
        "{}: status kind {kind} is not available: this FMU never runs steps asynchronously, so nothing is pending.",
        f.name()
    ))
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    let f = Function::GetStatus;
    with::<M>(c, f, |_| {
        out_ptr(value, f, "value")?;
        Err(no_async(f, kind))
    })
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    let f = Function::GetRealStatus;
    with::<M>(c, f, |inst| {
        let out = out_ptr(value, f, "value")?;
        if kind == fmi2LastSuccessfulTime {
            *out = inst.last_successful_time;
            Ok(())
        } else {
            Err(no_async(f, kind))
        }
    })
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let f = Function::GetIntegerStatus;
    with::<M>(c, f, |_| {
        out_ptr(value, f, "value")?;
        Err(no_async(f, kind))
    })
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let f = Function::GetBooleanStatus;
    with::<M>(c, f, |_| {
        let out = out_ptr(value, f, "value")?;
        if kind == fmi2Terminated {
            // The slave never asks the master to end the simulation.
            *out = fmi2False;
            Ok(())
        } else {
            Err(no_async(f, kind))
        }
    })
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    let f = Function::GetStringStatus;
    with::<M>(c, f, |_| {
        out_ptr(value, f, "value")?;
        Err(no_async(f, kind))
    })
}

#[cfg(test)]
mod tests {
    use super::resource_path;
    use std::path::PathBuf;

    #[test]
    fn resource_uris_are_decoded() {
        assert_eq!(
            resource_path("file:///tmp/my%20fmu/resources"),
            Some(PathBuf::from("/tmp/my fmu/resources"))
        );
        assert_eq!(
            resource_path("file://localhost/a/b"),
            Some(PathBuf::from("/a/b"))
        );
        assert_eq!(resource_path("file:/a%2Fb"), Some(PathBuf::from("/a/b")));
        assert_eq!(
            resource_path("/plain/path"),
            Some(PathBuf::from("/plain/path"))
        );
        assert_eq!(resource_path("http://example.com/x"), None);
        assert_eq!(resource_path("file:///bad%zz"), None);
    }
}
