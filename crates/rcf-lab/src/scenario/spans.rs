//! The span map of a TOML document: every key and value by dotted path (`gait.schedule[1].vx`),
//! with its byte range, built from a second, generic parse of the text. It turns the span serde
//! reports for an error into a dotted key, and a dotted key found wrong after deserialising into
//! its line.

use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::ops::Range;
use toml::Spanned;

/// The byte spans of every key and value of a TOML document, by dotted path.
#[derive(Debug, Clone, Default)]
pub(crate) struct SourceMap {
    text: String,
    entries: Vec<MapEntry>,
}

/// One key (or array element) of the document.
#[derive(Debug, Clone)]
struct MapEntry {
    path: String,
    depth: usize,
    key: Option<Range<usize>>,
    value: Range<usize>,
}

/// A generic TOML value with spans (only the structure is kept).
enum Node {
    Leaf,
    Table(Vec<(Spanned<String>, Spanned<Node>)>),
    Array(Vec<Spanned<Node>>),
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Node;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any TOML value")
            }
            fn visit_bool<E>(self, _: bool) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_i64<E>(self, _: i64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_u64<E>(self, _: u64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_f64<E>(self, _: f64) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_str<E>(self, _: &str) -> Result<Node, E> {
                Ok(Node::Leaf)
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Node, A::Error> {
                let mut items = Vec::new();
                while let Some(k) = m.next_key::<Spanned<String>>()? {
                    items.push((k, m.next_value::<Spanned<Node>>()?));
                }
                Ok(Node::Table(items))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
                let mut items = Vec::new();
                while let Some(v) = s.next_element::<Spanned<Node>>()? {
                    items.push(v);
                }
                Ok(Node::Array(items))
            }
        }
        d.deserialize_any(V)
    }
}

impl SourceMap {
    /// Parses `text`; a TOML syntax error is returned as is. Valid TOML whose structure the span
    /// parse cannot follow — a table created implicitly by a dotted header (`[a.b]` without
    /// `[a]`: the `toml` crate gives its key no span; no scenario key is such a table) — gets a
    /// map without entries: its errors still have lines (from serde's spans), not keys.
    pub(crate) fn new(text: &str) -> Result<Self, toml::de::Error> {
        let mut map = SourceMap { text: text.to_string(), entries: Vec::new() };
        match toml::from_str::<Node>(text) {
            Ok(root) => map.walk(&root, "", 0),
            Err(_) if toml::from_str::<toml::Table>(text).is_ok() => {}
            Err(e) => return Err(e),
        }
        Ok(map)
    }

    fn walk(&mut self, node: &Node, path: &str, depth: usize) {
        match node {
            Node::Leaf => {}
            Node::Table(items) => {
                for (k, v) in items {
                    let p = if path.is_empty() { k.get_ref().clone() } else { format!("{path}.{}", k.get_ref()) };
                    self.entries.push(MapEntry {
                        path: p.clone(),
                        depth: depth + 1,
                        key: Some(k.span()),
                        value: v.span(),
                    });
                    self.walk(v.get_ref(), &p, depth + 1);
                }
            }
            Node::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    self.entries.push(MapEntry { path: p.clone(), depth: depth + 1, key: None, value: v.span() });
                    self.walk(v.get_ref(), &p, depth + 1);
                }
            }
        }
    }

    /// 1-based line and column (characters) of byte `offset`.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(&self.text, offset)
    }

    /// The dotted path of the deepest key or value containing byte `offset` (empty: top level).
    pub(crate) fn path_at(&self, offset: usize) -> String {
        let inside = |r: &Range<usize>| r.start <= offset && (offset < r.end || r.is_empty() && offset == r.start);
        self.entries
            .iter()
            .filter(|e| e.key.as_ref().is_some_and(inside) || inside(&e.value))
            .max_by_key(|e| (e.depth, usize::MAX - e.value.len()))
            .map(|e| e.path.clone())
            .unwrap_or_default()
    }

    /// The line of `path` in the file: of its key (of its value for an array element), else of
    /// its longest prefix that is in the file (`None` if not even the section is).
    pub(crate) fn line_of(&self, path: &str) -> Option<usize> {
        let mut p = path;
        loop {
            if let Some(e) = self.entries.iter().find(|e| e.path == p) {
                let at = e.key.as_ref().map_or(e.value.start, |k| k.start);
                return Some(self.line_col(at).0);
            }
            let cut = p.rfind(['.', '['])?;
            p = &p[..cut];
        }
    }
}

/// A dotted key as an error message shows it: the empty path is the file's top level.
pub(crate) fn display_key(key: &str) -> &str {
    if key.is_empty() {
        "(top level)"
    } else {
        key
    }
}

/// 1-based line and column (characters) of byte `offset` of `text`.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    (line, col)
}

/// Rewrites serde's "X, expected Y" messages as (expected, found) in the file's terms.
pub(crate) fn split_message(msg: &str) -> (String, String) {
    let msg = msg.trim();
    let humane = |e: &str| -> String {
        match e {
            "f64" => "a number".into(),
            "u64" => "a non-negative integer".into(),
            "a sequence" => "an array".into(),
            "a boolean" | "bool" => "a boolean (true or false)".into(),
            s if s.starts_with("struct ") => "a table".into(),
            s => s.into(),
        }
    };
    if let Some(field) = msg.strip_prefix("missing field ") {
        return (format!("the required key {field}"), "no such key".into());
    }
    if let Some(rest) = msg.strip_prefix("unknown field ") {
        let (name, exp) = rest.split_once(", ").unwrap_or((rest, ""));
        let exp = exp.strip_prefix("expected ").unwrap_or(exp);
        let expected = if exp.is_empty() || exp == "there are no fields" {
            "no keys here".to_string()
        } else {
            format!("a known key ({exp})")
        };
        return (expected, format!("unknown key {name}"));
    }
    if let Some(rest) = msg.strip_prefix("unknown variant ") {
        let (name, exp) = rest.split_once(", expected ").unwrap_or((rest, "a known name"));
        return (exp.to_string(), name.to_string());
    }
    match msg.rsplit_once(", expected ") {
        Some((found, exp)) => {
            let found = found.trim_start_matches("invalid type: ").trim_start_matches("invalid value: ");
            (humane(exp), found.to_string())
        }
        None => ("a valid value".to_string(), msg.to_string()),
    }
}
