//! Mapping between byte spans of the TOML source and dotted key paths, so that every error can
//! name its key and line. Uses `toml_edit`'s span-preserving parse; the walk is iterative.

use std::ops::Range;

use toml_edit::{ImDocument, Item, Value};

/// One key or array element of the document: its dotted path and where it sits.
struct Entry {
    path: String,
    key_span: Option<Range<usize>>,
    value_span: Option<Range<usize>>,
}

enum Node<'a> {
    Item(&'a Item),
    Value(&'a Value),
}

/// Every key and array element of `src`, depth first, with paths like `body.links` and
/// `actuation.cometric[1][0]`. Empty when `src` is not valid TOML.
fn entries(src: &str) -> Vec<Entry> {
    let Ok(doc) = ImDocument::parse(src) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut stack: Vec<(String, Node<'_>)> = Vec::new();
    for (k, item) in doc.as_table().iter() {
        let key_span = doc.as_table().key(k).and_then(|key| key.span());
        out.push(Entry {
            path: k.to_string(),
            key_span,
            value_span: item.span(),
        });
        stack.push((k.to_string(), Node::Item(item)));
    }
    while let Some((path, node)) = stack.pop() {
        match node {
            Node::Item(Item::Table(t)) => {
                for (k, item) in t.iter() {
                    let p = format!("{path}.{k}");
                    out.push(Entry {
                        path: p.clone(),
                        key_span: t.key(k).and_then(|key| key.span()),
                        value_span: item.span(),
                    });
                    stack.push((p, Node::Item(item)));
                }
            }
            Node::Item(Item::ArrayOfTables(a)) => {
                for (i, t) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    out.push(Entry {
                        path: p.clone(),
                        key_span: None,
                        value_span: t.span(),
                    });
                    for (k, item) in t.iter() {
                        let pk = format!("{p}.{k}");
                        out.push(Entry {
                            path: pk.clone(),
                            key_span: t.key(k).and_then(|key| key.span()),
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
                        out.push(Entry {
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
                        out.push(Entry {
                            path: p.clone(),
                            key_span: t.key(k).and_then(|key| key.span()),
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
    out
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end
}

/// The dotted path of the innermost key or value whose span contains `span`; `""` (the root)
/// when none does.
pub(crate) fn path_at(src: &str, span: &Range<usize>) -> String {
    let mut best: Option<(usize, String)> = None;
    for e in entries(src) {
        for s in [&e.key_span, &e.value_span].into_iter().flatten() {
            if contains(s, span) {
                let len = s.end - s.start;
                let better = match &best {
                    None => true,
                    Some((l, p)) => len < *l || (len == *l && e.path.len() > p.len()),
                };
                if better {
                    best = Some((len, e.path.clone()));
                }
            }
        }
    }
    best.map(|(_, p)| p).unwrap_or_default()
}

/// The 1-based line where the value (or else the key) at `path` sits, if it exists in `src`.
pub(crate) fn line_of_path(src: &str, path: &str) -> Option<usize> {
    entries(src)
        .into_iter()
        .find(|e| e.path == path)
        .and_then(|e| e.value_span.or(e.key_span))
        .map(|s| line_col(src, s.start).0)
}

/// 1-based (line, column) of a byte offset.
pub(crate) fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
