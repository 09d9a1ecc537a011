//! The FMI 3.0 layer on a small test model (an integrator with a panic trigger), through the
//! exported C functions typed by the standard's headers (`fmi-sys`'s bindgen output of
//! `fmi3Functions.h`): the ABI, the state-machine matrix, every check of get/set, stepping and
//! FMU states.

use fmi2::persist::{Persist, StateError, StateReader, StateWriter};
use fmi2::variables::{Kind, Values, Variable};
use fmi2::Block;
use fmi2::{Context, DefaultExperiment, Model, ModelInfo};
use fmi_sys::fmi3 as sys;
use std::ffi::{c_void, CStr, CString};
use std::os::raw::c_char;
use std::ptr;
use std::sync::Mutex;

mod counter {
    use super::*;

    fmi2::enumeration! {
        /// Test enumeration.
        Mode, "mode", "Mode", "Test enumeration." {
            Slow = 1, "slow", "Half speed.";
            Fast = 2, "fast", "Full speed.";
        }
    }

    fmi2::block! {
        /// Parameters.
        pub struct Setup {
            pub k: f64 = 0 => Variable::real(Kind::FixedParameter, 2.0, "1/s", "Integrator gain.").min(0.0).max(10.0),
            pub gain: f64 = 1 => Variable::real(Kind::TunableParameter, 1.0, fmi2::variables::DIMENSIONLESS, "Tunable extra gain."),
            pub mode: Mode = 0 => Variable::enumeration_of::<Mode>(Kind::FixedParameter, 2, "Speed."),
            pub frozen: bool = 0 => Variable::boolean(Kind::FixedParameter, false, "Hold y."),
            pub limit: i32 = 2 => Variable::integer(Kind::FixedParameter, 5, "A count.").min(0.0).max(9.0),
        }
    }

    fmi2::block! {
        /// Inputs.
        pub struct Inputs {
            pub u: f64 = 2 => Variable::real(Kind::Input, 0.0, fmi2::variables::DIMENSIONLESS, "Input; 13 makes the model panic, 66 makes it fail."),
        }
    }

    fmi2::block! {
        /// Outputs.
        pub struct Outputs {
            pub y: f64 = 3 => Variable::real(Kind::Output, 0.0, fmi2::variables::DIMENSIONLESS, "Integral of k*gain*u."),
            pub steps: i32 = 1 => Variable::integer(Kind::Output, 0, "Steps taken."),
        }
    }

    pub fn info() -> &'static ModelInfo {
        static INFO: std::sync::OnceLock<ModelInfo> = std::sync::OnceLock::new();
        INFO.get_or_init(|| {
            static TABLE: fmi2::model::TableCell = fmi2::model::TableCell::new();
            let (variables, enum_types) = TABLE.init(|| {
                let mut vars = Setup::variables();
                Inputs::declare(&mut vars);
                Outputs::declare(&mut vars);
                vars
            });
            ModelInfo {
                model_name: "Counter",
                model_identifier: "Counter",
                description: "A test integrator.",
                version: "1",
                variables,
                enum_types,
                default_experiment: DefaultExperiment {
                    start_time: 0.0,
                    stop_time: 1.0,
                    step_size: 0.01,
                },
                documentation: "",
            }
        })
    }

    #[derive(Clone, Debug, Default)]
    pub struct Counter {
        y: f64,
        steps: u64,
    }

    impl Persist for Counter {
        fn save(&self, w: &mut StateWriter) {
            w.f64(self.y);
            w.u64(self.steps);
        }
        fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
            self.y = r.f64()?;
            self.steps = r.u64()?;
            Ok(())
        }
    }

    impl Model for Counter {
        fn info() -> &'static ModelInfo {
            info()
        }
        fn new() -> Self {
            Counter::default()
        }
        fn initialize(&mut self, v: &mut Values, _t: f64, ctx: &Context<'_>) -> Result<(), String> {
            ctx.notice("Counter initialized.");
            self.y = 0.0;
            Outputs { y: 0.0, steps: 0 }.write(v);
            Ok(())
        }
        fn do_step(
            &mut self,
            v: &mut Values,
            t: f64,
            h: f64,
            _: &Context<'_>,
        ) -> Result<(), String> {
            let u = Inputs::read(v)?.u;
            let p = Setup::read(v)?;
            if u == 13.0 {
                panic!("the test model was asked to panic");
            }
            if u == 66.0 {
                return Err(format!("At t = {t} s the test model diverged (u = {u})."));
            }
            let speed = if p.mode == Mode::Fast { 1.0 } else { 0.5 };
            if !p.frozen {
                self.y += speed * p.k * p.gain * u * h;
            }
            self.steps += 1;
            Outputs {
                y: self.y,
                steps: self.steps as i32,
            }
            .write(v);
            Ok(())
        }
    }
}

use counter::Counter;

fmi3::fmi3_export!(@module counter_fmi, Counter, fmi_sys::fmi3, []);
use counter_fmi as m;

const OK: u32 = sys::fmi3Status_fmi3OK;
const ERROR: u32 = sys::fmi3Status_fmi3Error;
const FATAL: u32 = sys::fmi3Status_fmi3Fatal;

/// The FMI 3.0 value reference of the counter's variable `name`.
fn vr(name: &str) -> u32 {
    fmi3::vr3(counter::info().variable(name).unwrap())
}

fn token() -> CString {
    CString::new(fmi2::guid(counter::info())).unwrap()
}

/// The messages of one instance, collected by the log callback.
struct Log(Mutex<Vec<(u32, String, String)>>);

unsafe extern "C" fn log_message(
    env: sys::fmi3InstanceEnvironment,
    status: sys::fmi3Status,
    category: sys::fmi3String,
    message: sys::fmi3String,
) {
    let log = &*(env as *const Log);
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.0
        .lock()
        .unwrap()
        .push((status, s(category), s(message)));
}

/// An instance driven through the exported functions.
struct Fmu {
    c: sys::fmi3Instance,
    log: Box<Log>,
}

impl Fmu {
    fn new() -> Fmu {
        Self::try_new(&token(), false, 0).expect("instantiated")
    }
    fn try_new(token: &CStr, event_mode: bool, n_required: usize) -> Result<Fmu, String> {
        let log = Box::new(Log(Mutex::new(Vec::new())));
        let required = [0u32; 2];
        let c = unsafe {
            m::fmi3InstantiateCoSimulation(
                c"counter".as_ptr(),
                token.as_ptr(),
                c"/tmp/resources/".as_ptr(),
                false,
                false,
                event_mode,
                false,
                required.as_ptr(),
                n_required,
                &*log as *const Log as *mut c_void,
                Some(log_message),
                None,
            )
        };
        if c.is_null() {
            Err(log
                .0
                .lock()
                .unwrap()
                .last()
                .map(|m| m.2.clone())
                .unwrap_or_default())
        } else {
            Ok(Fmu { c, log })
        }
    }
    fn last_message(&self) -> String {
        self.log
            .0
            .lock()
            .unwrap()
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }
    fn enter_init(&self, stop: Option<f64>) -> u32 {
        unsafe {
            m::fmi3EnterInitializationMode(
                self.c,
                false,
                0.0,
                0.0,
                stop.is_some(),
                stop.unwrap_or(0.0),
            ) as u32
        }
    }
    fn exit_init(&self) -> u32 {
        unsafe { m::fmi3ExitInitializationMode(self.c) as u32 }
    }
    fn initialize(&self) {
        assert_eq!(self.enter_init(None), OK, "{}", self.last_message());
        assert_eq!(self.exit_init(), OK, "{}", self.last_message());
    }
    fn set_f64(&self, vrs: &[u32], v: &[f64]) -> u32 {
        unsafe { m::fmi3SetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) as u32 }
    }
    fn get_f64(&self, vrs: &[u32]) -> (u32, Vec<f64>) {
        let mut out = vec![0.0; vrs.len()];
        let s = unsafe {
            m::fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s as u32, out)
    }
    fn do_step(&self, t: f64, h: f64) -> (u32, f64) {
        let (mut ev, mut term, mut early, mut last) = (true, true, true, -1.0);
        let s = unsafe {
            m::fmi3DoStep(
                self.c, t, h, true, &mut ev, &mut term, &mut early, &mut last,
            )
        };
        if s == OK {
            assert!(!ev && !term && !early);
        }
        (s as u32, last)
    }
    fn get_state(&self) -> (u32, sys::fmi3FMUState) {
        let mut st: sys::fmi3FMUState = ptr::null_mut();
        let s = unsafe { m::fmi3GetFMUState(self.c, &mut st) };
        (s as u32, st)
    }
    fn serialize(&self, st: sys::fmi3FMUState) -> (u32, Vec<u8>) {
        let mut n = 0usize;
        let s = unsafe { m::fmi3SerializedFMUStateSize(self.c, st, &mut n) };
        if s != OK {
            return (s as u32, Vec::new());
        }
        let mut buf = vec![0u8; n];
        let s = unsafe { m::fmi3SerializeFMUState(self.c, st, buf.as_mut_ptr(), n) };
        (s as u32, buf)
    }
    fn deserialize(&self, bytes: &[u8]) -> (u32, sys::fmi3FMUState) {
        let mut st: sys::fmi3FMUState = ptr::null_mut();
        let s = unsafe { m::fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut st) };
        (s as u32, st)
    }
    fn set_state(&self, st: sys::fmi3FMUState) -> u32 {
        unsafe { m::fmi3SetFMUState(self.c, st) as u32 }
    }
    fn free_state(&self, mut st: sys::fmi3FMUState) {
        assert_eq!(unsafe { m::fmi3FreeFMUState(self.c, &mut st) } as u32, OK);
        assert!(st.is_null());
    }
    /// `steps` steps of 0.01 from `t0` with u = sin(0.37 k); the output y after each, as bits.
    fn run(&self, t0: f64, steps: usize) -> Vec<u64> {
        (0..steps)
            .map(|k| {
                let t = t0 + k as f64 * 0.01;
                assert_eq!(self.set_f64(&[vr("u")], &[libm::sin(k as f64 * 0.37)]), OK);
                let (s, _) = self.do_step(t, 0.01);
                assert_eq!(s, OK, "{}", self.last_message());
                self.get_f64(&[vr("y")]).1[0].to_bits()
            })
            .collect()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { m::fmi3FreeInstance(self.c) }
    }
}

/// A fresh, initialized instance in Step Mode.
fn in_step_mode() -> Fmu {
    let f = Fmu::new();
    f.initialize();
    f
}

#[path = "matrix/mod.rs"]
#[macro_use]
mod matrix;

fmi3_state_matrix!(
    counter_matrix,
    crate::counter_fmi,
    fmi2::guid(crate::counter::info())
);

#[test]
fn every_function_in_every_state() {
    assert_eq!(counter_matrix::run(), 37 * 5);
    // After fatal only fmi3FreeInstance: provoke a panic, then every other call is refused.
    let f = counter_matrix::in_state("Step Mode");
    let u = vr("u");
    assert_eq!(
        unsafe { m::fmi3SetFloat64(f.c, &u, 1, &13.0, 1) } as u32,
        OK
    );
    assert_eq!(f.do_step(0.0, 0.01).0, FATAL);
    assert!(
        f.last_message()
            .contains("the test model was asked to panic"),
        "{}",
        f.last_message()
    );
    for (func, _, _) in counter_matrix::expected_table() {
        assert_eq!(counter_matrix::call(&f, func), ERROR, "{func} after fatal");
        assert!(
            f.last_message().contains("state Fatal"),
            "{}",
            f.last_message()
        );
    }
}

#[test]
fn instantiate_refuses_bad_arguments() {
    let e = Fmu::try_new(c"{00000000-0000-0000-0000-000000000000}", false, 0)
        .err()
        .unwrap();
    assert!(
        e.contains("instantiationToken = {00000000-0000-0000-0000-000000000000}")
            && e.contains(&fmi2::guid(counter::info())),
        "{e}"
    );
    let e = Fmu::try_new(&token(), true, 0).err().unwrap();
    assert!(e.contains("eventModeUsed = true"), "{e}");
    let e = Fmu::try_new(&token(), false, 2).err().unwrap();
    assert!(e.contains("2 required intermediate variables"), "{e}");
    // Model Exchange and Scheduled Execution: refused with a message, NULL.
    let log = Log(Mutex::new(Vec::new()));
    let env = &log as *const Log as *mut c_void;
    let c = unsafe {
        m::fmi3InstantiateModelExchange(
            c"x".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            false,
            false,
            env,
            Some(log_message),
        )
    };
    assert!(c.is_null());
    assert!(log.0.lock().unwrap()[0]
        .2
        .contains("no Model Exchange interface"));
    // An empty name, and no logger at all: NULL, no crash.
    let c = unsafe {
        m::fmi3InstantiateCoSimulation(
            c" ".as_ptr(),
            token().as_ptr(),
            ptr::null(),
            false,
            false,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(c.is_null());
    // Calls with a NULL or foreign instance are refused.
    assert_eq!(unsafe { m::fmi3Terminate(ptr::null_mut()) } as u32, ERROR);
    let mut junk = [0u64; 64];
    assert_eq!(
        unsafe { m::fmi3Terminate(junk.as_mut_ptr().cast()) } as u32,
        ERROR
    );
    unsafe { m::fmi3FreeInstance(ptr::null_mut()) };
    assert_eq!(
        unsafe { CStr::from_ptr(m::fmi3GetVersion()) }
            .to_str()
            .unwrap(),
        "3.0"
    );
}

#[test]
fn get_set_refuse_bad_values_and_change_nothing() {
    let f = Fmu::new();
    assert_eq!(f.enter_init(Some(1.0)), OK);
    let k = vr("k");
    // Non-finite and out-of-range: refused with the values in the sentence, nothing changed.
    for (v, want) in [
        (f64::NAN, "k = NaN"),
        (f64::INFINITY, "k = inf"),
        (
            11.0,
            "k = 11 1/s was rejected: it is outside the declared range [0, 10]",
        ),
    ] {
        let f = Fmu::new();
        assert_eq!(f.enter_init(None), OK);
        assert_eq!(f.set_f64(&[vr("gain"), k], &[3.0, v]), ERROR);
        assert!(f.last_message().contains(want), "{}", f.last_message());
    }
    assert_eq!(f.set_f64(&[k], &[3.0]), OK);
    assert_eq!(f.get_f64(&[k]), (OK, vec![3.0]));
    // nValues must match, NULL arrays are refused.
    let s = unsafe { m::fmi3SetFloat64(f.c, [k].as_ptr(), 1, [1.0].as_ptr(), 2) } as u32;
    assert_eq!(s, ERROR);
    assert!(
        f.last_message().contains("nValues = 2"),
        "{}",
        f.last_message()
    );
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    let s = unsafe { m::fmi3SetFloat64(f.c, [k].as_ptr(), 1, ptr::null(), 1) } as u32;
    assert_eq!(s, ERROR);
    assert!(
        f.last_message()
            .contains("the argument values is NULL although 1 values were announced"),
        "{}",
        f.last_message()
    );
    // Wrong type, unknown value reference, time.
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    let mut i = [0i32];
    let s = unsafe { m::fmi3GetInt32(f.c, [k].as_ptr(), 1, i.as_mut_ptr(), 1) } as u32;
    assert_eq!(s, ERROR);
    assert!(
        f.last_message().contains("is the Float64 variable k"),
        "{}",
        f.last_message()
    );
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    assert_eq!(f.get_f64(&[99_999]).0, ERROR);
    assert!(
        f.last_message()
            .contains("value reference 99999 is unknown"),
        "{}",
        f.last_message()
    );
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    assert_eq!(f.get_f64(&[fmi3::TIME_VR]), (OK, vec![0.0]));
    assert_eq!(f.set_f64(&[fmi3::TIME_VR], &[1.0]), ERROR);
    assert!(
        f.last_message().contains("independent variable"),
        "{}",
        f.last_message()
    );
    // Enumerations through Int64, Integers through Int32 with their range, Booleans as bytes.
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    let mode = vr("mode");
    let mut e = [0i64];
    assert_eq!(
        unsafe { m::fmi3GetInt64(f.c, [mode].as_ptr(), 1, e.as_mut_ptr(), 1) } as u32,
        OK
    );
    assert_eq!(e, [2]);
    assert_eq!(
        unsafe { m::fmi3SetInt64(f.c, [mode].as_ptr(), 1, [1i64].as_ptr(), 1) } as u32,
        OK
    );
    assert_eq!(
        unsafe { m::fmi3SetInt64(f.c, [mode].as_ptr(), 1, [1i64 << 40].as_ptr(), 1) } as u32,
        ERROR
    );
    assert!(f.last_message().contains("mode = 1099511627776 was rejected: it is not an item of the enumeration Mode (1 (slow), 2 (fast))"), "{}", f.last_message());
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    let limit = vr("limit");
    assert_eq!(
        unsafe { m::fmi3SetInt32(f.c, [limit].as_ptr(), 1, [10].as_ptr(), 1) } as u32,
        ERROR
    );
    assert!(
        f.last_message()
            .contains("limit = 10 was rejected: it is outside the declared range [0, 9]"),
        "{}",
        f.last_message()
    );
    let f = Fmu::new();
    assert_eq!(f.enter_init(None), OK);
    let frozen = vr("frozen");
    let byte = [7u8];
    assert_eq!(
        unsafe { m::fmi3SetBoolean(f.c, [frozen].as_ptr(), 1, byte.as_ptr().cast(), 1) } as u32,
        OK
    );
    let mut b = [false];
    assert_eq!(
        unsafe { m::fmi3GetBoolean(f.c, [frozen].as_ptr(), 1, b.as_mut_ptr(), 1) } as u32,
        OK
    );
    assert_eq!(b, [true]);
    // In Step Mode: a fixed parameter and an output cannot be set; the tunable one can.
    let f = in_step_mode();
    assert_eq!(f.set_f64(&[vr("gain")], &[2.0]), OK);
    assert_eq!(f.set_f64(&[k], &[2.0]), ERROR);
    assert!(
        f.last_message()
            .contains("a fixed parameter may not be set in state Step Mode"),
        "{}",
        f.last_message()
    );
    let f = in_step_mode();
    assert_eq!(f.set_f64(&[vr("y")], &[2.0]), ERROR);
    assert!(
        f.last_message().contains("outputs are computed by the FMU"),
        "{}",
        f.last_message()
    );
}

#[test]
fn do_step_checks_time_and_model_errors_become_error() {
    let f = Fmu::new();
    assert_eq!(f.enter_init(Some(0.05)), OK);
    assert_eq!(f.exit_init(), OK);
    assert_eq!(f.do_step(0.0, 0.01), (OK, 0.01));
    // Importers' rounding is accepted; a wrong time, a bad step and the stop time are not.
    assert_eq!(f.do_step(0.01 + 1e-12, 0.01).0, OK);
    for (t, h, want) in [
        (0.5, 0.01, "currentCommunicationPoint = 0.5"),
        (0.02, -1.0, "communicationStepSize = -1"),
        (0.02, f64::NAN, "communicationStepSize = NaN"),
        (0.02, 1.0, "past the stop time 0.05"),
    ] {
        let g = Fmu::new();
        assert_eq!(g.enter_init(Some(0.05)), OK);
        assert_eq!(g.exit_init(), OK);
        assert_eq!(g.do_step(0.0, 0.01).0, OK);
        assert_eq!(g.do_step(0.01, 0.01).0, OK);
        assert_eq!(g.do_step(t, h).0, ERROR);
        assert!(g.last_message().contains(want), "{}", g.last_message());
    }
    // NULL out-arguments of fmi3DoStep.
    let mut b = false;
    let s = unsafe {
        m::fmi3DoStep(
            f.c,
            0.02,
            0.01,
            true,
            &mut b,
            &mut b,
            ptr::null_mut(),
            &mut 0.0,
        )
    } as u32;
    assert_eq!(s, ERROR);
    assert!(
        f.last_message()
            .contains("the argument earlyReturn is NULL"),
        "{}",
        f.last_message()
    );
    let g = in_step_mode();
    assert_eq!(g.set_f64(&[vr("u")], &[66.0]), OK);
    assert_eq!(g.do_step(0.0, 0.01).0, ERROR);
    assert!(
        g.last_message()
            .contains("fmi3DoStep: At t = 0 s the test model diverged (u = 66)."),
        "{}",
        g.last_message()
    );
}

#[test]
fn state_round_trips_are_bit_exact_and_damage_is_refused() {
    let f = in_step_mode();
    f.run(0.0, 20);
    let (s, st) = f.get_state();
    assert_eq!(s, OK);
    let (s, bytes) = f.serialize(st);
    assert_eq!(s, OK, "{}", f.last_message());
    let reference = f.run(0.2, 20);
    assert_eq!(f.set_state(st), OK);
    assert_eq!(f.run(0.2, 20), reference);
    f.free_state(st);
    // Into a brand-new instance.
    let g = Fmu::new();
    let (s, st2) = g.deserialize(&bytes);
    assert_eq!(s, OK, "{}", g.last_message());
    assert_eq!(g.set_state(st2), OK);
    assert_eq!(g.run(0.2, 20), reference);
    g.free_state(st2);
    // Every truncation and flipped bits are refused with the function's name.
    for n in 0..bytes.len() {
        let p = Fmu::new();
        assert_eq!(p.deserialize(&bytes[..n]).0, ERROR, "truncated to {n}");
        assert!(p.last_message().contains("fmi3DeserializeFMUState"));
    }
    for i in (0..bytes.len()).step_by(7) {
        let p = Fmu::new();
        let mut bad = bytes.clone();
        bad[i] ^= 0x10;
        assert_eq!(p.deserialize(&bad).0, ERROR, "byte {i} flipped");
    }
    // A buffer that is too small.
    let (_, st3) = f.get_state();
    let mut small = [0u8; 8];
    assert_eq!(
        unsafe { m::fmi3SerializeFMUState(f.c, st3, small.as_mut_ptr(), 8) } as u32,
        ERROR
    );
    assert!(
        f.last_message().contains("the buffer holds 8 bytes"),
        "{}",
        f.last_message()
    );
}

#[test]
fn fmi2_serialized_states_of_the_same_model_are_read() {
    // The snapshot format is shared: a state serialized by the FMI 2.0 layer of the same model
    // restores the FMI 3.0 instance (and one taken in stepFailed is refused: no counterpart).
    use fmi2::snapshot::{serialize, Snapshot};
    let mut values = Values::from_start(counter::info().variables);
    values.real[3] = 4.5;
    let snap = Snapshot::<Counter> {
        state: fmi2::states::State::StepComplete,
        time: 0.5,
        start_time: 0.0,
        stop_time: None,
        last_successful_time: 0.5,
        outputs_stale: false,
        values: values.clone(),
        model: Counter::default(),
    };
    let f = Fmu::new();
    let (s, st) = f.deserialize(&serialize(&snap));
    assert_eq!(s, OK, "{}", f.last_message());
    assert_eq!(f.set_state(st), OK);
    assert_eq!(f.get_f64(&[vr("y"), fmi3::TIME_VR]), (OK, vec![4.5, 0.5]));
    assert_eq!(f.do_step(0.5, 0.01).0, OK);
    f.free_state(st);
    let failed = Snapshot {
        state: fmi2::states::State::StepFailed,
        ..snap
    };
    let g = Fmu::new();
    assert_eq!(g.deserialize(&serialize(&failed)).0, ERROR);
    assert!(
        g.last_message()
            .contains("stepFailed, which FMI 3.0 has no counterpart of"),
        "{}",
        g.last_message()
    );
}

#[test]
fn debug_logging_categories_and_reset() {
    let f = in_step_mode();
    let cats = [c"logEvents".as_ptr(), c"logNonsense".as_ptr()];
    assert_eq!(
        unsafe { m::fmi3SetDebugLogging(f.c, true, 2, cats.as_ptr()) } as u32,
        ERROR
    );
    assert!(
        f.last_message()
            .contains("fmi3SetDebugLogging: the log category \"logNonsense\" is not declared"),
        "{}",
        f.last_message()
    );
    let f = in_step_mode();
    assert_eq!(
        unsafe { m::fmi3SetDebugLogging(f.c, true, 1, cats.as_ptr()) } as u32,
        OK
    );
    f.run(0.0, 3);
    assert_eq!(unsafe { m::fmi3Reset(f.c) } as u32, OK);
    f.initialize();
    assert!(f
        .log
        .0
        .lock()
        .unwrap()
        .iter()
        .any(|m| m.1 == "logEvents" && m.2 == "Counter initialized."));
    assert_eq!(f.get_f64(&[vr("y"), vr("k")]), (OK, vec![0.0, 2.0]));
}

#[test]
fn our_c_types_are_the_standard_headers_types() {
    use fmi3::ffi as ours;
    // Identity functions compile only if the aliases name the same types.
    let _: fn(ours::fmi3Float64) -> sys::fmi3Float64 = |x| x;
    let _: fn(ours::fmi3Int32) -> sys::fmi3Int32 = |x| x;
    let _: fn(ours::fmi3Int64) -> sys::fmi3Int64 = |x| x;
    let _: fn(ours::fmi3Boolean) -> sys::fmi3Boolean = |x| x;
    let _: fn(ours::fmi3Byte) -> sys::fmi3Byte = |x| x;
    let _: fn(ours::fmi3Binary) -> sys::fmi3Binary = |x| x;
    let _: fn(ours::fmi3Status) -> sys::fmi3Status = |x| x;
    let _: fn(ours::fmi3ValueReference) -> sys::fmi3ValueReference = |x| x;
    let _: fn(ours::fmi3String) -> sys::fmi3String = |x| x;
    let _: fn(ours::fmi3Instance) -> sys::fmi3Instance = |x| x;
    let _: fn(ours::fmi3FMUState) -> sys::fmi3FMUState = |x| x;
    let _: fn(ours::fmi3LogMessageCallback) -> sys::fmi3LogMessageCallback = |x| x;
    let _: fn(ours::fmi3IntermediateUpdateCallback) -> sys::fmi3IntermediateUpdateCallback = |x| x;
    let _: fn(ours::fmi3DependencyKind) -> sys::fmi3DependencyKind = |x| x;
    let _: fn(ours::fmi3IntervalQualifier) -> sys::fmi3IntervalQualifier = |x| x;
    assert_eq!(ours::fmi3OK, sys::fmi3Status_fmi3OK);
    assert_eq!(ours::fmi3Warning, sys::fmi3Status_fmi3Warning);
    assert_eq!(ours::fmi3Discard, sys::fmi3Status_fmi3Discard);
    assert_eq!(ours::fmi3Error, sys::fmi3Status_fmi3Error);
    assert_eq!(ours::fmi3Fatal, sys::fmi3Status_fmi3Fatal);
    // Every exported function has the header's type (a compile-time check).
    let _: sys::fmi3InstantiateCoSimulationTYPE = Some(m::fmi3InstantiateCoSimulation);
    let _: sys::fmi3DoStepTYPE = Some(m::fmi3DoStep);
    let _: sys::fmi3GetBinaryTYPE = Some(m::fmi3GetBinary);
}
