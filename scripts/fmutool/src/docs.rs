//! `documentation/index.html` of each FMU, self-contained: the model's equations, frames, sign
//! conventions and what each input needs (`docs/controller.md` or `docs/plant.md`), every
//! variable with causality, variability, unit, start, range and description (from the same
//! table as the model description), the paper's equations (`docs/paper.md`) and the decisions
//! on its misprints (`docs/errata.md`), the citation and the licence.
//!
//! The Markdown files under `docs/` are the one source: the repository shows them as they are,
//! and this module renders them into the page. References in the text — "eq. (21)",
//! "erratum 12", "Table 1" — become links to the numbered item of the page, and links between
//! the Markdown files become links within the page; the tests check that every reference and
//! every link has its target in the page.

use crate::xml::{escape, guid, real, AUTHOR, COPYRIGHT, LICENSE_SPDX};
use fmi2::model::ModelInfo;
use fmi2::variables::{BaseType, Type, Variable};
use pulldown_cmark::{CowStr, Event, HeadingLevel, Options, Parser, Tag, TagEnd};
use std::fmt::Write;

/// The paper both FMUs implement: its full title.
pub const PAPER_TITLE: &str =
    "ESO based adaptive neural network control for a quadrotor against wind and payload disturbances";
/// Its authors, as its author-contributions statement names them.
pub const PAPER_AUTHORS: &str = "Xin Cai, Jie Dai, Fan Liu and Ping Ye";

/// A Markdown file of `docs/`, rendered as one section of the page (`id="doc-<name>"`).
#[derive(Debug, Clone, Copy)]
pub struct Doc {
    /// The file name without `.md`.
    pub name: &'static str,
    pub markdown: &'static str,
}

pub const CONTROLLER: Doc = Doc {
    name: "controller",
    markdown: include_str!("../../../docs/controller.md"),
};
pub const PLANT: Doc = Doc {
    name: "plant",
    markdown: include_str!("../../../docs/plant.md"),
};
pub const PAPER: Doc = Doc {
    name: "paper",
    markdown: include_str!("../../../docs/paper.md"),
};
pub const ERRATA: Doc = Doc {
    name: "errata",
    markdown: include_str!("../../../docs/errata.md"),
};

/// The model's own description in `docs/`, if it has one.
pub fn model_doc(info: &ModelInfo) -> Option<Doc> {
    match info.model_identifier {
        "QuadrotorController" => Some(CONTROLLER),
        "QuadrotorPlant" => Some(PLANT),
        _ => None,
    }
}

/// A reference to a numbered item of the page in running text: the byte range it covers and
/// the id of its target.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Reference {
    pub start: usize,
    pub end: usize,
    pub target: String,
}

fn starts_with_ignore_case(s: &[u8], at: usize, word: &str) -> bool {
    s.len() >= at + word.len() && s[at..at + word.len()].eq_ignore_ascii_case(word.as_bytes())
}

/// A number of one or two digits at `at` (optionally in parentheses): (value, end).
fn number_at(s: &[u8], at: usize) -> Option<(u32, usize)> {
    let paren = s.get(at) == Some(&b'(');
    let mut i = at + usize::from(paren);
    let digits = s[i.min(s.len())..]
        .iter()
        .take_while(|b| b.is_ascii_digit())
        .count();
    if digits == 0 || digits > 2 {
        return None;
    }
    let n: u32 = std::str::from_utf8(&s[i..i + digits]).ok()?.parse().ok()?;
    i += digits;
    if s.get(i).is_some_and(u8::is_ascii_digit) {
        return None;
    }
    if paren {
        if s.get(i) != Some(&b')') {
            return None;
        }
        i += 1;
    }
    Some((n, i))
}

fn skip_spaces(s: &[u8], mut i: usize) -> usize {
    while s.get(i).is_some_and(|b| b.is_ascii_whitespace()) {
        i += 1;
    }
    i
}

/// Every reference in `text`: "erratum 12", "errata item 9", "eq. (1)", "eq. 22",
/// "eqs. (4)–(22)" (a link per number), "eqs. 4-22", "Table 1".
pub fn references(text: &str) -> Vec<Reference> {
    let s = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let word_start = i == 0 || !(s[i - 1].is_ascii_alphanumeric() || s[i - 1] >= 0x80);
        if !word_start || !s[i].is_ascii_alphabetic() {
            i += 1;
            continue;
        }
        let single = |prefixes: &[&str], kind: &str, out: &mut Vec<Reference>| -> Option<usize> {
            for p in prefixes {
                if starts_with_ignore_case(s, i, p) {
                    let at = skip_spaces(s, i + p.len());
                    if at > i + p.len() {
                        if let Some((n, end)) = number_at(s, at) {
                            out.push(Reference {
                                start: i,
                                end,
                                target: format!("{kind}-{n}"),
                            });
                            return Some(end);
                        }
                    }
                }
            }
            None
        };
        if let Some(end) = single(
            &["errata items", "errata item", "erratum", "errata"],
            "erratum",
            &mut out,
        )
        .or_else(|| single(&["table"], "table", &mut out))
        {
            i = end;
            continue;
        }
        let eq = ["eqs.", "eq."]
            .into_iter()
            .find(|p| starts_with_ignore_case(s, i, p));
        if let Some(p) = eq {
            let at = skip_spaces(s, i + p.len());
            if let Some((n, mut end)) = number_at(s, at) {
                out.push(Reference {
                    start: i,
                    end,
                    target: format!("eq-{n}"),
                });
                // Further numbers of a list or range: ", (17)", "–(22)", "-22", " and (23)".
                loop {
                    let mut j = skip_spaces(s, end);
                    if s[j..].starts_with("–".as_bytes()) {
                        j += "–".len();
                    } else if matches!(s.get(j), Some(b'-') | Some(b',')) {
                        j += 1;
                    } else if starts_with_ignore_case(s, j, "and ") {
                        j += 4;
                    } else {
                        break;
                    }
                    let j = skip_spaces(s, j);
                    match number_at(s, j) {
                        Some((m, e)) => {
                            out.push(Reference {
                                start: j,
                                end: e,
                                target: format!("eq-{m}"),
                            });
                            end = e;
                        }
                        None => break,
                    }
                }
                i = end;
                continue;
            }
        }
        i += 1;
    }
    out
}

/// `text` as HTML with every reference a link; `escaped` says whether `text` is already HTML
/// text (entities escaped) or plain text to escape.
fn linkify_text(text: &str, escaped: bool) -> String {
    let esc = |t: &str| if escaped { t.to_string() } else { escape(t) };
    let mut out = String::new();
    let mut last = 0;
    for r in references(text) {
        out.push_str(&esc(&text[last..r.start]));
        let _ = write!(
            out,
            "<a href=\"#{}\">{}</a>",
            r.target,
            esc(&text[r.start..r.end])
        );
        last = r.end;
    }
    out.push_str(&esc(&text[last..]));
    out
}

/// Plain text (a variable's description) as HTML, references linked.
pub fn linkify(text: &str) -> String {
    linkify_text(text, false)
}

/// An HTML fragment without links of its own (a model's documentation text) with the references
/// in its text linked; tags are kept as they are.
pub fn linkify_html(html: &str) -> String {
    let mut out = String::new();
    let mut rest = html;
    while let Some(lt) = rest.find('<') {
        out.push_str(&linkify_text(&rest[..lt], true));
        let gt = rest[lt..].find('>').map_or(rest.len(), |g| lt + g + 1);
        out.push_str(&rest[lt..gt]);
        rest = &rest[gt..];
    }
    out.push_str(&linkify_text(rest, true));
    out
}

/// A link target of the Markdown files, as a target within the page: `errata.md#erratum-3` →
/// `#erratum-3`, `paper.md` → `#doc-paper`; anything else stays as it is.
fn page_link(dest: &str) -> String {
    let (file, fragment) = dest.split_once('#').unwrap_or((dest, ""));
    match file.strip_suffix(".md") {
        Some(name) if !name.contains('/') && !name.contains(':') => {
            if fragment.is_empty() {
                format!("#doc-{name}")
            } else {
                format!("#{fragment}")
            }
        }
        _ => dest.to_string(),
    }
}

fn demote(level: HeadingLevel) -> HeadingLevel {
    match level {
        HeadingLevel::H1 => HeadingLevel::H2,
        HeadingLevel::H2 => HeadingLevel::H3,
        HeadingLevel::H3 => HeadingLevel::H4,
        HeadingLevel::H4 => HeadingLevel::H5,
        _ => HeadingLevel::H6,
    }
}

/// Renders one Markdown file for the page: headings one level down (the page has its own
/// `<h1>`), links between the files rewritten to the page, references in running text linked.
pub fn markdown_html(markdown: &str) -> String {
    let mut events: Vec<Event<'_>> = Vec::new();
    let mut text = String::new();
    let (mut in_link, mut in_code, mut in_heading) = (0u32, false, false);
    let flush = |text: &mut String, events: &mut Vec<Event<'_>>, plain: bool| {
        if !text.is_empty() {
            let html = if plain { escape(text) } else { linkify(text) };
            events.push(Event::InlineHtml(CowStr::from(html)));
            text.clear();
        }
    };
    for ev in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        match &ev {
            Event::Text(t) if !in_code => {
                text.push_str(t);
                continue;
            }
            Event::SoftBreak if !in_code => {
                text.push('\n');
                continue;
            }
            _ => {}
        }
        flush(&mut text, &mut events, in_link > 0 || in_heading);
        let ev = match ev {
            Event::Start(Tag::Link {
                link_type,
                dest_url,
                title,
                id,
            }) => {
                in_link += 1;
                Event::Start(Tag::Link {
                    link_type,
                    dest_url: CowStr::from(page_link(&dest_url)),
                    title,
                    id,
                })
            }
            Event::End(TagEnd::Link) => {
                in_link -= 1;
                ev
            }
            Event::Start(Tag::CodeBlock(_)) => {
                in_code = true;
                ev
            }
            Event::End(TagEnd::CodeBlock) => {
                in_code = false;
                ev
            }
            Event::Start(Tag::Heading {
                level,
                id,
                classes,
                attrs,
            }) => {
                in_heading = true;
                Event::Start(Tag::Heading {
                    level: demote(level),
                    id,
                    classes,
                    attrs,
                })
            }
            Event::End(TagEnd::Heading(level)) => {
                in_heading = false;
                Event::End(TagEnd::Heading(demote(level)))
            }
            ev => ev,
        };
        events.push(ev);
    }
    flush(&mut text, &mut events, false);
    let mut out = String::new();
    pulldown_cmark::html::push_html(&mut out, events.into_iter());
    out
}

/// The title of a Markdown file: its first `# ` line without inline HTML.
pub fn title(markdown: &str) -> String {
    let line = markdown
        .lines()
        .find_map(|l| l.strip_prefix("# "))
        .unwrap_or("");
    let mut out = String::new();
    let mut in_tag = false;
    for ch in line.chars() {
        match ch {
            '<' => in_tag = true,
            '>' => in_tag = false,
            c if !in_tag => out.push(c),
            _ => {}
        }
    }
    out.trim().to_string()
}

const STYLE: &str = "body{font-family:sans-serif;max-width:75em;margin:2em auto;padding:0 1em;line-height:1.45;}\
table{border-collapse:collapse;margin:0.5em 0;}td,th{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left;vertical-align:top;}#variables table{width:100%;font-size:90%;}\
th{background:#eee;}code,pre{font-family:\"Liberation Mono\",\"Courier New\",Consolas,Menlo,monospace;font-size:95%;}pre{background:#f6f6f6;border:1px solid #ddd;padding:0.5em 0.8em;overflow-x:auto;}\
blockquote{margin:0.5em 0;padding:0.2em 1em;border-left:4px solid #ccc;}.meta{color:#333;}nav ul{columns:2;}\
h2{border-bottom:1px solid #ccc;margin-top:2em;}section{margin-bottom:1em;}";

/// The whole `documentation/index.html` of a model.
pub fn index_html(info: &ModelInfo) -> String {
    index_html_for(info, &FMI2)
}

/// How the documentation names the FMI interface of the archive it is packaged into.
pub struct Interface {
    /// "FMI 2.0 Co-Simulation".
    pub standard: &'static str,
    /// What the description calls the declaration's hash ("GUID", "instantiation token").
    pub token: &'static str,
    /// HTML after the first lines (empty for FMI 2.0).
    pub note: &'static str,
    /// A variable's value reference in this interface.
    pub vr: fn(&Variable) -> u32,
    /// The type names of Real, Integer and Boolean variables.
    pub types: [&'static str; 3],
}

fn declared_vr(v: &Variable) -> u32 {
    v.vr
}

/// The FMI 2.0 interface.
pub const FMI2: Interface = Interface {
    standard: "FMI 2.0 Co-Simulation",
    token: "GUID",
    note: "",
    vr: declared_vr,
    types: ["Real", "Integer", "Boolean"],
};

/// `documentation/index.html` of the archive of `iface`.
pub fn index_html_for(info: &ModelInfo, iface: &Interface) -> String {
    let mut docs: Vec<Doc> = model_doc(info).into_iter().collect();
    let model_docs = docs.len();
    docs.extend([PAPER, ERRATA]);
    let mut o = String::new();
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{name}</h1>\n<p>{desc}</p>\n<p class=\"meta\">{standard}, modelIdentifier <code>{id}</code>, version {ver}, {token} <code>{guid}</code>.</p>\n{note}<p class=\"meta\">{copyright}. Licence: {spdx}, either at your option (<a href=\"licenses/license.txt\">licenses/license.txt</a>, with <a href=\"licenses/LICENSE-MIT\">LICENSE-MIT</a> and <a href=\"licenses/LICENSE-APACHE\">LICENSE-APACHE</a>). Author: {author}.</p>\n<p id=\"cite\">Cite the paper this FMU implements: {authors}, <cite>{title}</cite> (<a href=\"#doc-paper\">the paper and its equations</a>).</p>\n",
        name = escape(info.model_name),
        standard = iface.standard,
        token = iface.token,
        note = iface.note,
        desc = linkify(info.description),
        id = escape(info.model_identifier),
        ver = escape(info.version),
        guid = guid(info),
        copyright = escape(COPYRIGHT),
        spdx = escape(LICENSE_SPDX),
        author = escape(AUTHOR),
        authors = escape(PAPER_AUTHORS),
        title = escape(PAPER_TITLE),
    );

    // Contents.
    o.push_str("<nav>\n<h2>Contents</h2>\n<ul>\n<li><a href=\"#use\">Use</a></li>\n");
    for d in &docs[..model_docs] {
        let _ = writeln!(
            o,
            "<li><a href=\"#doc-{}\">{}</a></li>",
            d.name,
            escape(&title(d.markdown))
        );
    }
    o.push_str("<li><a href=\"#variables\">Variables</a></li>\n");
    if !info.enum_types.is_empty() {
        o.push_str("<li><a href=\"#enumerations\">Enumerations</a></li>\n");
    }
    for d in &docs[model_docs..] {
        let _ = writeln!(
            o,
            "<li><a href=\"#doc-{}\">{}</a></li>",
            d.name,
            escape(&title(d.markdown))
        );
    }
    o.push_str("<li><a href=\"#licence\">Licence</a></li>\n</ul>\n</nav>\n");

    // Use: timing and connections, the default experiment.
    let d = info.default_experiment;
    let _ = writeln!(
        o,
        "<section id=\"use\">\n<h2>Use</h2>\n{}\n<p>Default experiment: start {} s, stop {} s, communication step {} s.</p>\n</section>",
        linkify_html(info.documentation),
        real(d.start_time),
        real(d.stop_time),
        real(d.step_size)
    );
    for d in &docs[..model_docs] {
        let _ = writeln!(
            o,
            "<section id=\"doc-{}\">\n{}</section>",
            d.name,
            markdown_html(d.markdown)
        );
    }
    variables_html(&mut o, info, iface);
    for d in &docs[model_docs..] {
        let _ = writeln!(
            o,
            "<section id=\"doc-{}\">\n{}</section>",
            d.name,
            markdown_html(d.markdown)
        );
    }
    let _ = writeln!(
        o,
        "<section id=\"licence\">\n<h2>Licence</h2>\n<p>{}. This FMU is licensed under either of the Apache License, Version 2.0 (<a href=\"licenses/LICENSE-APACHE\">LICENSE-APACHE</a>) or the MIT licence (<a href=\"licenses/LICENSE-MIT\">LICENSE-MIT</a>), at your option. <a href=\"licenses/license.txt\">licenses/license.txt</a> lists the third-party components compiled into its shared library and their licences.</p>\n</section>",
        escape(COPYRIGHT)
    );
    o.push_str("</body>\n</html>\n");
    o
}

fn variables_html(o: &mut String, info: &ModelInfo, iface: &Interface) {
    o.push_str("<section id=\"variables\">\n<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>\n");
    for v in info.variables {
        let is_real = v.base_type() == BaseType::Real;
        let (ty, unit, start, range) = match v.ty {
            Type::Real {
                start,
                unit,
                min,
                max,
            } => (
                iface.types[0].to_string(),
                unit.to_string(),
                real(start),
                range(min.map(real), max.map(real)),
            ),
            Type::Integer { start, min, max } => (
                iface.types[1].into(),
                String::new(),
                start.to_string(),
                range(min.map(|x| x.to_string()), max.map(|x| x.to_string())),
            ),
            Type::Enumeration { ty, start } => (
                format!("Enumeration {}", ty.name),
                String::new(),
                format!("{start} ({})", ty.item_name(start).unwrap_or("?")),
                ty.items
                    .iter()
                    .map(|(n, val, _)| format!("{val} = {n}"))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            Type::Boolean { start } => (
                iface.types[2].into(),
                String::new(),
                start.to_string(),
                String::new(),
            ),
        };
        let start = if v.kind.has_start() {
            start
        } else {
            "(calculated)".into()
        };
        let _ = writeln!(
            o,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(v.name).replace('_', "_<wbr>"),
            (iface.vr)(v),
            escape(&ty),
            v.kind.causality(),
            v.kind.variability(is_real),
            escape(&unit),
            escape(&start),
            escape(&range),
            linkify(v.description)
        );
    }
    o.push_str("</table>\n</section>\n");
    if !info.enum_types.is_empty() {
        o.push_str("<section id=\"enumerations\">\n<h2>Enumerations</h2>\n");
        for t in info.enum_types {
            let _ = writeln!(
                o,
                "<h3>{}</h3>\n<p>{}</p>\n<ul>",
                escape(t.name),
                linkify(t.description)
            );
            for (n, val, d) in t.items {
                let _ = writeln!(
                    o,
                    "<li><code>{val}</code> {}: {}</li>",
                    escape(n),
                    linkify(d)
                );
            }
            o.push_str("</ul>\n");
        }
        o.push_str("</section>\n");
    }
}

fn range(min: Option<String>, max: Option<String>) -> String {
    match (min, max) {
        (None, None) => String::new(),
        (a, b) => format!(
            "[{}, {}]",
            a.unwrap_or_else(|| "-inf".into()),
            b.unwrap_or_else(|| "inf".into())
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn models() -> [&'static ModelInfo; 2] {
        [
            quadrotor_controller::fmu::info(),
            quadrotor_plant::fmu::info(),
        ]
    }

    /// The values of `attr="…"` in `html`.
    fn attribute_values<'a>(html: &'a str, attr: &str) -> Vec<&'a str> {
        let key = format!("{attr}=\"");
        html.match_indices(&key)
            .map(|(i, _)| {
                let rest = &html[i + key.len()..];
                &rest[..rest.find('"').unwrap()]
            })
            .collect()
    }

    /// `html` without its tags, entities as they are.
    fn text_of(html: &str) -> String {
        let mut out = String::new();
        let mut in_tag = false;
        for c in html.chars() {
            match c {
                '<' => in_tag = true,
                '>' => {
                    in_tag = false;
                    out.push(' ');
                }
                c if !in_tag => out.push(c),
                _ => {}
            }
        }
        out
    }

    #[test]
    fn references_are_found_with_their_numbers() {
        let t = |s: &str| -> Vec<String> { references(s).into_iter().map(|r| r.target).collect() };
        assert_eq!(
            t("Roll input (eq. 1; a force, erratum 12)."),
            ["eq-1", "erratum-12"]
        );
        assert_eq!(
            t("eqs. (4)-(22), then Eq. (35)"),
            ["eq-4", "eq-22", "eq-35"]
        );
        assert_eq!(t("eqs. (4) and (17)–(22)"), ["eq-4", "eq-17", "eq-22"]);
        assert_eq!(t("eqs. 4-22"), ["eq-4", "eq-22"]);
        assert_eq!(
            t("(errata item 9) Errata items 5\nand Erratum 2"),
            ["erratum-9", "erratum-5", "erratum-2"]
        );
        assert_eq!(t("Table 1's values"), ["table-1"]);
        // Not references: other words, numbers too long, no number.
        assert!(
            t("frequency (20: the paper's 60), sequence 3, the errata, eq. x, 2eq. (1)").is_empty()
        );
        let r = &references("see erratum 12.")[0];
        assert_eq!(&"see erratum 12."[r.start..r.end], "erratum 12");
    }

    #[test]
    fn linking_escapes_and_keeps_html() {
        assert_eq!(
            linkify("a < b, erratum 3"),
            "a &lt; b, <a href=\"#erratum-3\">erratum 3</a>"
        );
        assert_eq!(
            linkify_html("<p>t &lt;= eq. (1)</p>"),
            "<p>t &lt;= <a href=\"#eq-1\">eq. (1)</a></p>"
        );
        let h = markdown_html("# T\n\nSee [the paper](paper.md) and [one](errata.md#erratum-4), eq.\n(21).\n\n```text\nerratum 5\n```\n");
        assert!(h.contains("<h2>T</h2>"), "{h}");
        assert!(h.contains("href=\"#doc-paper\""), "{h}");
        assert!(h.contains("href=\"#erratum-4\""), "{h}");
        assert!(h.contains("<a href=\"#eq-21\">eq.\n(21)</a>"), "{h}");
        assert!(h.contains(">erratum 5\n</code>"), "code is not linked: {h}");
    }

    #[test]
    fn every_link_and_every_reference_has_its_target_in_the_page() {
        for info in models() {
            let html = index_html(info);
            let ids: BTreeSet<&str> = attribute_values(&html, "id").into_iter().collect();
            for href in attribute_values(&html, "href") {
                match href.strip_prefix('#') {
                    Some(id) => assert!(
                        ids.contains(id),
                        "{}: link to #{id} has no target",
                        info.model_name
                    ),
                    None => assert!(
                        [
                            "licenses/license.txt",
                            "licenses/LICENSE-MIT",
                            "licenses/LICENSE-APACHE"
                        ]
                        .contains(&href),
                        "{}: link {href} leaves the FMU's documentation",
                        info.model_name
                    ),
                }
            }
            let text = text_of(&html);
            let refs = references(&text);
            assert!(
                refs.len() > 20,
                "{}: only {} references",
                info.model_name,
                refs.len()
            );
            for r in refs {
                assert!(
                    ids.contains(r.target.as_str()),
                    "{}: \"{}\" refers to #{}, which the page does not have",
                    info.model_name,
                    &text[r.start..r.end],
                    r.target
                );
            }
            for n in 1..=13 {
                assert!(
                    ids.contains(format!("erratum-{n}").as_str()),
                    "erratum {n} is not written out"
                );
            }
        }
    }

    #[test]
    fn the_page_cites_the_paper_and_states_conventions_and_licence() {
        for info in models() {
            let html = index_html(info);
            let text = text_of(&html);
            assert!(
                text.contains(PAPER_TITLE),
                "{}: no full title",
                info.model_name
            );
            assert!(text.contains("Xin Cai"), "{}", info.model_name);
            for needle in [
                "z up",
                "Z-Y-X",
                "MIT OR Apache-2.0",
                "The quadrotor-fmu authors",
            ] {
                assert!(
                    text.contains(needle),
                    "{}: no \"{needle}\"",
                    info.model_name
                );
            }
            // Nothing points outside the FMU: no repository paths, no notes elsewhere.
            for outside in ["../shared", "README", "errata.md", "shared/seed"] {
                assert!(
                    !html.contains(outside),
                    "{}: mentions {outside}",
                    info.model_name
                );
            }
            assert!(html.contains("<h1>") && html.matches("<h1>").count() == 1);
        }
        let c = text_of(&index_html(quadrotor_controller::fmu::info()));
        assert!(c.contains("e_x = x_d − x"), "the controller's error sign");
        assert!(c.contains("ignored with"), "which inputs act in which mode");
    }

    #[test]
    fn every_model_variable_named_in_the_docs_exists() {
        // Names in backticks in a model's own documentation that look like variables (lower
        // case with an underscore, `*` a wildcard) must be variables or enumeration items of
        // that model, so a renamed parameter leaves no stale name behind. Code blocks hold
        // equations, not names; the few symbols in backticks are listed.
        const SYMBOLS: [&str; 4] = ["w_mean", "w_turb", "u_applied", "payload_drag"];
        for info in models() {
            let doc = model_doc(info).unwrap().markdown;
            let mut prose = String::new();
            let mut fenced = false;
            for line in doc.lines() {
                if line.trim_start().starts_with("```") {
                    fenced = !fenced;
                } else if !fenced {
                    prose.push_str(line);
                    prose.push('\n');
                }
            }
            let names: BTreeSet<&str> = info.variables.iter().map(|v| v.name).collect();
            let items: BTreeSet<&str> = info
                .enum_types
                .iter()
                .flat_map(|t| t.items.iter().map(|i| i.0))
                .collect();
            let known = |w: &str| {
                if let Some(suffix) = w.strip_prefix('*') {
                    names.iter().any(|n| n.ends_with(suffix))
                } else if let Some(prefix) = w.strip_suffix('*') {
                    names.iter().any(|n| n.starts_with(prefix))
                } else {
                    names.contains(w) || items.contains(w) || SYMBOLS.contains(&w)
                }
            };
            let mut unknown = Vec::new();
            let mut checked = 0;
            for (k, span) in prose.split('`').enumerate() {
                if k % 2 == 0 {
                    continue; // outside backticks
                }
                for w in span.split([' ', ',', '(', ')', '=']) {
                    let looks_like_a_name = w.len() > 3
                        && w.contains('_')
                        && w.chars().all(|c| {
                            c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '*'
                        });
                    if looks_like_a_name {
                        checked += 1;
                        if !known(w) {
                            unknown.push(w.to_string());
                        }
                    }
                }
            }
            assert!(
                checked > 20,
                "{}: only {checked} names checked",
                info.model_name
            );
            assert!(
                unknown.is_empty(),
                "{}: the documentation names {unknown:?}, which are not variables",
                info.model_name
            );
        }
    }
}
