//! Small helpers over a `roxmltree` document: child lookup by tag, numbers, vectors and
//! booleans from element text, and errors that name the file, the line, the element and its
//! `name` attribute.

use crate::OsimError;
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// A parsed XML file and its path, for messages.
pub struct Xml<'a> {
    pub path: PathBuf,
    pub doc: Document<'a>,
    /// byte offsets of the text's line breaks, for [`Xml::line`]
    newlines: Vec<usize>,
}

impl<'a> Xml<'a> {
    /// Parses `text`; `path` only names it in errors.
    pub fn parse(text: &'a str, path: &Path) -> Result<Xml<'a>, OsimError> {
        if let Some(line) = too_deep(text) {
            return Err(OsimError::Xml {
                path: path.to_path_buf(),
                message: format!(
                    "elements nested more than {MAX_DEPTH} deep at line {line}; is an element not closed?"
                ),
            });
        }
        let doc = Document::parse(text).map_err(|e| OsimError::Xml {
            path: path.to_path_buf(),
            message: syntax_error(&e, text),
        })?;
        Ok(Xml {
            path: path.to_path_buf(),
            doc,
            newlines: text
                .bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        })
    }

    /// 1-based line of a node (a binary search over the line breaks: models store the line
    /// of every component they read).
    pub fn line(&self, node: Node) -> u32 {
        let at = node.range().start;
        (self.newlines.partition_point(|&p| p < at) + 1) as u32
    }

    /// An error at `node`, naming its tag and `name` attribute.
    pub fn err(&self, node: Node, problem: impl Into<String>) -> OsimError {
        OsimError::Element {
            path: self.path.clone(),
            line: self.line(node),
            element: describe(node),
            problem: problem.into(),
        }
    }

    /// The text of child `tag`, trimmed; `None` when the child is absent.
    pub fn text<'b>(&self, node: Node<'b, 'a>, tag: &str) -> Option<&'b str> {
        child(node, tag).map(|c| c.text().unwrap_or("").trim())
    }

    /// A required number in child `tag`.
    pub fn f64(&self, node: Node, tag: &str) -> Result<f64, OsimError> {
        match self.opt_f64(node, tag)? {
            Some(v) => Ok(v),
            None => Err(self.err(node, format!("has no <{tag}>; add it"))),
        }
    }

    /// An optional number in child `tag` (absent or empty: `None`).
    pub fn opt_f64(&self, node: Node, tag: &str) -> Result<Option<f64>, OsimError> {
        let Some(c) = child(node, tag) else {
            return Ok(None);
        };
        let t = c.text().unwrap_or("").trim();
        if t.is_empty() {
            return Ok(None);
        }
        parse_number(t)
            .map(Some)
            .ok_or_else(|| self.err(c, format!("'{t}' is not a number; write a decimal number")))
    }

    /// Whitespace-separated numbers in child `tag`; absent: `None`.
    pub fn numbers(&self, node: Node, tag: &str) -> Result<Option<Vec<f64>>, OsimError> {
        let Some(c) = child(node, tag) else {
            return Ok(None);
        };
        self.numbers_of(c).map(Some)
    }

    /// Whitespace-separated numbers of an element's own text.
    pub fn numbers_of(&self, c: Node) -> Result<Vec<f64>, OsimError> {
        let t = c.text().unwrap_or("");
        t.split_whitespace()
            .map(|w| {
                parse_number(w).ok_or_else(|| {
                    self.err(
                        c,
                        format!("'{w}' is not a number; write decimal numbers separated by spaces"),
                    )
                })
            })
            .collect()
    }

    /// A 3-vector in child `tag`; absent: `default`.
    pub fn vec3_or(&self, node: Node, tag: &str, default: [f64; 3]) -> Result<[f64; 3], OsimError> {
        match self.numbers(node, tag)? {
            None => Ok(default),
            Some(v) if v.is_empty() => Ok(default),
            Some(v) if v.len() == 3 => Ok([v[0], v[1], v[2]]),
            Some(v) => Err(self.err(
                child(node, tag).unwrap(),
                format!("has {} numbers; give three (x y z)", v.len()),
            )),
        }
    }

    /// A boolean in child `tag` (`true`/`false`, any case); absent: `default`.
    pub fn bool_or(&self, node: Node, tag: &str, default: bool) -> Result<bool, OsimError> {
        match self.text(node, tag) {
            None | Some("") => Ok(default),
            Some(t) if t.eq_ignore_ascii_case("true") => Ok(true),
            Some(t) if t.eq_ignore_ascii_case("false") => Ok(false),
            Some(t) => Err(self.err(
                child(node, tag).unwrap(),
                format!("'{t}' is not a boolean; write true or false"),
            )),
        }
    }
}

/// How deep elements may nest. roxmltree recurses once per level (a file of a few hundred
/// thousand nested elements overflows the stack); OpenSim's files nest about 15 deep.
const MAX_DEPTH: usize = 256;

/// The line where elements first nest deeper than [`MAX_DEPTH`], if they do. A scan of the
/// markup (comments, CDATA, processing instructions and quoted attribute values skipped) that
/// counts start tags up and end tags down; it errs on the side of counting deeper, and the
/// parser judges the syntax afterwards.
fn too_deep(text: &str) -> Option<usize> {
    let b = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let skip_past = |from: usize, end: &[u8]| -> usize {
        b[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(b.len(), |k| from + k + end.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(i + 2, b"?>");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(i + 2, b">");
        } else if rest.starts_with(b"<!") {
            i = skip_past(i + 2, b">");
        } else {
            // a start tag: to its '>' outside quotes; "/>" closes it at once
            let mut j = i + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, q @ (b'"' | b'\'')) => quote = Some(q),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if !(j < b.len() && b[j - 1] == b'/') {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Some(b[..i].iter().filter(|&&c| c == b'\n').count() + 1);
                }
            }
            i = j + 1;
        }
    }
    None
}

/// roxmltree's message, with the place for the errors whose message has none (it gives the
/// others as `at line:column`).
fn syntax_error(e: &roxmltree::Error, text: &str) -> String {
    use roxmltree::Error as E;
    let lines = text.lines().count().max(1);
    match e {
        E::NoRootNode => {
            format!("{e}: the file ({lines} line(s)) holds no XML element; is it empty or not XML?")
        }
        E::UnclosedRootNode | E::UnexpectedEndOfStream => {
            format!("{e}: the file ends (line {lines}) inside an element; is it cut short?")
        }
        E::DtdDetected => {
            let line = text
                .lines()
                .position(|l| l.contains("<!DOCTYPE"))
                .map_or(1, |i| i + 1);
            format!("{e} at line {line}; remove the <!DOCTYPE> declaration")
        }
        E::NodesLimitReached | E::AttributesLimitReached | E::NamespacesLimitReached => {
            format!("{e} (the whole file, {lines} line(s))")
        }
        _ => e.to_string(),
    }
}

/// `<Tag name="x">` or `<Tag>` for messages.
pub fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(n) if !n.is_empty() => format!("<{} name=\"{}\">", node.tag_name().name(), n),
        _ => format!("<{}>", node.tag_name().name()),
    }
}

/// The first child element with tag `tag`.
pub fn child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// The element children of a node.
pub fn elements<'a, 'input>(node: Node<'a, 'input>) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children().filter(|c| c.is_element())
}

/// The element children of `node/<tag>/objects` (an OpenSim Set), or of `node/<tag>` when it
/// has no `objects` (OpenSim 4 list properties such as `coordinates` and `frames`).
pub fn set_objects<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Vec<Node<'a, 'input>> {
    let Some(set) = child(node, tag) else {
        return Vec::new();
    };
    match child(set, "objects") {
        Some(objects) => elements(objects).collect(),
        None => elements(set)
            .filter(|e| e.tag_name().name() != "groups")
            .collect(),
    }
}

/// The `name` attribute, empty when absent.
pub fn name_of<'a>(node: Node<'a, '_>) -> &'a str {
    node.attribute("name").unwrap_or("")
}

/// A number as OpenSim writes it (also `inf`, `-Inf`, `infinity`, `NaN`).
pub fn parse_number(t: &str) -> Option<f64> {
    t.trim().parse::<f64>().ok()
}

/// The last segment of a component path (`/bodyset/femur_r` -> `femur_r`), as OpenSim's
/// sockets and older files name a body or coordinate.
pub fn last_segment(path: &str) -> String {
    path.trim()
        .rsplit('/')
        .next()
        .unwrap_or("")
        .trim()
        .to_string()
}

/// A file's text; the error names the file.
pub fn read_text(path: &Path) -> Result<String, OsimError> {
    std::fs::read_to_string(path).map_err(|error| OsimError::Io {
        path: path.to_path_buf(),
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line of every node agrees with roxmltree's own text position, on a file with
    /// blank lines, CRLF breaks and several elements on one line.
    #[test]
    fn lines_match_the_text_positions() {
        let text = "<?xml version=\"1.0\"?>\r\n<A>\n\n  <B name=\"b\"><C>1</C></B>\r\n<D/>\n\n\n<E>\n</E></A>\n";
        let xml = Xml::parse(text, Path::new("t.xml")).unwrap();
        let mut n = 0;
        for node in xml.doc.descendants() {
            assert_eq!(
                xml.line(node),
                xml.doc.text_pos_at(node.range().start).row,
                "{node:?}"
            );
            n += 1;
        }
        assert!(n > 6);
    }
}
