//! The FMI 3.0 view of the shared declarations (`fmi2::variables`): each variable's FMI 3.0
//! type and value reference.
//!
//! FMI 3.0 requires value references unique across all variables of an FMU (§2.4.7.4, the
//! `valueReference` attribute), where FMI 2.0 only requires them unique per base type. The
//! declarations keep the FMI 2.0 numbering, and the FMI 3.0 value reference is derived from it
//! by a fixed rule, so both model descriptions come from the same declaration and a released
//! reference never changes in either:
//!
//! | declared as | FMI 3.0 type | FMI 3.0 value reference |
//! |---|---|---|
//! | Real | `Float64` | the same number |
//! | Integer | `Int32` | [`INTEGER_BASE`] + the number |
//! | Enumeration | `Enumeration` (get/set with `fmi3GetInt64`/`fmi3SetInt64`, §2.2.7.2) | [`INTEGER_BASE`] + the number |
//! | Boolean | `Boolean` | [`BOOLEAN_BASE`] + the number |
//! | — | the independent variable `time` (`Float64`, causality `independent`, §2.4.7.4) | [`TIME_VR`] |

use fmi2::variables::{BaseType, Type, Variable};

/// Added to an Integer or Enumeration variable's declared value reference.
pub const INTEGER_BASE: u32 = 100_000;
/// Added to a Boolean variable's declared value reference.
pub const BOOLEAN_BASE: u32 = 200_000;
/// The value reference of the independent variable `time`.
pub const TIME_VR: u32 = 300_000;
/// The name of the independent variable.
pub const TIME_NAME: &str = "time";

/// The FMI 3.0 variable types this layer exports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3Type {
    Float64,
    Int32,
    /// An Enumeration variable: its values are read and written with the Int64 functions.
    Enumeration,
    Boolean,
}

impl Fmi3Type {
    /// The element name in `<ModelVariables>`.
    pub fn element(self) -> &'static str {
        match self {
            Fmi3Type::Float64 => "Float64",
            Fmi3Type::Int32 => "Int32",
            Fmi3Type::Enumeration => "Enumeration",
            Fmi3Type::Boolean => "Boolean",
        }
    }
    /// The type name in the get/set functions (`fmi3GetInt64` for an Enumeration).
    pub fn access(self) -> &'static str {
        match self {
            Fmi3Type::Float64 => "Float64",
            Fmi3Type::Int32 => "Int32",
            Fmi3Type::Enumeration => "Int64",
            Fmi3Type::Boolean => "Boolean",
        }
    }
}

/// A declared variable's FMI 3.0 type.
pub fn fmi3_type(v: &Variable) -> Fmi3Type {
    match v.ty {
        Type::Real { .. } => Fmi3Type::Float64,
        Type::Integer { .. } => Fmi3Type::Int32,
        Type::Enumeration { .. } => Fmi3Type::Enumeration,
        Type::Boolean { .. } => Fmi3Type::Boolean,
    }
}

/// A declared variable's FMI 3.0 value reference (the table in the module documentation).
pub fn vr3(v: &Variable) -> u32 {
    match v.base_type() {
        BaseType::Real => v.vr,
        BaseType::Integer => INTEGER_BASE + v.vr,
        BaseType::Boolean => BOOLEAN_BASE + v.vr,
    }
}

/// What an FMI 3.0 value reference denotes: the independent variable, or a declared variable
/// by its base type and declared (FMI 2.0) value reference. `None`: outside every range.
pub fn decode(vr: u32) -> Option<Decoded> {
    match vr {
        TIME_VR => Some(Decoded::Time),
        v if v < INTEGER_BASE => Some(Decoded::Declared(BaseType::Real, v)),
        v if v < BOOLEAN_BASE => Some(Decoded::Declared(BaseType::Integer, v - INTEGER_BASE)),
        v if v < TIME_VR => Some(Decoded::Declared(BaseType::Boolean, v - BOOLEAN_BASE)),
        _ => None,
    }
}

/// See [`decode`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decoded {
    Time,
    Declared(BaseType, u32),
}

/// Checks that every declared value reference fits its range of FMI 3.0 value references
/// (below [`INTEGER_BASE`]), so the mapping is one to one.
pub fn check_mapping(vars: &[Variable]) -> Result<(), String> {
    match vars.iter().find(|v| v.vr >= INTEGER_BASE) {
        Some(v) => Err(format!(
            "The variable {} has the value reference {}, but the FMI 3.0 numbering needs every declared value reference below {INTEGER_BASE}.",
            v.name, v.vr
        )),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::variables::Kind;

    #[test]
    fn the_mapping_is_one_to_one_and_decodes() {
        let r = Variable::real(Kind::Output, 0.0, "m", "x").named("x", 7);
        let i = Variable::integer(Kind::Output, 0, "n").named("n", 7);
        let b = Variable::boolean(Kind::Output, false, "b").named("b", 7);
        assert_eq!([vr3(&r), vr3(&i), vr3(&b)], [7, 100_007, 200_007]);
        assert_eq!(decode(7), Some(Decoded::Declared(BaseType::Real, 7)));
        assert_eq!(
            decode(100_007),
            Some(Decoded::Declared(BaseType::Integer, 7))
        );
        assert_eq!(
            decode(200_007),
            Some(Decoded::Declared(BaseType::Boolean, 7))
        );
        assert_eq!(decode(TIME_VR), Some(Decoded::Time));
        assert_eq!(decode(TIME_VR + 1), None);
        assert!(check_mapping(&[r, i, b]).is_ok());
        let big = Variable::real(Kind::Output, 0.0, "m", "x").named("big", INTEGER_BASE);
        assert!(check_mapping(&[big]).unwrap_err().contains("big"));
    }
}
