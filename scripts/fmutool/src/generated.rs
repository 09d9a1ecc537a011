//! Generated blocks in the project's Markdown: the text between `<!-- fmutool:NAME -->` and
//! `<!-- /fmutool:NAME -->` is written by `fmutool xml` from the models' declarations and checked
//! by `fmutool xml --check`, so a list that the registry already holds (the algorithms, say) is
//! never typed by hand. A file without markers is left alone. The markers are HTML comments:
//! invisible in rendered Markdown and in the FMUs' documentation page.
//!
//! Blocks (all from the controller's `algorithm` enumeration, in its order):
//!
//! - `algorithms`: a Markdown table, one row per algorithm: its item name and description;
//! - `algorithm-names`: the item names in running text: `` `a`, `b` and `c` ``.

use fmi2::model::ModelInfo;
use fmi2::variables::Type;

/// The enumeration variable whose items are the algorithms.
pub const ALGORITHM_VARIABLE: &str = "algorithm";

/// `(name, text)` of every block, from the controller's declarations.
pub fn blocks(controller: &ModelInfo) -> Result<Vec<(&'static str, String)>, String> {
    let items = controller
        .variables
        .iter()
        .find(|v| v.name == ALGORITHM_VARIABLE)
        .and_then(|v| match v.ty {
            Type::Enumeration { ty, .. } => Some(ty.items),
            _ => None,
        })
        .ok_or_else(|| {
            format!(
                "{} has no Enumeration variable {ALGORITHM_VARIABLE}",
                controller.model_identifier
            )
        })?;
    let mut table = String::from("\n| algorithm | what it is |\n|---|---|\n");
    for (name, _, description) in items {
        table.push_str(&format!(
            "| `{name}` | {} |\n",
            description.replace('|', "\\|")
        ));
    }
    // a blank line ends the table before the closing marker
    table.push('\n');
    let names: Vec<String> = items.iter().map(|(n, _, _)| format!("`{n}`")).collect();
    let list = match names.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    };
    Ok(vec![("algorithms", table), ("algorithm-names", list)])
}

fn close(name: &str) -> String {
    format!("<!-- /fmutool:{name} -->")
}

/// `text` with every generated block's content replaced by its text; an unknown block name, an
/// unclosed block or a nested one is an error (a full sentence). Everything outside the blocks
/// stays byte for byte.
pub fn fill(text: &str, blocks: &[(&str, String)]) -> Result<String, String> {
    const START: &str = "<!-- fmutool:";
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(START) {
        let after = &rest[at + START.len()..];
        let Some(end) = after.find(" -->") else {
            return Err("a `<!-- fmutool:` marker without its ` -->`".into());
        };
        let name = &after[..end];
        let Some((_, content)) = blocks.iter().find(|(n, _)| *n == name) else {
            let known: Vec<&str> = blocks.iter().map(|(n, _)| *n).collect();
            return Err(format!(
                "unknown generated block {name:?} (known: {})",
                known.join(", ")
            ));
        };
        let body_start = at + START.len() + end + " -->".len();
        let closing = close(name);
        let Some(body_len) = rest[body_start..].find(&closing) else {
            return Err(format!(
                "the generated block {name:?} has no closing {closing}"
            ));
        };
        if rest[body_start..body_start + body_len].contains(START) {
            return Err(format!("a block inside the generated block {name:?}"));
        }
        out.push_str(&rest[..body_start]);
        out.push_str(content);
        out.push_str(&closing);
        rest = &rest[body_start + body_len + closing.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Whether `text` has any generated block.
pub fn has_blocks(text: &str) -> bool {
    text.contains("<!-- fmutool:")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn open(name: &str) -> String {
        format!("<!-- fmutool:{name} -->")
    }

    fn b() -> Vec<(&'static str, String)> {
        vec![
            ("names", "`a` and `b`".into()),
            ("table", "\n| x |\n".into()),
        ]
    }

    #[test]
    fn blocks_are_filled_and_the_rest_is_kept() {
        let text = format!(
            "The laws {}old{}.\n{}\nstale\n{}\nend\n",
            open("names"),
            close("names"),
            open("table"),
            close("table")
        );
        let filled = fill(&text, &b()).unwrap();
        assert_eq!(
            filled,
            format!(
                "The laws {}`a` and `b`{}.\n{}\n| x |\n{}\nend\n",
                open("names"),
                close("names"),
                open("table"),
                close("table")
            )
        );
        assert_eq!(fill(&filled, &b()).unwrap(), filled, "idempotent");
        assert_eq!(fill("no blocks\n", &b()).unwrap(), "no blocks\n");
    }

    #[test]
    fn bad_blocks_are_refused() {
        assert!(fill(&format!("{}x", open("names")), &b())
            .unwrap_err()
            .contains("no closing"));
        assert!(
            fill(&format!("{}{}", open("nosuch"), close("nosuch")), &b())
                .unwrap_err()
                .contains("unknown generated block \"nosuch\"")
        );
        let nested = format!(
            "{}{}{}{}",
            open("names"),
            open("table"),
            close("table"),
            close("names")
        );
        assert!(fill(&nested, &b()).unwrap_err().contains("inside"));
    }

    #[test]
    fn the_controllers_blocks_name_every_algorithm() {
        let blocks = blocks(quadrotor_controller::fmu::info()).unwrap();
        let (_, table) = &blocks[0];
        let (_, names) = &blocks[1];
        for name in ["eso_rbf", "pid"] {
            assert!(table.contains(&format!("| `{name}` |")), "{table}");
            assert!(names.contains(&format!("`{name}`")), "{names}");
        }
        assert!(names.contains(" and `"), "{names}");
    }
}
