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

/// One declared variable.
#[derive(Debug, Clone, Copy)]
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
    }
    Ok(())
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
}
