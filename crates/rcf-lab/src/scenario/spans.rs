//! The span map of a TOML document: every key and value by dotted path (`gait.schedule[1].vx`),
//! with its byte range, built from a second, generic parse of the text. It turns the span serde
//! reports for an error into a dotted key, and a dotted key found wrong after deserialising into
//! its line.

use serde::de::{Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use serde_spanned::__unstable as spanned;
use std::fmt;
use std::ops::Range;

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
    Table(Vec<(Key, Val)>),
    Array(Vec<Val>),
}

/// A key with its span; `None` for a key toml gives no span: one that names a table created
/// implicitly by a dotted header (`sensors` of `[[sensors.fault]]` without a `[sensors]`).
struct Key {
    name: String,
    span: Option<Range<usize>>,
}

/// A value with its span; `None` for a table created implicitly by a dotted header.
struct Val {
    node: Node,
    span: Option<Range<usize>>,
}

/// Asks for a value as `toml::Spanned` does: toml answers with a map of its start, end and value
/// when it knows the span, else with the value itself.
fn deserialize_spanned<'de, D: Deserializer<'de>, V: Visitor<'de>>(d: D, v: V) -> Result<V::Value, D::Error> {
    d.deserialize_struct(spanned::NAME, &[spanned::START_FIELD, spanned::END_FIELD, spanned::VALUE_FIELD], v)
}

/// Reads the end and the value of a span map whose start key has been read.
fn read_span<'de, A: MapAccess<'de>, T: Deserialize<'de>>(m: &mut A) -> Result<(Range<usize>, T), A::Error> {
    let start: usize = m.next_value()?;
    m.next_key::<String>()?;
    let end: usize = m.next_value()?;
    m.next_key::<String>()?;
    Ok((start..end, m.next_value()?))
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a TOML key")
            }
            fn visit_str<E>(self, s: &str) -> Result<Key, E> {
                Ok(Key { name: s.to_string(), span: None })
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Key, A::Error> {
                m.next_key::<String>()?;
                let (span, name) = read_span(&mut m)?;
                Ok(Key { name, span: Some(span) })
            }
        }
        deserialize_spanned(d, V)
    }
}

impl<'de> Deserialize<'de> for Val {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Val;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any TOML value")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Val, A::Error> {
                let Some(first) = m.next_key::<Key>()? else {
                    return Ok(Val { node: Node::Table(Vec::new()), span: None });
                };
                if first.name == spanned::START_FIELD {
                    let (span, node) = read_span(&mut m)?;
                    return Ok(Val { node, span: Some(span) });
                }
                // A table without a span: its entries as `Node::visit_map` reads them.
                let mut items = vec![(first, m.next_value::<Val>()?)];
                while let Some(k) = m.next_key::<Key>()? {
                    items.push((k, m.next_value::<Val>()?));
                }
                Ok(Val { node: Node::Table(items), span: None })
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<Val, A::Error> {
                Ok(Val { node: NodeVisitor.visit_seq(s)?, span: None })
            }
            fn visit_bool<E>(self, _: bool) -> Result<Val, E> {
                Ok(Val { node: Node::Leaf, span: None })
            }
            fn visit_i64<E>(self, _: i64) -> Result<Val, E> {
                Ok(Val { node: Node::Leaf, span: None })
            }
            fn visit_u64<E>(self, _: u64) -> Result<Val, E> {
                Ok(Val { node: Node::Leaf, span: None })
            }
            fn visit_f64<E>(self, _: f64) -> Result<Val, E> {
                Ok(Val { node: Node::Leaf, span: None })
            }
            fn visit_str<E>(self, _: &str) -> Result<Val, E> {
                Ok(Val { node: Node::Leaf, span: None })
            }
        }
        deserialize_spanned(d, V)
    }
}

/// Reads any TOML value as a [`Node`].
struct NodeVisitor;

impl<'de> Visitor<'de> for NodeVisitor {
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
        while let Some(k) = m.next_key::<Key>()? {
            items.push((k, m.next_value::<Val>()?));
        }
        Ok(Node::Table(items))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
        let mut items = Vec::new();
        while let Some(v) = s.next_element::<Val>()? {
            items.push(v);
        }
        Ok(Node::Array(items))
    }
}

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

impl SourceMap {
    /// Parses `text`; a TOML syntax error is returned as is. A table created implicitly by a
    /// dotted header (`[[sensors.fault]]` without `[sensors]`; toml gives its key and value no
    /// span) is given the span of everything inside it.
    pub(crate) fn new(text: &str) -> Result<Self, toml::de::Error> {
        let mut map = SourceMap { text: text.to_string(), entries: Vec::new() };
        let root = toml::from_str::<Node>(text)?;
        map.walk(&root, "", 0);
        Ok(map)
    }

    /// Adds the entries below `node` at `path`; returns the span that covers them.
    fn walk(&mut self, node: &Node, path: &str, depth: usize) -> Option<Range<usize>> {
        let mut covered: Option<Range<usize>> = None;
        let mut cover = |r: &Range<usize>| {
            covered = Some(match covered.take() {
                Some(c) => c.start.min(r.start)..c.end.max(r.end),
                None => r.clone(),
            })
        };
        let items: Vec<(String, Option<Range<usize>>, &Val)> = match node {
            Node::Leaf => return None,
            Node::Table(items) => items
                .iter()
                .map(|(k, v)| {
                    let p = if path.is_empty() { k.name.clone() } else { format!("{path}.{}", k.name) };
                    (p, k.span.clone(), v)
                })
                .collect(),
            Node::Array(items) => items.iter().enumerate().map(|(i, v)| (format!("{path}[{i}]"), None, v)).collect(),
        };
        for (p, key, v) in items {
            let index = self.entries.len();
            self.entries.push(MapEntry { path: p.clone(), depth: depth + 1, key: key.clone(), value: 0..0 });
            let inner = self.walk(&v.node, &p, depth + 1);
            let value = v.span.clone().or(inner).or(key.clone()).unwrap_or(0..0);
            self.entries[index].value = value.clone();
            cover(&value);
            if let Some(k) = &key {
                cover(k);
            }
        }
        covered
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
