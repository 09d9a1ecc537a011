//! The stepping loop of `quadsim.master.CoSimulation.run` (scripts/quadsim/master.py) in native
//! code: `quadsim_run_steps` makes, for each macro step k, the same six FMI 2.0 calls in the
//! same order with the same arguments as the Python loop `quadsim.master.run_steps`,
//!
//! ```text
//! plant fmi2GetReal(vr_p_out) -> p_out[k]; controller fmi2SetReal(vr_c_in) <- c_in[k];
//! controller fmi2DoStep(times[k], h);     controller fmi2GetReal(vr_c_out) -> c_out[k];
//! plant fmi2SetReal(vr_p_in) <- p_in[k];  plant fmi2DoStep(times[k], h)
//! ```
//!
//! so a flight gives bit-identical results through either loop (the FMUs compute the same
//! thing; only the caller changes). What it saves is the interpreter: six ctypes calls per step
//! cost about 3 µs of Python, more than both models' own work (about 2.4 µs in Case 2).
//!
//! The FMUs stay fmpy's: loaded, instantiated, parameterised and initialised by fmpy; the
//! function pointers are those of the libraries fmpy loaded. This crate knows nothing of our
//! models and has no dependencies. Every pointer it is given is the caller's promise (see
//! [`quadsim_run_steps`]); it never allocates, never panics and never unwinds.

#![deny(unsafe_op_in_unsafe_fn)]

use core::ffi::{c_int, c_uint, c_void};

/// `fmi2GetReal(c, vr[], nvr, value[])`.
pub type GetReal = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut f64) -> c_int;
/// `fmi2SetReal(c, vr[], nvr, value[])`.
pub type SetReal = unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const f64) -> c_int;
/// `fmi2DoStep(c, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint)`.
pub type DoStep = unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int;

/// What the six calls take besides their per-step arguments (the Python `StepCalls`).
#[repr(C)]
pub struct StepCalls {
    pub p_get: GetReal,
    pub c_set: SetReal,
    pub c_step: DoStep,
    pub c_get: GetReal,
    pub p_set: SetReal,
    pub p_step: DoStep,
    pub plant: *mut c_void,
    pub controller: *mut c_void,
    pub vr_p_out: *const c_uint,
    pub n_p_out: usize,
    pub vr_c_in: *const c_uint,
    pub n_c_in: usize,
    pub vr_c_out: *const c_uint,
    pub n_c_out: usize,
    pub vr_p_in: *const c_uint,
    pub n_p_in: usize,
    /// The communication step size, s.
    pub h: f64,
    /// `noSetFMUStatePriorToCurrentPoint` (fmi2Boolean).
    pub no_set_prior: c_int,
}

/// Runs `n` macro steps; returns `n`, or the index k of the first step in which a call
/// returned more than fmi2Warning (fmi2Discard, fmi2Error, fmi2Fatal, or any other value),
/// with that step's six statuses in `statuses[0..6]` (in call order; nothing after that step is
/// called, as in the Python loop).
///
/// # Safety
/// `calls` points to a valid [`StepCalls`] whose functions and instances are live FMI 2.0
/// functions and components; `times`, `p_out`, `c_in`, `c_out` and `p_in` point to `n` elements
/// each; `p_out[k]` and `c_out[k]` to writable arrays of `n_p_out` and `n_c_out` doubles,
/// `c_in[k]` and `p_in[k]` to readable arrays of `n_c_in` and `n_p_in` doubles (they may
/// alias the outputs: Gauss-Seidel passes the same rows); `statuses` to 6 writable ints.
#[no_mangle]
pub unsafe extern "C" fn quadsim_run_steps(
    calls: *const StepCalls,
    n: usize,
    times: *const f64,
    p_out: *const *mut f64,
    c_in: *const *const f64,
    c_out: *const *mut f64,
    p_in: *const *const f64,
    statuses: *mut c_int,
) -> usize {
    if calls.is_null() || statuses.is_null() || (n > 0 && (times.is_null() || p_out.is_null())) {
        return 0;
    }
    if n > 0 && (c_in.is_null() || c_out.is_null() || p_in.is_null()) {
        return 0;
    }
    // SAFETY: the caller's promises above, element by element.
    unsafe {
        let c = &*calls;
        for k in 0..n {
            let t = *times.add(k);
            let s = [
                (c.p_get)(c.plant, c.vr_p_out, c.n_p_out, *p_out.add(k)),
                (c.c_set)(c.controller, c.vr_c_in, c.n_c_in, *c_in.add(k)),
                (c.c_step)(c.controller, t, c.h, c.no_set_prior),
                (c.c_get)(c.controller, c.vr_c_out, c.n_c_out, *c_out.add(k)),
                (c.p_set)(c.plant, c.vr_p_in, c.n_p_in, *p_in.add(k)),
                (c.p_step)(c.plant, t, c.h, c.no_set_prior),
            ];
            // fmi2OK = 0, fmi2Warning = 1: anything above stops the loop (a status outside the
            // enumeration too, which `|` keeps above 1 as the Python loop does).
            if (s[0] | s[1] | s[2] | s[3] | s[4] | s[5]) > 1 {
                for (i, v) in s.iter().enumerate() {
                    *statuses.add(i) = *v;
                }
                return k;
            }
        }
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    thread_local! {
        static LOG: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
        static FAIL_AT: RefCell<f64> = const { RefCell::new(f64::INFINITY) };
    }

    fn log(s: String) {
        LOG.with(|l| l.borrow_mut().push(s));
    }

    unsafe extern "C" fn get(c: *mut c_void, _vr: *const c_uint, n: usize, v: *mut f64) -> c_int {
        let who = c as usize;
        for i in 0..n {
            unsafe { *v.add(i) = (who * 10 + i) as f64 };
        }
        log(format!("get {who} {n}"));
        0
    }

    unsafe extern "C" fn set(c: *mut c_void, _vr: *const c_uint, n: usize, v: *const f64) -> c_int {
        let first = if n > 0 { unsafe { *v } } else { f64::NAN };
        log(format!("set {} {n} {first}", c as usize));
        1 // fmi2Warning does not stop the loop
    }

    unsafe extern "C" fn step(c: *mut c_void, t: f64, h: f64, _flag: c_int) -> c_int {
        log(format!("step {} {t} {h}", c as usize));
        if c as usize == 2 && t >= FAIL_AT.with(|f| *f.borrow()) {
            3 // fmi2Error
        } else {
            0
        }
    }

    fn calls() -> StepCalls {
        StepCalls {
            p_get: get,
            c_set: set,
            c_step: step,
            c_get: get,
            p_set: set,
            p_step: step,
            plant: 2 as *mut c_void,
            controller: 1 as *mut c_void,
            vr_p_out: core::ptr::null(),
            n_p_out: 3,
            vr_c_in: core::ptr::null(),
            n_c_in: 2,
            vr_c_out: core::ptr::null(),
            n_c_out: 2,
            vr_p_in: core::ptr::null(),
            n_p_in: 1,
            h: 0.5,
            no_set_prior: 1,
        }
    }

    fn fly(n: usize, fail_at: f64) -> (usize, [c_int; 6], Vec<String>, Vec<[f64; 3]>) {
        LOG.with(|l| l.borrow_mut().clear());
        FAIL_AT.with(|f| *f.borrow_mut() = fail_at);
        let mut rows_p = vec![[0.0f64; 3]; n];
        let mut rows_c = vec![[0.0f64; 3]; n];
        let times: Vec<f64> = (0..n).map(|k| k as f64 * 0.5).collect();
        let p_out: Vec<*mut f64> = rows_p.iter_mut().map(|r| r.as_mut_ptr()).collect();
        let c_out: Vec<*mut f64> = rows_c.iter_mut().map(|r| r.as_mut_ptr()).collect();
        let c_in: Vec<*const f64> = p_out.iter().map(|p| *p as *const f64).collect();
        let p_in: Vec<*const f64> = c_out.iter().map(|p| *p as *const f64).collect();
        let mut st = [-1; 6];
        let c = calls();
        let k = unsafe {
            quadsim_run_steps(
                &c,
                n,
                times.as_ptr(),
                p_out.as_ptr(),
                c_in.as_ptr(),
                c_out.as_ptr(),
                p_in.as_ptr(),
                st.as_mut_ptr(),
            )
        };
        (k, st, LOG.with(|l| l.borrow().clone()), rows_p)
    }

    #[test]
    fn six_calls_per_step_in_order_with_gauss_seidel_rows() {
        let (k, st, log, rows_p) = fly(2, f64::INFINITY);
        assert_eq!(k, 2);
        assert_eq!(st, [-1; 6], "statuses untouched when every step succeeds");
        let expect = [
            "get 2 3",
            "set 1 2 20",
            "step 1 0 0.5",
            "get 1 2",
            "set 2 1 10",
            "step 2 0 0.5",
            "get 2 3",
            "set 1 2 20",
            "step 1 0.5 0.5",
            "get 1 2",
            "set 2 1 10",
            "step 2 0.5 0.5",
        ];
        assert_eq!(log, expect);
        assert_eq!(rows_p[1], [20.0, 21.0, 22.0]);
    }

    #[test]
    fn stops_at_the_first_failed_step_with_its_statuses() {
        let (k, st, log, _) = fly(5, 1.0);
        assert_eq!(k, 2);
        assert_eq!(st, [0, 1, 0, 0, 1, 3]);
        assert_eq!(log.len(), 3 * 6, "nothing is called after the failed step");
    }

    #[test]
    fn null_pointers_run_nothing() {
        let mut st = [0; 6];
        let k = unsafe {
            quadsim_run_steps(
                core::ptr::null(),
                3,
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                st.as_mut_ptr(),
            )
        };
        assert_eq!(k, 0);
        let c = calls();
        let k = unsafe {
            quadsim_run_steps(
                &c,
                0,
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                core::ptr::null(),
                st.as_mut_ptr(),
            )
        };
        assert_eq!(k, 0);
    }
}
