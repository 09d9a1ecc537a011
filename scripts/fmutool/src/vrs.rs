//! The released value references of a model: `modelDescription/<model>.vrs`, one line per
//! variable ever released (`name<TAB>type<TAB>value reference`, `<TAB>retired` for a removed
//! one). The list may only grow: a released variable keeps its type and value reference for
//! good, and a retired one's value reference is never given to another variable, so users'
//! scripts, SSP files and stored FMU states keep working from version to version.

use fmi2::variables::Variable;

/// One line of the list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub name: String,
    pub base: String,
    pub vr: u32,
    /// Removed from the model; its value reference stays taken.
    pub retired: bool,
}

/// Parses a list; comment lines start with `#`.
pub fn parse(text: &str) -> Result<Vec<Entry>, String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split('\t').collect();
        let bad = || {
            format!(
                "line {} of the value-reference list is malformed: {line:?}",
                n + 1
            )
        };
        if f.len() < 3 || f.len() > 4 || (f.len() == 4 && f[3] != "retired") {
            return Err(bad());
        }
        out.push(Entry {
            name: f[0].to_string(),
            base: f[1].to_string(),
            vr: f[2].parse().map_err(|_| bad())?,
            retired: f.len() == 4,
        });
    }
    Ok(out)
}

fn base_name(v: &Variable) -> &'static str {
    v.base_type().name()
}

/// Every way the model's variables break the released list, as full sentences (empty: none).
pub fn violations(list: &[Entry], vars: &[Variable]) -> Vec<String> {
    let mut errs = Vec::new();
    for e in list {
        let same_ref = vars.iter().find(|v| base_name(v) == e.base && v.vr == e.vr);
        if e.retired {
            if let Some(v) = same_ref {
                errs.push(format!(
                    "{} takes the {} value reference {} of the retired variable {}; value references are never reused.",
                    v.name, e.base, e.vr, e.name
                ));
            }
            continue;
        }
        match vars.iter().find(|v| v.name == e.name) {
            None => errs.push(format!(
                "The released variable {} ({} {}) is gone; mark it `retired` in the list if removing it is intended.",
                e.name, e.base, e.vr
            )),
            Some(v) if base_name(v) != e.base || v.vr != e.vr => errs.push(format!(
                "The released variable {} was {} {} and is now {} {}; a released value reference must not change.",
                e.name,
                e.base,
                e.vr,
                base_name(v),
                v.vr
            )),
            Some(_) => {}
        }
    }
    for v in vars {
        if !list.iter().any(|e| !e.retired && e.name == v.name) {
            errs.push(format!(
                "{} ({} {}) is not in the value-reference list; `cargo run -p fmutool -- xml` appends it.",
                v.name,
                base_name(v),
                v.vr
            ));
        }
    }
    errs
}

/// The list with every variable that is not in it appended (nothing else changes).
pub fn append_new(text: &str, vars: &[Variable]) -> Result<String, String> {
    let list = parse(text)?;
    let mut out = text.to_string();
    if !out.is_empty() && !out.ends_with('\n') {
        out.push('\n');
    }
    let mut new: Vec<&Variable> = vars
        .iter()
        .filter(|v| !list.iter().any(|e| !e.retired && e.name == v.name))
        .collect();
    new.sort_by_key(|v| (v.base_type(), v.vr));
    for v in new {
        out.push_str(&format!("{}\t{}\t{}\n", v.name, base_name(v), v.vr));
    }
    Ok(out)
}

/// The value references still free for one FMI base type: none of them is listed (released or
/// retired) or declared.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Free {
    pub base: &'static str,
    /// The first value reference above every taken one.
    pub next: u32,
    /// The free ranges below `next`, inclusive (gaps between taken value references).
    pub gaps: Vec<(u32, u32)>,
}

/// The free value references of each base type (Real, Integer, Boolean; an Enumeration takes
/// an Integer one), from the released list and the model's declarations together.
pub fn free(list: &[Entry], vars: &[Variable]) -> Vec<Free> {
    use fmi2::variables::BaseType;
    [BaseType::Real, BaseType::Integer, BaseType::Boolean]
        .into_iter()
        .map(|base| {
            let name = base.name();
            let mut taken: Vec<u32> = list
                .iter()
                .filter(|e| e.base == name)
                .map(|e| e.vr)
                .chain(vars.iter().filter(|v| v.base_type() == base).map(|v| v.vr))
                .collect();
            taken.sort_unstable();
            taken.dedup();
            let mut gaps = Vec::new();
            let mut expected = 0u32;
            for &vr in &taken {
                if vr > expected {
                    gaps.push((expected, vr - 1));
                }
                expected = vr + 1;
            }
            Free {
                base: name,
                next: expected,
                gaps,
            }
        })
        .collect()
}

/// `free` as text, a line per base type: `Real     next 194; free below it: 104-119, 129-159`.
pub fn free_text(free: &[Free]) -> String {
    let mut out = String::new();
    for f in free {
        let gaps = if f.gaps.is_empty() {
            "none".to_string()
        } else {
            f.gaps
                .iter()
                .map(|&(a, b)| {
                    if a == b {
                        a.to_string()
                    } else {
                        format!("{a}-{b}")
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        out.push_str(&format!(
            "  {:<8} next {}; also free below it: {gaps}\n",
            f.base, f.next
        ));
    }
    out
}

/// The header of a new list.
pub fn header(model: &str) -> String {
    format!(
        "# Released value references of {model}: name, FMI base type, value reference.\n\
         # This list may only grow. `cargo run -p fmutool -- xml` appends new variables; a test\n\
         # fails when a listed variable disappears or changes its type or value reference, or when\n\
         # a new variable takes a listed value reference. A variable that is removed stays listed,\n\
         # marked `retired`, so its value reference is never reused.\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmi2::variables::Kind;

    fn vars() -> Vec<Variable> {
        vec![
            Variable::real(Kind::FixedParameter, 1.0, "", "a").named("a", 0),
            Variable::real(Kind::Input, 0.0, "", "b").named("b", 1),
            Variable::boolean(Kind::FixedParameter, false, "c").named("c", 0),
        ]
    }

    const LIST: &str = "# x\na\tReal\t0\nb\tReal\t1\nc\tBoolean\t0\nold\tReal\t2\tretired\n";

    #[test]
    fn the_released_list_passes() {
        assert_eq!(
            violations(&parse(LIST).unwrap(), &vars()),
            Vec::<String>::new()
        );
    }

    #[test]
    fn a_changed_value_reference_fails() {
        let mut v = vars();
        v[1] = v[1].named("b", 3);
        let e = violations(&parse(LIST).unwrap(), &v);
        assert!(
            e.iter().any(|m| m.contains("was Real 1 and is now Real 3")),
            "{e:?}"
        );
    }

    #[test]
    fn a_removed_variable_fails_unless_retired() {
        let v = vars()[..2].to_vec();
        let e = violations(&parse(LIST).unwrap(), &v);
        assert!(e.iter().any(|m| m.contains("released variable c")), "{e:?}");
        let retired = LIST.replace("c\tBoolean\t0\n", "c\tBoolean\t0\tretired\n");
        assert!(violations(&parse(&retired).unwrap(), &v).is_empty());
    }

    #[test]
    fn a_retired_value_reference_is_never_reused() {
        let mut v = vars();
        v.push(Variable::real(Kind::Output, 0.0, "", "d").named("d", 2));
        let e = violations(&parse(LIST).unwrap(), &v);
        assert!(
            e.iter().any(|m| m.contains("of the retired variable old")),
            "{e:?}"
        );
    }

    #[test]
    fn a_new_variable_must_be_listed_and_append_lists_it() {
        let mut v = vars();
        v.push(Variable::real(Kind::Output, 0.0, "", "d").named("d", 7));
        let e = violations(&parse(LIST).unwrap(), &v);
        assert!(
            e.iter().any(|m| m.contains("d (Real 7) is not in")),
            "{e:?}"
        );
        let grown = append_new(LIST, &v).unwrap();
        assert!(grown.starts_with(LIST) && grown.ends_with("d\tReal\t7\n"));
        assert!(violations(&parse(&grown).unwrap(), &v).is_empty());
    }

    #[test]
    fn free_value_references_skip_listed_retired_and_declared_ones() {
        let mut v = vars();
        v.push(Variable::real(Kind::Output, 0.0, "", "d").named("d", 7));
        let f = free(&parse(LIST).unwrap(), &v);
        // Real: 0, 1 listed, 2 retired, 7 declared; Integer: none; Boolean: 0.
        assert_eq!(
            f,
            [
                Free {
                    base: "Real",
                    next: 8,
                    gaps: vec![(3, 6)]
                },
                Free {
                    base: "Integer",
                    next: 0,
                    gaps: vec![]
                },
                Free {
                    base: "Boolean",
                    next: 1,
                    gaps: vec![]
                },
            ]
        );
        let text = free_text(&f);
        assert!(
            text.contains("Real     next 8; also free below it: 3-6\n"),
            "{text}"
        );
        assert!(
            text.contains("Boolean  next 1; also free below it: none\n"),
            "{text}"
        );
    }

    #[test]
    fn malformed_lines_are_refused() {
        assert!(parse("a\tReal\n").is_err());
        assert!(parse("a\tReal\tx\n").is_err());
        assert!(parse("a\tReal\t1\tgone\n").is_err());
    }
}
