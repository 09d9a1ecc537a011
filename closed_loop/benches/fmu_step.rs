//! Native step cost of both FMUs, called in-process through their exported FMI 2.0 C functions
//! (typed by the standard's headers, the `fmi-sys` bindgen output), exactly as a master calls
//! them: one `fmi2DoStep` per 1 ms communication step, the connected inputs set before it and
//! the connected outputs read after it.
//!
//! Method. For each configuration a closed loop of the two FMUs is flown first (the controller
//! on the paper's Case 2 helix, in the paper's configuration as Case 2 is flown — every
//! parameter at its preset — and once more, `controller/eso_rbf@defaults`, at the FMU's start
//! values) and the inputs of the unit under test are recorded. A fresh
//! instance then replays them, which reproduces the recorded flight bit for bit (checked), so
//! every timed call sees realistic inputs and state. Each call is timed on its own with
//! `Instant` (the TSC through the vDSO here); the timer's own cost, the median of back-to-back
//! `Instant::now()` pairs, is subtracted. The calls are made through function pointers hidden
//! behind `black_box`, so nothing is inlined across the C boundary. Every configuration is
//! replayed several times, interleaved with the others (the machine is shared and noisy); the
//! figures are the median and the 10th / 90th percentiles of all timed calls, plus the plain
//! mean of an untimed batch replay as a cross-check.
//!
//! Usage: `cargo bench --bench fmu_step -- [--json PATH] [--only SUBSTRING] [--quick]`
//! (`--only` runs only the configurations whose full name contains SUBSTRING: names are
//! `controller/<algorithm>`, `plant/<disturbance>` and `adfoc/<memory length>`, so `plant`
//! selects a whole section and `controller/eso_rbf` one line; `--quick` shortens every flight
//! five-fold, for profiling runs, e.g. under `valgrind --tool=callgrind`).

use fmi_sys::fmi2 as sys;
use quadrotor_controller::fmu::ControllerModel;
use quadrotor_plant::fmu::PlantModel;

/// The value reference of the controller's variable `name`.
fn cvr(name: &str) -> u32 {
    quadrotor_controller::fmu::info().vr(name)
}

/// The value reference of the plant's variable `name`.
fn pvr(name: &str) -> u32 {
    quadrotor_plant::fmu::info().vr(name)
}
use std::ffi::CString;
use std::fmt::Write as _;
use std::hint::black_box;
use std::time::Instant;

fmi2::fmi2_export!(@module controller_fmi, ControllerModel, fmi_sys::fmi2, []);
fmi2::fmi2_export!(@module plant_fmi, PlantModel, fmi_sys::fmi2, []);

const OK: sys::fmi2Status = sys::fmi2Status_fmi2OK;
/// The communication step and the controller's sample period, s.
const H: f64 = 1e-3;

#[path = "../tests/common/c_api.rs"]
#[macro_use]
mod c_api;
use c_api::{Api, Comp, MEAS, U};

/// One instantiated slave.
struct Inst {
    api: Api,
    c: Comp,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

impl Inst {
    fn new(api: Api, guid: &str, name: &str) -> Inst {
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: Some(sys::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        // SAFETY: valid C strings and callbacks that outlive the instance (kept in `self`).
        let c = unsafe {
            (api.instantiate)(
                name.as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///tmp".as_ptr(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate returned NULL");
        Inst {
            api,
            c,
            _callbacks: callbacks,
        }
    }
    fn set_integer(&self, vr: u32, v: i32) {
        // SAFETY: one value reference and one value.
        assert_eq!(unsafe { (self.api.set_integer)(self.c, &vr, 1, &v) }, OK);
    }
    fn set_boolean(&self, vr: u32, v: bool) {
        let b = i32::from(v);
        // SAFETY: one value reference and one value.
        assert_eq!(unsafe { (self.api.set_boolean)(self.c, &vr, 1, &b) }, OK);
    }
    fn set_real1(&self, vr: u32, v: f64) {
        // SAFETY: one value reference and one value.
        assert_eq!(unsafe { (self.api.set_real)(self.c, &vr, 1, &v) }, OK);
    }
    /// setupExperiment(0, no stop time), enter and exit initialization mode.
    fn initialize(&self) {
        // SAFETY: a live instance.
        unsafe {
            assert_eq!((self.api.setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((self.api.enter_init)(self.c), OK);
            assert_eq!((self.api.exit_init)(self.c), OK);
        }
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        // SAFETY: instantiated by us, freed once.
        unsafe { (self.api.free_instance)(self.c) }
    }
}

type Meas = [f64; 9];
type Ctl = [f64; 4];

// ---- configurations ----------------------------------------------------------------------

#[derive(Clone)]
struct CtrlCfg {
    name: String,
    algorithm: i32,
    /// Every parameter at its preset (the parameter set `paper`, as Case 2 is flown: the
    /// paper's attitude loop and gains), or the FMU's start values (the cascaded loop and mixer,
    /// the tuned gains).
    paper: bool,
    adfoc_memory: Option<i32>,
    /// `adfoc_fractional_method` (1 exact, 2 sum of exponentials), or the default.
    adfoc_method: Option<i32>,
}

#[derive(Clone)]
struct PlantCfg {
    name: &'static str,
    payload: i32,
    wind: i32,
    rotor: i32,
    pushes: i32,
    noise: bool,
    onset: f64,
    /// The plant's `solver_step` (s), or its default (1e-4 s).
    solver_step: Option<f64>,
}

/// The paper's Case 2 plant: payload signals and white-noise wind from 25 s.
const CASE2_PLANT: PlantCfg = PlantCfg {
    name: "case2",
    payload: 3,
    wind: 2,
    rotor: 1,
    pushes: 0,
    noise: false,
    onset: 25.0,
    solver_step: None,
};

fn controller(api: Api, cfg: &CtrlCfg) -> Inst {
    let c = Inst::new(
        api,
        &fmi2::guid(quadrotor_controller::fmu::info()),
        "controller",
    );
    if cfg.paper {
        for v in quadrotor_controller::fmu::info().variables {
            match (v.preset, v.ty) {
                (Some(p), fmi2::variables::Type::Real { .. }) => c.set_real1(v.vr, p),
                (
                    Some(p),
                    fmi2::variables::Type::Integer { .. }
                    | fmi2::variables::Type::Enumeration { .. },
                ) => c.set_integer(v.vr, p as i32),
                (Some(p), fmi2::variables::Type::Boolean { .. }) => c.set_boolean(v.vr, p != 0.0),
                (None, _) => {}
            }
        }
    }
    c.set_integer(cvr("algorithm"), cfg.algorithm);
    c.set_integer(cvr("trajectory"), 3); // case2
    if let Some(n) = cfg.adfoc_memory {
        c.set_integer(cvr("adfoc_memory_length"), n);
    }
    if let Some(m) = cfg.adfoc_method {
        c.set_integer(cvr("adfoc_fractional_method"), m);
    }
    c.initialize();
    c
}

fn plant(api: Api, cfg: &PlantCfg) -> Inst {
    let p = Inst::new(api, &fmi2::guid(quadrotor_plant::fmu::info()), "plant");
    p.set_integer(pvr("payload_model"), cfg.payload);
    p.set_integer(pvr("wind_model"), cfg.wind);
    p.set_integer(pvr("rotor_model"), cfg.rotor);
    p.set_integer(pvr("push_count"), cfg.pushes);
    p.set_boolean(pvr("measurement_noise"), cfg.noise);
    p.set_real1(pvr("disturbance_onset"), cfg.onset);
    if let Some(h) = cfg.solver_step {
        p.set_real1(pvr("solver_step"), h);
    }
    p.initialize();
    p
}

struct Apis {
    ctrl: Api,
    plant: Api,
}

/// Flies the closed loop for `n` steps (master order: plant outputs → controller inputs →
/// controller step → controller outputs → plant inputs → plant step) and records the
/// controller's inputs and outputs of every step.
fn fly(apis: &Apis, ccfg: &CtrlCfg, pcfg: &PlantCfg, n: usize) -> (Vec<Meas>, Vec<Ctl>) {
    let c = controller(apis.ctrl, ccfg);
    let p = plant(apis.plant, pcfg);
    let vm_p = MEAS.map(pvr);
    let vm_c = MEAS.map(cvr);
    let vu_c = U.map(cvr);
    let vu_p = U.map(pvr);
    let (mut meas, mut ctl) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let (mut y, mut u) = ([0.0; 9], [0.0; 4]);
    for k in 0..n {
        let t = k as f64 * H;
        // SAFETY: live instances, arrays of the announced lengths.
        unsafe {
            assert_eq!((p.api.get_real)(p.c, vm_p.as_ptr(), 9, y.as_mut_ptr()), OK);
            assert_eq!((c.api.set_real)(c.c, vm_c.as_ptr(), 9, y.as_ptr()), OK);
            assert_eq!((c.api.do_step)(c.c, t, H, 1), OK);
            assert_eq!((c.api.get_real)(c.c, vu_c.as_ptr(), 4, u.as_mut_ptr()), OK);
            assert_eq!((p.api.set_real)(p.c, vu_p.as_ptr(), 4, u.as_ptr()), OK);
            let s = (p.api.do_step)(p.c, t, H, 1);
            assert_eq!(s, OK, "plant {} failed at t = {t}", pcfg.name);
        }
        meas.push(y);
        ctl.push(u);
    }
    (meas, ctl)
}

// ---- timing --------------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq)]
enum Mode {
    /// Only `fmi2DoStep` is timed (inputs set and outputs read untimed, around it).
    StepOnly,
    /// set inputs + `fmi2DoStep` + get outputs, timed together.
    StepSetGet,
    /// The whole replay timed at once: mean per step, no timer in the loop.
    Batch,
}

/// The cost of `Instant::now()` itself: median of back-to-back pairs, ns.
fn timer_overhead_ns() -> f64 {
    let mut v: Vec<f64> = (0..200_000)
        .map(|_| {
            let a = Instant::now();
            let b = Instant::now();
            (b - a).as_nanos() as f64
        })
        .collect();
    percentile_sorted(
        {
            v.sort_by(f64::total_cmp);
            &v
        },
        0.5,
    )
}

/// Replays `inputs` into a fresh instance of one FMU (`n_in` inputs set, `n_out` outputs
/// read per step). Returns per-step times (ns, timer overhead removed; for `Batch` one value,
/// the mean) and the outputs of every step.
#[allow(clippy::too_many_arguments)]
fn replay<const NI: usize, const NO: usize>(
    inst: &Inst,
    vr_in: &[u32; NI],
    vr_out: &[u32; NO],
    inputs: &[[f64; NI]],
    mode: Mode,
    overhead: f64,
    times: &mut Vec<f64>,
    outputs: &mut Vec<[f64; NO]>,
) {
    let set = black_box(inst.api.set_real);
    let get = black_box(inst.api.get_real);
    let step = black_box(inst.api.do_step);
    let c = inst.c;
    let mut out = [0.0; NO];
    outputs.clear();
    let batch0 = Instant::now();
    for (k, x) in inputs.iter().enumerate() {
        let t = k as f64 * H;
        // SAFETY: a live instance; arrays of the announced lengths.
        unsafe {
            match mode {
                Mode::StepOnly => {
                    set(c, vr_in.as_ptr(), NI, x.as_ptr());
                    let t0 = Instant::now();
                    let s = step(c, t, H, 1);
                    let dt = t0.elapsed();
                    debug_assert_eq!(s, OK);
                    black_box(s);
                    get(c, vr_out.as_ptr(), NO, out.as_mut_ptr());
                    times.push(dt.as_nanos() as f64 - overhead);
                }
                Mode::StepSetGet => {
                    let t0 = Instant::now();
                    set(c, vr_in.as_ptr(), NI, x.as_ptr());
                    let s = step(c, t, H, 1);
                    get(c, vr_out.as_ptr(), NO, out.as_mut_ptr());
                    let dt = t0.elapsed();
                    black_box(s);
                    times.push(dt.as_nanos() as f64 - overhead);
                }
                Mode::Batch => {
                    set(c, vr_in.as_ptr(), NI, x.as_ptr());
                    black_box(step(c, t, H, 1));
                    get(c, vr_out.as_ptr(), NO, out.as_mut_ptr());
                }
            }
        }
        outputs.push(black_box(out));
    }
    if mode == Mode::Batch {
        times.push(batch0.elapsed().as_nanos() as f64 / inputs.len() as f64);
    }
}

fn percentile_sorted(v: &[f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let x = p * (v.len() - 1) as f64;
    let (i, f) = (libm::floor(x) as usize, x - libm::floor(x));
    if i + 1 < v.len() {
        v[i] * (1.0 - f) + v[i + 1] * f
    } else {
        v[i]
    }
}

#[derive(Clone, Copy, Debug)]
struct Stats {
    n: usize,
    p10: f64,
    p50: f64,
    p90: f64,
    mean: f64,
}

fn stats(mut v: Vec<f64>) -> Stats {
    v.sort_by(f64::total_cmp);
    Stats {
        n: v.len(),
        p10: percentile_sorted(&v, 0.1),
        p50: percentile_sorted(&v, 0.5),
        p90: percentile_sorted(&v, 0.9),
        mean: v.iter().sum::<f64>() / v.len().max(1) as f64,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    percentile_sorted(&v, 0.5)
}

fn stats_json(s: &Stats) -> String {
    format!(
        "{{\"n\": {}, \"p10_ns\": {:.2}, \"median_ns\": {:.2}, \"p90_ns\": {:.2}, \"mean_ns\": {:.2}}}",
        s.n, s.p10, s.p50, s.p90, s.mean
    )
}

/// Least-squares line y = a + b x and its R².
fn fit(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let ss_res: f64 = x
        .iter()
        .zip(y)
        .map(|(a_, b_)| (b_ - a - b * a_).powi(2))
        .sum();
    let ss_tot: f64 = y.iter().map(|b_| (b_ - my).powi(2)).sum();
    (a, b, 1.0 - ss_res / ss_tot)
}

/// What one timed unit (a controller or a plant configuration) gives.
struct Figures {
    step: Stats,
    step_set_get: Stats,
    batch_mean: f64,
}

/// Times one unit: one round of the three modes, each on a fresh instance built by `make`.
/// Every replay must reproduce the recorded flight: `expected(k)` is the output after step `k`
/// (`None` where unknown).
fn time_unit<const NI: usize, const NO: usize>(
    make: &dyn Fn() -> Inst,
    vr_in: &[u32; NI],
    vr_out: &[u32; NO],
    inputs: &[[f64; NI]],
    expected: &dyn Fn(usize) -> Option<[f64; NO]>,
    overhead: f64,
) -> Figures {
    let mut outs = Vec::with_capacity(inputs.len());
    let mut run = |mode| {
        let inst = make();
        let mut t = Vec::with_capacity(inputs.len());
        replay(
            &inst, vr_in, vr_out, inputs, mode, overhead, &mut t, &mut outs,
        );
        for (k, o) in outs.iter().enumerate() {
            if let Some(e) = expected(k) {
                assert!(
                    o.iter().zip(&e).all(|(a, b)| a.to_bits() == b.to_bits()),
                    "the replay diverged from the recorded flight at step {k}: {o:?} vs {e:?}"
                );
            }
        }
        t
    };
    let step = stats(run(Mode::StepOnly));
    let step_set_get = stats(run(Mode::StepSetGet));
    let batch_mean = run(Mode::Batch)[0];
    Figures {
        step,
        step_set_get,
        batch_mean,
    }
}

/// The rounds of one unit together: the median over rounds of each percentile (every round has
/// tens of thousands of samples, so this is the pooled figure with the noisiest round damped).
fn pool(rounds: &[Figures], f: fn(&Figures) -> &Stats) -> Stats {
    let v: Vec<&Stats> = rounds.iter().map(f).collect();
    Stats {
        n: v.iter().map(|s| s.n).sum(),
        p10: median(v.iter().map(|s| s.p10).collect()),
        p50: median(v.iter().map(|s| s.p50).collect()),
        p90: median(v.iter().map(|s| s.p90).collect()),
        mean: median(v.iter().map(|s| s.mean).collect()),
    }
}

/// Prints the step/set-get table of one kind of unit and appends its JSON list `"key": [...]`.
fn report_units(
    json: &mut String,
    key: &str,
    label: &str,
    width: usize,
    names: &[&str],
    per: &[Vec<Figures>],
) {
    println!(
        "  {:<width$} {:>10} {:>9} {:>9} | {:>14} {:>9} {:>9} | {:>10}",
        "", "doStep p50", "p10", "p90", "+set/get p50", "p10", "p90", "batch mean"
    );
    let _ = write!(json, ",\n  \"{key}\": [");
    for (i, name) in names.iter().enumerate() {
        let s = pool(&per[i], |f| &f.step);
        let g = pool(&per[i], |f| &f.step_set_get);
        let b = median(per[i].iter().map(|f| f.batch_mean).collect());
        println!(
            "  {:<width$} {:>10.1} {:>9.1} {:>9.1} | {:>14.1} {:>9.1} {:>9.1} | {:>10.1}",
            name, s.p50, s.p10, s.p90, g.p50, g.p10, g.p90, b
        );
        let _ = write!(
            json,
            "{}\n    {{\"{label}\": \"{}\", \"do_step\": {}, \"do_step_set_get\": {}, \"batch_mean_ns\": {:.2}}}",
            if i == 0 { "" } else { "," },
            name,
            stats_json(&s),
            stats_json(&g),
            b
        );
    }
    let _ = write!(json, "\n  ]");
}

struct Args {
    json: Option<String>,
    only: Option<String>,
    quick: bool,
}

fn args() -> Args {
    let mut a = Args {
        json: None,
        only: None,
        quick: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(s) = it.next() {
        match s.as_str() {
            "--json" => a.json = it.next(),
            "--only" => a.only = it.next(),
            "--quick" => a.quick = true,
            _ => {} // `--bench` from cargo, and anything else
        }
    }
    a
}

fn main() {
    let args = args();
    // `--only` selects configurations by their full name, e.g. `controller/eso_rbf`,
    // `plant/none`, `adfoc/500`, or whole sections by a prefix.
    let want = |name: &str| args.only.as_deref().map_or(true, |o| name.contains(o));
    let apis = Apis {
        ctrl: api!(controller_fmi),
        plant: api!(plant_fmi),
    };
    let scale = if args.quick { 0.2 } else { 1.0 };
    let steps = |seconds: f64| libm::round(seconds * scale / H) as usize;
    let overhead = timer_overhead_ns();
    let mut json = String::new();
    let _ = write!(
        json,
        "{{\n  \"timer_overhead_ns\": {overhead:.2},\n  \"step_s\": {H}"
    );
    println!("fmu_step: in-process FMI 2.0 C calls, 1 ms steps; per-call times with the timer overhead ({overhead:.1} ns) removed");

    // The plant's flights: eso_rbf at the FMU's start values.
    let eso = CtrlCfg {
        name: "eso_rbf".into(),
        algorithm: 1,
        paper: false,
        adfoc_memory: None,
        adfoc_method: None,
    };
    let vm_c = MEAS.map(cvr);
    let vu_c = U.map(cvr);
    let vm_p = MEAS.map(pvr);
    let vu_p = U.map(pvr);

    // ---- controller, per algorithm: 30 s of Case 2 (disturbances from 25 s) --------------
    let algs: Vec<CtrlCfg> = quadrotor_controller::control::algorithms::Algorithm::ALL
        .iter()
        .map(|a| CtrlCfg {
            name: a.name().into(),
            algorithm: a.index(),
            paper: true,
            adfoc_memory: None,
            adfoc_method: None,
        })
        // ADFOC with each fractional method explicitly (one of them is its default).
        .chain(
            [(1, "adfoc_exact"), (2, "adfoc_soe")].map(|(m, name)| CtrlCfg {
                name: name.into(),
                algorithm: 5,
                paper: true,
                adfoc_memory: None,
                adfoc_method: Some(m),
            }),
        )
        // The paper's law at the FMU's start values: the cascaded loop and the mixer too.
        .chain(std::iter::once(CtrlCfg {
            name: "eso_rbf@defaults".into(),
            algorithm: 1,
            paper: false,
            adfoc_memory: None,
            adfoc_method: None,
        }))
        .filter(|c| want(&format!("controller/{}", c.name)))
        .collect();
    if !algs.is_empty() {
        let n = steps(30.0);
        let flights: Vec<_> = algs
            .iter()
            .map(|a| fly(&apis, a, &CASE2_PLANT, n))
            .collect();
        let reps = 3;
        let mut per: Vec<Vec<Figures>> = (0..algs.len()).map(|_| Vec::new()).collect();
        // Interleave the algorithms across rounds so that a noisy moment hits all of them.
        for _ in 0..reps {
            for (i, a) in algs.iter().enumerate() {
                let (meas, ctl) = &flights[i];
                per[i].push(time_unit(
                    &|| controller(apis.ctrl, a),
                    &vm_c,
                    &vu_c,
                    meas,
                    &|k| Some(ctl[k]),
                    overhead,
                ));
            }
        }
        println!("\ncontroller fmi2DoStep, one 1 ms sample (Case 2, 30 s replayed {reps}x), ns:");
        let names: Vec<&str> = algs.iter().map(|a| a.name.as_str()).collect();
        report_units(&mut json, "controller", "algorithm", 8, &names, &per);
    }

    // ---- plant, per disturbance model: 30 s of Case 2 flown by eso_rbf, disturbed from 0 ---
    let cfgs: Vec<PlantCfg> = vec![
        PlantCfg {
            name: "none",
            payload: 1,
            wind: 1,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: None,
        },
        PlantCfg {
            name: "paper_case1+white_noise",
            payload: 2,
            wind: 2,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: None,
        },
        PlantCfg {
            name: "paper_case2+white_noise",
            payload: 3,
            wind: 2,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: None,
        },
        PlantCfg {
            name: "pendulum",
            payload: 4,
            wind: 1,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: None,
        },
        PlantCfg {
            name: "dryden",
            payload: 1,
            wind: 3,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: None,
        },
        PlantCfg {
            name: "all_on",
            payload: 4,
            wind: 3,
            rotor: 2,
            pushes: 10,
            noise: true,
            onset: 0.0,
            solver_step: None,
        },
        // The paper model needs no 1e-4 s substeps (that step is for the pendulum's cable
        // mode): the two paper configurations again with 5e-4 s substeps, for comparison.
        PlantCfg {
            name: "paper_case1+white_noise@5e-4",
            payload: 2,
            wind: 2,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: Some(5e-4),
        },
        PlantCfg {
            name: "paper_case2+white_noise@5e-4",
            payload: 3,
            wind: 2,
            rotor: 1,
            pushes: 0,
            noise: false,
            onset: 0.0,
            solver_step: Some(5e-4),
        },
    ]
    .into_iter()
    .filter(|c| want(&format!("plant/{}", c.name)))
    .collect();
    if !cfgs.is_empty() {
        let n = steps(30.0);
        let flights: Vec<_> = cfgs.iter().map(|c| fly(&apis, &eso, c, n)).collect();
        let reps = 3;
        let mut per: Vec<Vec<Figures>> = (0..cfgs.len()).map(|_| Vec::new()).collect();
        for _ in 0..reps {
            for (i, c) in cfgs.iter().enumerate() {
                let (meas, ctl) = &flights[i];
                per[i].push(time_unit(
                    &|| plant(apis.plant, c),
                    &vu_p,
                    &vm_p,
                    ctl,
                    // The plant's outputs after step k are the measurements of step k + 1.
                    &|k| meas.get(k + 1).copied(),
                    overhead,
                ));
            }
        }
        println!("\nplant fmi2DoStep, one 1 ms step = 10 RK4 substeps (30 s replayed {reps}x, disturbed from t = 0), ns:");
        let names: Vec<&str> = cfgs.iter().map(|c| c.name).collect();
        report_units(&mut json, "plant", "disturbance", 28, &names, &per);
    }

    // ---- ADFOC against its Grünwald-Letnikov memory length -------------------------------
    // Both methods: the exact sums (linear in the memory) and the sum of exponentials.
    for (method, prefix, key, all_lengths) in [
        (
            1,
            "adfoc",
            "adfoc_memory",
            vec![500, 1000, 2000, 5000, 10000],
        ),
        (2, "adfoc_soe", "adfoc_soe_memory", vec![500, 5000, 50000]),
    ] {
        let lengths: Vec<i32> = all_lengths
            .into_iter()
            .filter(|n| want(&format!("{prefix}/{n}")))
            .collect();
        if !lengths.is_empty() {
            let mut rows = Vec::new();
            for &len in &lengths {
                let cfg = CtrlCfg {
                    name: format!("{prefix}/{len}"),
                    algorithm: 5,
                    paper: true,
                    adfoc_memory: Some(len),
                    adfoc_method: Some(method),
                };
                // Long enough to run 10 s with a full memory after filling it.
                let n = steps(10.0) + len as usize;
                let (meas, ctl) = fly(&apis, &cfg, &CASE2_PLANT, n);
                let mut t = Vec::new();
                let mut outs = Vec::new();
                for _ in 0..2 {
                    let inst = controller(apis.ctrl, &cfg);
                    let mut ti = Vec::new();
                    replay(
                        &inst,
                        &vm_c,
                        &vu_c,
                        &meas,
                        Mode::StepOnly,
                        overhead,
                        &mut ti,
                        &mut outs,
                    );
                    assert!(outs
                        .iter()
                        .zip(&ctl)
                        .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())));
                    // Steady state only: the memory is full from sample `len` on.
                    t.extend_from_slice(&ti[len as usize..]);
                }
                rows.push((cfg.name.clone(), len, stats(t)));
            }
            let x: Vec<f64> = rows.iter().map(|r| r.1 as f64).collect();
            let y: Vec<f64> = rows.iter().map(|r| r.2.p50).collect();
            let (a, b, r2) = fit(&x, &y);
            println!(
                "\n{prefix} controller fmi2DoStep against adfoc_memory_length (memory full), ns:"
            );
            println!(
                "  {:<8} {:>10} {:>9} {:>9}",
                "memory", "doStep p50", "p10", "p90"
            );
            let _ = write!(json, ",\n  \"{key}\": [");
            for (i, (_, len, s)) in rows.iter().enumerate() {
                println!("  {:<8} {:>10.1} {:>9.1} {:>9.1}", len, s.p50, s.p10, s.p90);
                let _ = write!(
                    json,
                    "{}\n    {{\"memory_length\": {len}, \"do_step\": {}}}",
                    if i == 0 { "" } else { "," },
                    stats_json(s)
                );
            }
            println!(
            "  fit: {a:.1} ns + {b:.3} ns x memory_length (R² = {r2:.5}); {:.3} ns per stored sample and axis",
            b / 3.0
        );
            let _ = write!(
            json,
            "\n  ],\n  \"{key}_fit\": {{\"intercept_ns\": {a:.3}, \"slope_ns_per_sample\": {b:.5}, \"r2\": {r2:.6}}}"
        );
        }
    }

    json.push_str("\n}\n");
    if let Some(path) = args.json {
        std::fs::write(&path, &json).unwrap_or_else(|e| panic!("cannot write {path}: {e}"));
        println!("\nfigures written to {path}");
    }
}
