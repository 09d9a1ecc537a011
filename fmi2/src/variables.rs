//! Variable declarations: the one source of truth from which get/set dispatch, start values,
//! range checks, the `modelDescription.xml` and the HTML documentation are all derived.
//!
//! A model declares each variable once, inside the Rust struct that carries its value
//! ([`block!`](crate::block)): name, value reference (written out, stable across versions),
//! causality, variability, start, unit, range and description. Only the
//! causality/variability/initial combinations that the FMI 2.0 standard allows can be written,
//! because [`Kind`] enumerates exactly those.

/// The legal causality × variability × initial combinations this layer offers (FMI 2.0 §2.2.7,
/// table of legal combinations). Variability of inputs and outputs follows the base type: a
/// Real is continuous, the other types are discrete (only Real may be continuous).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// causality="parameter" variability="fixed" initial="exact": set before initialization.
    FixedParameter,
    /// causality="parameter" variability="tunable" initial="exact": may also change between steps.
    TunableParameter,
    /// causality="input" (continuous Real / discrete otherwise); start value required.
    Input,
    /// causality="output" (continuous Real / discrete otherwise) initial="calculated".
    Output,
    /// causality="output" variability="discrete" initial="calculated": a sampled output that is
    /// constant between the model's sample instants (controller outputs under zero-order hold).
    DiscreteOutput,
    /// causality="calculatedParameter" variability="fixed" initial="calculated".
    CalculatedParameter,
}

impl Kind {
    pub fn causality(self) -> &'static str {
        match self {
            Kind::FixedParameter | Kind::TunableParameter => "parameter",
            Kind::Input => "input",
            Kind::Output | Kind::DiscreteOutput => "output",
            Kind::CalculatedParameter => "calculatedParameter",
        }
    }
    pub fn variability(self, is_real: bool) -> &'static str {
        match self {
            Kind::FixedParameter | Kind::CalculatedParameter => "fixed",
            Kind::TunableParameter => "tunable",
            Kind::DiscreteOutput => "discrete",
            Kind::Input | Kind::Output => {
                if is_real {
                    "continuous"
                } else {
                    "discrete"
                }
            }
        }
    }
    /// The `initial` attribute, `None` where the standard forbids one (inputs).
    pub fn initial(self) -> Option<&'static str> {
        match self {
            Kind::FixedParameter | Kind::TunableParameter => Some("exact"),
            Kind::Input => None,
            Kind::Output | Kind::DiscreteOutput | Kind::CalculatedParameter => Some("calculated"),
        }
    }
    /// Whether the XML carries a start value (required for exact and inputs, forbidden for
    /// calculated).
    pub fn has_start(self) -> bool {
        matches!(
            self,
            Kind::FixedParameter | Kind::TunableParameter | Kind::Input
        )
    }
    pub fn is_output(self) -> bool {
        matches!(self, Kind::Output | Kind::DiscreteOutput)
    }
    /// Listed in `<InitialUnknowns>`: outputs with initial calculated/approx and calculated
    /// parameters.
    pub fn is_initial_unknown(self) -> bool {
        matches!(
            self,
            Kind::Output | Kind::DiscreteOutput | Kind::CalculatedParameter
        )
    }
}

/// The model state in which a value is being set (FMI 2.0 §4.2.4, which variables may be set).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SetPhase {
    Instantiated,
    InitializationMode,
    StepComplete,
}

impl Kind {
    /// Whether a variable of this kind may be set in the given phase.
    pub fn settable_in(self, phase: SetPhase) -> bool {
        match phase {
            // variability != constant and initial = exact or approx, and inputs.
            SetPhase::Instantiated => matches!(
                self,
                Kind::FixedParameter | Kind::TunableParameter | Kind::Input
            ),
            // variability != constant and initial = exact, or causality = input.
            SetPhase::InitializationMode => matches!(
                self,
                Kind::FixedParameter | Kind::TunableParameter | Kind::Input
            ),
            // causality = input, or a tunable parameter.
            SetPhase::StepComplete => matches!(self, Kind::Input | Kind::TunableParameter),
        }
    }
}

/// An enumeration type (`<SimpleType><Enumeration>`).
#[derive(Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    /// (item name, value, description).
    pub items: &'static [(&'static str, i32, &'static str)],
}

impl EnumType {
    pub fn item_name(&self, value: i32) -> Option<&'static str> {
        self.items
            .iter()
            .find(|(_, v, _)| *v == value)
            .map(|(n, _, _)| *n)
    }
    pub fn value_of(&self, name: &str) -> Option<i32> {
        self.items
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, v, _)| *v)
    }
}

/// The unit of a dimensionless Real (a ratio, a damping ratio, an exponent, a count): the FMI
/// and Modelica convention `"1"`, declared in `<UnitDefinitions>` with every base-unit exponent
/// zero. Every Real declares a unit — a physical one (`"m/s2"`) or this one — so that "no unit"
/// can never mean "forgotten" ([`check_table`] refuses an empty unit).
pub const DIMENSIONLESS: &str = "1";

/// The base type of a variable, with its start value and range.
#[derive(Debug, Clone, Copy)]
pub enum Type {
    Real {
        start: f64,
        /// The unit (a name of the model description's `<UnitDefinitions>`), or
        /// [`DIMENSIONLESS`]; never empty in a valid table.
        unit: &'static str,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        start: i32,
        min: Option<i32>,
        max: Option<i32>,
    },
    Enumeration {
        ty: &'static EnumType,
        start: i32,
    },
    Boolean {
        start: bool,
    },
}

/// The FMI base type used for get/set and value references.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BaseType {
    Real,
    Integer,
    Boolean,
}

impl BaseType {
    pub fn name(self) -> &'static str {
        match self {
            BaseType::Real => "Real",
            BaseType::Integer => "Integer",
            BaseType::Boolean => "Boolean",
        }
    }
}

/// Where a tuner searches a parameter: its box, written into the model description as the
/// variable's annotation (`<Annotations><Tool name="quadsim"><Tuning …/>`, [`TUNING_TOOL`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// A Real within `[low, high]` (inside its declared range), on a log scale (`log`, as where
    /// the box spans a decade or more) or a linear one.
    Range { low: f64, high: f64, log: bool },
    /// An Enumeration among all its items, in item order.
    Items,
}

/// A parameter's tuning box ([`Variable::tune_log`], [`Variable::tune_linear`],
/// [`Variable::tune_items`]) and the group of parameters it is tuned with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning {
    pub search: Search,
    /// The parameters searched together carry the same group (the controller's: the name of
    /// the algorithm whose gains they are, [`Variable::tuning_group`]); empty until the model
    /// names it.
    pub group: &'static str,
}

/// The `name` of the `<Tool>` element under which the model description carries each tuning box.
pub const TUNING_TOOL: &str = "quadsim";

/// One declared variable.
#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    /// Value reference, unique among the variables of the same base type. Written explicitly
    /// with the declaration and never reused, so users' scripts, SSP files and stored states keep
    /// working when variables are added (the committed `modelDescription/*.vrs` lists guard it).
    pub vr: u32,
    pub ty: Type,
    pub kind: Kind,
    pub description: &'static str,
    /// The value in the model's preset configuration, when it differs from `start` (see
    /// [`Variable::preset`]); in the unit of the variable, Integer/Enumeration values and
    /// Booleans (0 or 1) as numbers.
    pub preset: Option<f64>,
    /// The box a tuner searches this parameter in, if it is tuned ([`Tuning`]).
    pub tuning: Option<Tuning>,
    /// For an Enumeration: `(item name, group)` pairs a tool reads to sort the items into groups
    /// (the controller's algorithms by family); empty for most variables.
    pub item_groups: &'static [(&'static str, &'static str)],
}

impl Variable {
    pub const fn real(
        kind: Kind,
        start: f64,
        unit: &'static str,
        description: &'static str,
    ) -> Self {
        Variable {
            name: "",
            vr: 0,
            ty: Type::Real {
                start,
                unit,
                min: None,
                max: None,
            },
            kind,
            description,
            preset: None,
            tuning: None,
            item_groups: &[],
        }
    }
    pub const fn integer(kind: Kind, start: i32, description: &'static str) -> Self {
        Variable {
            name: "",
            vr: 0,
            ty: Type::Integer {
                start,
                min: None,
                max: None,
            },
            kind,
            description,
            preset: None,
            tuning: None,
            item_groups: &[],
        }
    }
    pub const fn enumeration(
        kind: Kind,
        ty: &'static EnumType,
        start: i32,
        description: &'static str,
    ) -> Self {
        Variable {
            name: "",
            vr: 0,
            ty: Type::Enumeration { ty, start },
            kind,
            description,
            preset: None,
            tuning: None,
            item_groups: &[],
        }
    }
    /// An enumeration variable of a Rust enum declared with [`enumeration!`](crate::enumeration).
    pub const fn enumeration_of<E: crate::block::Enumeration>(
        kind: Kind,
        start: i32,
        description: &'static str,
    ) -> Self {
        Self::enumeration(kind, E::TYPE, start, description)
    }
    pub const fn boolean(kind: Kind, start: bool, description: &'static str) -> Self {
        Variable {
            name: "",
            vr: 0,
            ty: Type::Boolean { start },
            kind,
            description,
            preset: None,
            tuning: None,
            item_groups: &[],
        }
    }
    /// Lower bound (inclusive) of a Real or Integer variable.
    pub const fn min(mut self, v: f64) -> Self {
        match &mut self.ty {
            Type::Real { min, .. } => *min = Some(v),
            Type::Integer { min, .. } => *min = Some(v as i32),
            _ => panic!("min() applies to Real and Integer variables only"),
        }
        self
    }
    /// Upper bound (inclusive) of a Real or Integer variable.
    pub const fn max(mut self, v: f64) -> Self {
        match &mut self.ty {
            Type::Real { max, .. } => *max = Some(v),
            Type::Integer { max, .. } => *max = Some(v as i32),
            _ => panic!("max() applies to Real and Integer variables only"),
        }
        self
    }
    /// The variable's value in the model's preset configuration: a second, named set of start
    /// values that a model may declare beside its defaults (the controller's is the paper's
    /// configuration). Blocks build it with `preset()`; the packager writes it out as a
    /// parameter set. For Integer and Enumeration variables `v` is the integer, for Booleans
    /// 0 or 1.
    pub const fn preset(mut self, v: f64) -> Self {
        self.preset = Some(v);
        self
    }
    /// The groups of an Enumeration's items, `(item name, group)` ([`Variable::item_groups`]).
    pub const fn item_groups(mut self, groups: &'static [(&'static str, &'static str)]) -> Self {
        self.item_groups = groups;
        self
    }
    /// Tuned within `[low, high]` on a log scale (a Real parameter; `0 < low < high`, inside
    /// its declared range, which [`check_table`] checks).
    pub const fn tune_log(self, low: f64, high: f64) -> Self {
        self.tune(Search::Range {
            low,
            high,
            log: true,
        })
    }
    /// Tuned within `[low, high]` on a linear scale (a Real parameter; `low < high`, inside its
    /// declared range).
    pub const fn tune_linear(self, low: f64, high: f64) -> Self {
        self.tune(Search::Range {
            low,
            high,
            log: false,
        })
    }
    /// Tuned among all the items of its Enumeration.
    pub const fn tune_items(self) -> Self {
        self.tune(Search::Items)
    }
    const fn tune(mut self, search: Search) -> Self {
        self.tuning = Some(Tuning { search, group: "" });
        self
    }
    /// The tuning box, if any, in the group `group` (a variable without a box is returned as it is).
    pub const fn tuning_group(mut self, group: &'static str) -> Self {
        if let Some(t) = &mut self.tuning {
            t.group = group;
        }
        self
    }
    /// This declaration with its preset value as the start value (itself without a preset).
    pub fn preset_start(&self) -> Variable {
        let mut v = *self;
        if let Some(p) = self.preset {
            match &mut v.ty {
                Type::Real { start, .. } => *start = p,
                Type::Integer { start, .. } | Type::Enumeration { start, .. } => *start = p as i32,
                Type::Boolean { start } => *start = p != 0.0,
            }
        }
        v
    }
    /// Used by [`block!`](crate::block) to fill in the name and value reference.
    pub const fn named(mut self, name: &'static str, vr: u32) -> Self {
        self.name = name;
        self.vr = vr;
        self
    }
    pub const fn base_type(&self) -> BaseType {
        match self.ty {
            Type::Real { .. } => BaseType::Real,
            Type::Integer { .. } | Type::Enumeration { .. } => BaseType::Integer,
            Type::Boolean { .. } => BaseType::Boolean,
        }
    }
    pub fn unit(&self) -> Option<&'static str> {
        match self.ty {
            Type::Real { unit, .. } if !unit.is_empty() => Some(unit),
            _ => None,
        }
    }
    /// Whether the variable is a Real declared [`DIMENSIONLESS`].
    pub fn is_dimensionless(&self) -> bool {
        self.unit() == Some(DIMENSIONLESS)
    }
}

/// The fields as `#[derive(Debug)]` writes them, `tuning` only where there is a box: the GUID
/// hashes this text ([`crate::model::guid`]), so a model that declares no tuning box keeps its
/// GUID.
impl std::fmt::Debug for Variable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut d = f.debug_struct("Variable");
        d.field("name", &self.name)
            .field("vr", &self.vr)
            .field("ty", &self.ty)
            .field("kind", &self.kind)
            .field("description", &self.description)
            .field("preset", &self.preset);
        if let Some(t) = &self.tuning {
            d.field("tuning", t);
        }
        d.finish()
    }
}

/// The current values of every variable, indexed by value reference per base type.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    pub real: Vec<f64>,
    pub integer: Vec<i32>,
    pub boolean: Vec<bool>,
}

impl Values {
    /// The start values of a variable table, each at its value reference (a value reference
    /// that no variable uses holds 0 / false and is never read).
    pub fn from_start(vars: &[Variable]) -> Self {
        let len = |base: BaseType| {
            vars.iter()
                .filter(|v| v.base_type() == base)
                .map(|v| v.vr as usize + 1)
                .max()
                .unwrap_or(0)
        };
        let mut v = Values {
            real: vec![0.0; len(BaseType::Real)],
            integer: vec![0; len(BaseType::Integer)],
            boolean: vec![false; len(BaseType::Boolean)],
        };
        for var in vars {
            let vr = var.vr as usize;
            match var.ty {
                Type::Real { start, .. } => v.real[vr] = start,
                Type::Integer { start, .. } | Type::Enumeration { start, .. } => {
                    v.integer[vr] = start
                }
                Type::Boolean { start } => v.boolean[vr] = start,
            }
        }
        v
    }
}

/// Index of the table: value reference → position in the table, per base type (`None` for a
/// value reference no variable uses).
#[derive(Debug, Clone)]
pub struct VariableIndex {
    pub real: Vec<Option<usize>>,
    pub integer: Vec<Option<usize>>,
    pub boolean: Vec<Option<usize>>,
}

impl VariableIndex {
    /// Panics on a value reference used twice within a base type ([`check_table`] reports it
    /// as an error first; the models' tests run it).
    pub fn new(vars: &[Variable]) -> Self {
        let mut ix = VariableIndex {
            real: Vec::new(),
            integer: Vec::new(),
            boolean: Vec::new(),
        };
        for (pos, var) in vars.iter().enumerate() {
            let list = match var.base_type() {
                BaseType::Real => &mut ix.real,
                BaseType::Integer => &mut ix.integer,
                BaseType::Boolean => &mut ix.boolean,
            };
            let vr = var.vr as usize;
            if list.len() <= vr {
                list.resize(vr + 1, None);
            }
            assert!(
                list[vr].is_none(),
                "variable {} has the value reference {} of another {} variable",
                var.name,
                var.vr,
                var.base_type().name()
            );
            list[vr] = Some(pos);
        }
        ix
    }
    pub fn of(&self, base: BaseType) -> &[Option<usize>] {
        match base {
            BaseType::Real => &self.real,
            BaseType::Integer => &self.integer,
            BaseType::Boolean => &self.boolean,
        }
    }
}

/// Checks the table for what the standard requires of a variable list: unique names, unique
/// value references per base type, start values within range and among the enumeration items;
/// and this layer's own rule that every Real declares a unit ([`DIMENSIONLESS`] for a pure
/// number).
pub fn check_table(vars: &[Variable]) -> Result<(), String> {
    let mut names = std::collections::HashSet::new();
    let mut refs = std::collections::HashMap::new();
    for v in vars {
        if !names.insert(v.name) {
            return Err(format!("The variable name {} is declared twice.", v.name));
        }
        if let Some(other) = refs.insert((v.base_type(), v.vr), v.name) {
            return Err(format!(
                "The variables {other} and {} share the {} value reference {}.",
                v.name,
                v.base_type().name(),
                v.vr
            ));
        }
        match v.ty {
            Type::Real {
                start,
                unit,
                min,
                max,
            } => {
                if unit.is_empty() {
                    return Err(format!(
                        "The Real variable {} declares no unit: give its unit, or DIMENSIONLESS (\"1\") for a pure number.",
                        v.name
                    ));
                }
                if !start.is_finite() {
                    return Err(format!("The start value of {} is not finite.", v.name));
                }
                if let (Some(lo), Some(hi)) = (min, max) {
                    if lo > hi {
                        return Err(format!("{}: min {lo} is above max {hi}.", v.name));
                    }
                }
                if v.kind.has_start()
                    && (min.is_some_and(|lo| start < lo) || max.is_some_and(|hi| start > hi))
                {
                    return Err(format!(
                        "The start value {start} of {} is outside its range.",
                        v.name
                    ));
                }
            }
            Type::Integer { start, min, max } => {
                if v.kind.has_start()
                    && (min.is_some_and(|lo| start < lo) || max.is_some_and(|hi| start > hi))
                {
                    return Err(format!(
                        "The start value {start} of {} is outside its range.",
                        v.name
                    ));
                }
            }
            Type::Enumeration { ty, start } => {
                if ty.item_name(start).is_none() {
                    return Err(format!(
                        "The start value {start} of {} is not an item of {}.",
                        v.name, ty.name
                    ));
                }
            }
            Type::Boolean { .. } => {}
        }
        check_tuning(v)?;
    }
    Ok(())
}

/// A tuning box is on a parameter, its range inside the declared one (a log scale above 0) or
/// its items those of an Enumeration.
fn check_tuning(v: &Variable) -> Result<(), String> {
    let Some(t) = v.tuning else { return Ok(()) };
    if !matches!(v.kind, Kind::FixedParameter | Kind::TunableParameter) {
        return Err(format!(
            "{} has a tuning box but is not a parameter.",
            v.name
        ));
    }
    match (t.search, v.ty) {
        (Search::Range { low, high, log }, Type::Real { min, max, .. }) => {
            if !(low.is_finite() && high.is_finite() && low < high && (!log || low > 0.0)) {
                return Err(format!(
                    "{}: the tuning box [{low}, {high}] needs finite bounds, low < high{}.",
                    v.name,
                    if log {
                        " and low > 0 on a log scale"
                    } else {
                        ""
                    }
                ));
            }
            if min.is_some_and(|lo| low < lo) || max.is_some_and(|hi| high > hi) {
                return Err(format!(
                    "{}: the tuning box [{low}, {high}] leaves the declared range.",
                    v.name
                ));
            }
            Ok(())
        }
        (Search::Items, Type::Enumeration { .. }) => Ok(()),
        (Search::Range { .. }, _) => Err(format!(
            "{}: a tuning range applies to a Real only.",
            v.name
        )),
        (Search::Items, _) => Err(format!(
            "{}: tuning among items applies to an Enumeration only.",
            v.name
        )),
    }
}

/// The enumeration types the variables use, each once, in order of first use.
pub fn enum_types_of(vars: &[Variable]) -> Vec<&'static EnumType> {
    let mut out: Vec<&'static EnumType> = Vec::new();
    for v in vars {
        if let Type::Enumeration { ty, .. } = v.ty {
            if !out.iter().any(|t| t.name == ty.name) {
                out.push(ty);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_real_without_a_unit_is_refused_and_dimensionless_is_a_unit() {
        let named = |unit| Variable::real(Kind::Output, 0.0, unit, "A ratio.").named("r", 0);
        let e = check_table(&[named("")]).unwrap_err();
        assert!(e.contains("r declares no unit"), "{e}");
        assert!(check_table(&[named(DIMENSIONLESS)]).is_ok());
        assert!(named(DIMENSIONLESS).is_dimensionless());
        assert_eq!(named(DIMENSIONLESS).unit(), Some("1"));
        assert!(!named("m").is_dimensionless());
        // Integer, enumeration and Boolean variables have no unit in FMI 2.0.
        let i = Variable::integer(Kind::FixedParameter, 3, "A count.").named("n", 0);
        assert!(check_table(&[i]).is_ok() && i.unit().is_none());
    }

    #[test]
    fn a_tuning_box_is_on_a_parameter_inside_its_range() {
        const P: Kind = Kind::FixedParameter;
        let gain = |v: Variable| check_table(&[v.named("k", 0)]);
        let real = Variable::real(P, 1.0, "1/s", "A gain.").min(0.0).max(100.0);
        assert!(gain(real.tune_log(0.5, 40.0)).is_ok());
        assert!(gain(real.tune_linear(0.0, 100.0)).is_ok());
        for (bad, why) in [
            (real.tune_log(0.0, 40.0), "low > 0 on a log scale"),
            (real.tune_log(40.0, 0.5), "low < high"),
            (real.tune_linear(1.0, f64::INFINITY), "finite bounds"),
            (real.tune_log(0.5, 400.0), "leaves the declared range"),
            (
                Variable::real(Kind::Output, 1.0, "1/s", "An output.").tune_log(0.5, 4.0),
                "is not a parameter",
            ),
            (
                Variable::integer(P, 3, "A count.").tune_log(1.0, 4.0),
                "applies to a Real only",
            ),
            (real.tune_items(), "applies to an Enumeration only"),
        ] {
            let e = gain(bad).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
        static TY: EnumType = EnumType {
            name: "Law",
            description: "",
            items: &[("a", 1, ""), ("b", 2, "")],
        };
        let items = Variable::enumeration(P, &TY, 1, "A law.").tune_items();
        assert!(gain(items).is_ok());
        // the group names the box; a variable without a box stays without one
        let t = real.tune_log(0.5, 40.0).tuning_group("pid").tuning.unwrap();
        assert_eq!(t.group, "pid");
        assert_eq!(
            t.search,
            Search::Range {
                low: 0.5,
                high: 40.0,
                log: true
            }
        );
        assert!(real.tuning_group("pid").tuning.is_none());
        // the GUID's text names a box only where there is one
        assert!(!format!("{real:?}").contains("tuning"));
        assert!(
            format!("{:?}", real.tune_log(0.5, 40.0)).contains("tuning: Tuning { search: Range")
        );
    }
}
