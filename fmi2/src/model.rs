//! What an FMU model provides to the layer: its variable table and its physics. Nothing in a
//! model knows about C pointers, states of the FMI state machine or the XML.

use crate::logging::{Category, Logger, Status};
use crate::persist::{Persist, StateError, StateReader};
use crate::variables::{check_table, enum_types_of, EnumType, Values, Variable};
use std::path::Path;
use std::sync::{Mutex, OnceLock};

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// The name, title and reasons (topic, sentence) of a model's preset configuration: the
/// [`preset`](crate::variables::Variable::preset) values of its declarations, which the
/// packager writes out as a parameter set.
pub struct PresetText {
    pub name: &'static str,
    pub title: &'static str,
    pub choices: &'static [(&'static str, &'static str)],
}

/// Static facts about a model.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// `modelIdentifier`: the binary's name and a C identifier.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub version: &'static str,
    pub variables: &'static [Variable],
    pub enum_types: &'static [&'static EnumType],
    pub default_experiment: DefaultExperiment,
    /// Free text for the generated documentation (HTML, already escaped), e.g. the timing of a
    /// sampled controller.
    pub documentation: &'static str,
}

impl ModelInfo {
    /// The value reference of the variable `name` (for tests and tools; panics if there is none).
    pub fn vr(&self, name: &str) -> u32 {
        self.variable(name)
            .unwrap_or_else(|| panic!("{} has no variable {name}", self.model_name))
            .vr
    }
    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }
}

/// The most variables one model may declare.
pub const MAX_VARIABLES: usize = 256;
/// The most enumeration types one model may use.
pub const MAX_ENUM_TYPES: usize = 32;

const NO_VARIABLE: Variable = Variable::real(crate::variables::Kind::Output, 0.0, "", "");
const NO_ENUM: &EnumType = &EnumType {
    name: "",
    description: "",
    items: &[],
};

/// A model's variable table and enumeration types, stored inline.
struct Tables {
    vars: [Variable; MAX_VARIABLES],
    len: usize,
    enums: [&'static EnumType; MAX_ENUM_TYPES],
    n_enums: usize,
}

/// Where a model keeps its variable table for the life of the process: a `static` of the
/// model's crate. The table is assembled at the first use from the model's blocks and stored
/// *inline* in the static, not on the heap, so a shared library that is loaded and unloaded
/// again (`dlopen`/`dlclose`, as importers and valgrind's memcheck do) leaves nothing behind.
pub struct TableCell(OnceLock<Tables>);

impl TableCell {
    pub const fn new() -> Self {
        TableCell(OnceLock::new())
    }

    /// Checks the table ([`check_table`]: unique names and value references, starts in range),
    /// sorts it by base type and value reference (the order of `<ModelVariables>`) and stores it
    /// with the enumeration types it uses (each once, in order of first use). Only the first
    /// call's `vars` count. Panics on an invalid table — a declaration bug that every model's
    /// tests exercise.
    pub fn init(
        &'static self,
        vars: impl FnOnce() -> Vec<Variable>,
    ) -> (&'static [Variable], &'static [&'static EnumType]) {
        let t = self.0.get_or_init(|| {
            let mut vars = vars();
            if let Err(e) = check_table(&vars) {
                panic!("invalid variable table: {e}");
            }
            assert!(
                vars.len() <= MAX_VARIABLES,
                "a model may declare at most {MAX_VARIABLES} variables, this one declares {}",
                vars.len()
            );
            vars.sort_by_key(|v| (v.base_type(), v.vr));
            let mut t = Tables {
                vars: [NO_VARIABLE; MAX_VARIABLES],
                len: vars.len(),
                enums: [NO_ENUM; MAX_ENUM_TYPES],
                n_enums: 0,
            };
            t.vars[..vars.len()].copy_from_slice(&vars);
            let enums = enum_types_of(&vars);
            assert!(
                enums.len() <= MAX_ENUM_TYPES,
                "a model may use at most {MAX_ENUM_TYPES} enumeration types"
            );
            t.enums[..enums.len()].copy_from_slice(&enums);
            t.n_enums = enums.len();
            t
        });
        (&t.vars[..t.len], &t.enums[..t.n_enums])
    }
}

impl Default for TableCell {
    fn default() -> Self {
        Self::new()
    }
}

/// What a model may use while it runs: the logger (for notices) and the resource folder.
pub struct Context<'a> {
    logger: &'a Logger,
    pub resource_location: Option<&'a Path>,
}

impl<'a> Context<'a> {
    pub fn new(logger: &'a Logger, resource_location: Option<&'a Path>) -> Self {
        Context {
            logger,
            resource_location,
        }
    }
    /// A notice (category `logEvents`, status fmi2OK).
    pub fn notice(&self, message: &str) {
        self.logger.log(Status::Ok, Category::Events, message);
    }
    /// A warning (category `logStatusWarning`); the call still returns fmi2OK.
    pub fn warning(&self, message: &str) {
        self.logger
            .log(Status::Warning, Category::StatusWarning, message);
    }
}

/// A co-simulation model. The layer owns the [`Values`] (parameters, inputs, outputs by value
/// reference); the model reads parameters and inputs from them and writes its outputs into them.
pub trait Model: Persist + Clone + Send + 'static {
    fn info() -> &'static ModelInfo;

    /// The model before initialization (nothing validated yet).
    fn new() -> Self;

    /// In initialization mode, computes the outputs that can be known from the current
    /// parameters and inputs (the `<InitialUnknowns>`). Best effort: an invalid parameter is
    /// reported by [`Model::initialize`], so here it simply leaves the outputs as they are.
    fn init_outputs(&mut self, _values: &mut Values, _start_time: f64) {}

    /// `fmi2ExitInitializationMode`: validates every parameter (the message names the parameter
    /// and its value), builds the model and writes the outputs at the start time.
    fn initialize(
        &mut self,
        values: &mut Values,
        start_time: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String>;

    /// Reads a serialized model state (`fmi2DeSerializeFMUstate`). `values` are the snapshot's
    /// variable values, parameters included, for models whose structure depends on them.
    fn restore(
        _values: &Values,
        _start_time: f64,
        r: &mut StateReader<'_>,
    ) -> Result<Self, StateError> {
        let mut m = Self::new();
        m.load(r)?;
        Ok(m)
    }

    /// Advances from `t` by `h > 0` with the inputs held in `values`, then writes the outputs.
    fn do_step(
        &mut self,
        values: &mut Values,
        t: f64,
        h: f64,
        ctx: &Context<'_>,
    ) -> Result<(), String>;
}

/// The length of a GUID in the `{8-4-4-4-12}` form, braces included.
pub const GUID_LEN: usize = 38;

/// A model's GUID ([`guid`]) held by value, in fixed inline storage: nothing of it lives on
/// the heap, so a cache of it in a `static` leaves nothing behind when a shared library is
/// unloaded (`dlclose`, as importers and valgrind's memcheck do).
#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Guid([u8; GUID_LEN]);

impl Guid {
    /// The GUID of `info`: see [`guid`]. Hashes the declaration as it is formatted, without
    /// building the text.
    pub fn of(info: &ModelInfo) -> Guid {
        /// Two 64-bit FNV-1a hashes of the same text with different offset bases.
        struct Fnv2([u64; 2]);
        impl std::fmt::Write for Fnv2 {
            fn write_str(&mut self, s: &str) -> std::fmt::Result {
                for b in s.bytes() {
                    for h in &mut self.0 {
                        *h = (*h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
                    }
                }
                Ok(())
            }
        }
        let mut h = Fnv2([0xcbf2_9ce4_8422_2325, 0x6c62_272e_07bb_0142]);
        // Fnv2 never fails, so neither does the formatting.
        let _ =
            std::fmt::Write::write_fmt(&mut h, format_args!("fmi2 model interface v1\n{info:?}"));
        let [a, b] = h.0;
        // `{:08x}-{:04x}-{:04x}-{:04x}-{:012x}` in braces: every field is masked to its width,
        // so each has exactly that many digits.
        let mut g = *b"{00000000-0000-0000-0000-000000000000}";
        for (range, value) in [
            (1..9, a >> 32),
            (10..14, (a >> 16) & 0xffff),
            (15..19, a & 0xffff),
            (20..24, b >> 48),
            (25..37, b & 0xffff_ffff_ffff),
        ] {
            for (k, digit) in g[range].iter_mut().rev().enumerate() {
                *digit = b"0123456789abcdef"[((value >> (4 * k)) & 0xf) as usize];
            }
        }
        Guid(g)
    }

    /// The GUID as text, `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`.
    pub fn as_str(&self) -> &str {
        // Only ASCII hex digits, dashes and braces are ever stored.
        std::str::from_utf8(&self.0).unwrap_or("")
    }
}

impl std::fmt::Display for Guid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Debug for Guid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Guid({})", self.as_str())
    }
}

/// How many models' GUIDs [`guid_of`] keeps (a shared library holds one model; a test process
/// a few). Beyond that it computes them each time.
const GUID_CACHE_LEN: usize = 8;

/// The GUIDs computed so far, keyed by the address of the model's `'static` info; inline.
struct GuidCache {
    keys: [usize; GUID_CACHE_LEN],
    guids: [Guid; GUID_CACHE_LEN],
    len: usize,
}

/// [`guid`] of a model's `'static` info, computed once per process and model. The hash formats
/// the whole declaration (over 20 kB of text, about 0.4 ms), which otherwise dominated
/// `fmi2Instantiate` and every `fmi2SerializeFMUstate`, `fmi2SerializedFMUstateSize` and
/// `fmi2DeSerializeFMUstate` (each checks the state's model tag). The cache is a fixed-size
/// `static` with no heap memory, so unloading the library leaks nothing.
pub fn guid_of(info: &'static ModelInfo) -> Guid {
    static CACHE: Mutex<GuidCache> = Mutex::new(GuidCache {
        keys: [0; GUID_CACHE_LEN],
        guids: [Guid([0; GUID_LEN]); GUID_CACHE_LEN],
        len: 0,
    });
    let key = info as *const ModelInfo as usize;
    let mut cache = CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let len = cache.len;
    if let Some(i) = cache.keys[..len].iter().position(|&k| k == key) {
        return cache.guids[i];
    }
    let g = Guid::of(info);
    if len < GUID_CACHE_LEN {
        cache.keys[len] = key;
        cache.guids[len] = g;
        cache.len = len + 1;
    }
    g
}

/// The model's GUID: a 128-bit hash of everything the model declares (names, value references,
/// types, causalities, start values, ranges, units, descriptions, enumerations, default
/// experiment, documentation), in the usual `{8-4-4-4-12}` form. It changes whenever the
/// interface does, so a `modelDescription.xml` of another build is refused by
/// `fmi2Instantiate`. Computed from the declarations, not from the XML, so the XML writer can
/// live in the packager and not in the runtime library.
pub fn guid(info: &ModelInfo) -> String {
    Guid::of(info).as_str().to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Kind;

    /// The GUID as it was first defined: the declaration formatted into a String, hashed, and
    /// the hashes formatted. [`Guid::of`] must give exactly this.
    fn guid_by_definition(info: &ModelInfo) -> String {
        let body = format!("fmi2 model interface v1\n{info:?}");
        let fnv = |basis: u64| {
            body.bytes().fold(basis, |h, b| {
                (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
            })
        };
        let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x6c62_272e_07bb_0142));
        format!(
            "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
            a >> 32,
            (a >> 16) & 0xffff,
            a & 0xffff,
            b >> 48,
            b & 0xffff_ffff_ffff
        )
    }

    static VARS: [Variable; 2] = [
        Variable::real(Kind::Output, 0.0, "m", "A position."),
        Variable::real(Kind::Output, 1.5, "1", "A ratio."),
    ];

    fn info_named(model_name: &'static str, stop_time: f64) -> ModelInfo {
        ModelInfo {
            model_name,
            model_identifier: model_name,
            description: "A test model.",
            version: "1",
            variables: &VARS,
            enum_types: &[],
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time,
                step_size: 1e-3,
            },
            documentation: "",
        }
    }

    #[test]
    fn guid_is_the_defined_hash_and_the_cache_keeps_it() {
        let mut seen = std::collections::BTreeSet::new();
        // More models than the cache holds: the ones beyond it are computed each time.
        for k in 0..2 * GUID_CACHE_LEN {
            let info: &'static ModelInfo = Box::leak(Box::new(info_named("m", 10.0 + k as f64)));
            let want = guid_by_definition(info);
            assert_eq!(Guid::of(info).as_str(), want);
            assert_eq!(guid(info), want);
            assert_eq!(guid_of(info).as_str(), want);
            assert_eq!(guid_of(info).as_str(), want, "second lookup");
            assert_eq!(want.len(), GUID_LEN);
            assert!(seen.insert(want), "distinct declarations, distinct GUIDs");
        }
    }
}
