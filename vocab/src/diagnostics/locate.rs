//! Where things are in a TOML document: the dotted path of every key and array element
//! (`body.links`, `gait[1].cos[0][2]`) with its byte span, from `toml_edit`'s span-keeping
//! parse, so that errors can name a key and its line. Only used once a file has been found
//! faulty, so it indexes on demand.

use std::ops::Range;

use toml_edit::{ImDocument, Item, Value};

/// One key or array element: its dotted path and where its key and value sit.
struct Entry {
    path: String,
    key_span: Option<Range<usize>>,
    value_span: Option<Range<usize>>,
}

enum Node<'a> {
    Item(&'a Item),
    Value(&'a Value),
}

/// The keys and array elements of a TOML document with their spans.
pub struct SourceIndex<'a> {
    src: &'a str,
    entries: Vec<Entry>,
}

impl<'a> SourceIndex<'a> {
    /// Index `src`; empty when it is not valid TOML. The walk uses an explicit stack, so deep
    /// nesting cannot exhaust the call stack.
    pub fn new(src: &'a str) -> Self {
        let mut entries = Vec::new();
        if let Ok(doc) = ImDocument::parse(src) {
            let root = doc.as_table();
            let mut stack: Vec<(String, Node<'_>)> = Vec::new();
            for (k, item) in root.iter() {
                entries.push(Entry {
                    path: k.to_owned(),
                    key_span: root.key(k).and_then(toml_edit::Key::span),
                    value_span: item.span(),
                });
                stack.push((k.to_owned(), Node::Item(item)));
            }
            while let Some((path, node)) = stack.pop() {
                walk(&path, node, &mut entries, &mut stack);
            }
        }
        Self { src, entries }
    }

    /// The 1-based line of the value (or else the key) at `path`, if it is in the document.
    pub fn line_of(&self, path: &str) -> Option<usize> {
        self.entries
            .iter()
            .find(|e| e.path == path)
            .and_then(|e| e.value_span.clone().or_else(|| e.key_span.clone()))
            .map(|s| line_col(self.src, s.start).0)
    }

    /// The dotted path of the innermost key or value whose span contains `span`; `""` (the
    /// top level) when none does.
    pub fn path_at(&self, span: &Range<usize>) -> String {
        let mut best: Option<(usize, &str)> = None;
        for e in &self.entries {
            for s in [&e.key_span, &e.value_span].into_iter().flatten() {
                if s.start <= span.start && span.end <= s.end {
                    let len = s.end - s.start;
                    let better = match best {
                        None => true,
                        Some((l, p)) => len < l || (len == l && e.path.len() > p.len()),
                    };
                    if better {
                        best = Some((len, &e.path));
                    }
                }
            }
        }
        best.map(|(_, p)| p.to_owned()).unwrap_or_default()
    }
}

fn walk<'d>(
    path: &str,
    node: Node<'d>,
    entries: &mut Vec<Entry>,
    stack: &mut Vec<(String, Node<'d>)>,
) {
    match node {
        Node::Item(Item::Table(t)) => {
            for (k, item) in t.iter() {
                let p = format!("{path}.{k}");
                entries.push(Entry {
                    path: p.clone(),
                    key_span: t.key(k).and_then(toml_edit::Key::span),
                    value_span: item.span(),
                });
                stack.push((p, Node::Item(item)));
            }
        }
        Node::Item(Item::ArrayOfTables(a)) => {
            for (i, t) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                entries.push(Entry {
                    path: p.clone(),
                    key_span: None,
                    value_span: t.span(),
                });
                for (k, item) in t.iter() {
                    let pk = format!("{p}.{k}");
                    entries.push(Entry {
                        path: pk.clone(),
                        key_span: t.key(k).and_then(toml_edit::Key::span),
                        value_span: item.span(),
                    });
                    stack.push((pk, Node::Item(item)));
                }
            }
        }
        Node::Item(Item::Value(v)) | Node::Value(v) => match v {
            Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    entries.push(Entry {
                        path: p.clone(),
                        key_span: None,
                        value_span: e.span(),
                    });
                    stack.push((p, Node::Value(e)));
                }
            }
            Value::InlineTable(t) => {
                for (k, e) in t.iter() {
                    let p = format!("{path}.{k}");
                    entries.push(Entry {
                        path: p.clone(),
                        key_span: t.key(k).and_then(toml_edit::Key::span),
                        value_span: e.span(),
                    });
                    stack.push((p, Node::Value(e)));
                }
            }
            _ => {}
        },
        Node::Item(Item::None) => {}
    }
}

/// 1-based (line, column) of a byte offset (clamped to the text, rounded down to a character
/// boundary).
pub fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
