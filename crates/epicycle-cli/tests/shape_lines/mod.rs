//! Finds the functions of a Rust or Python source and their lengths, without a parser: enough
//! to enforce a length limit (strings, characters and comments are skipped when braces are
//! counted; a Python function ends before the next line indented no deeper than its `def`).

/// A function of a source file.
#[derive(Debug, PartialEq, Eq)]
pub struct Function {
    /// Its name.
    pub name: String,
    /// The 1-based line of its `fn` or `def`.
    pub line: usize,
    /// Lines from the `fn`/`def` line to its last line, both included.
    pub lines: usize,
}

/// The name of the function a Rust line declares, if it declares one.
fn rust_fn_name(line: &str) -> Option<String> {
    let mut words = line.split_whitespace();
    while let Some(w) = words.next() {
        match w {
            "pub" | "const" | "async" | "unsafe" | "extern" | "default" => continue,
            w if w.starts_with("pub(") || w.starts_with('"') => continue,
            "fn" => {
                let name: String = words
                    .next()?
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                return (!name.is_empty()).then_some(name);
            }
            _ => return None,
        }
    }
    None
}

/// The byte offset where each line starts.
fn line_starts(text: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(text.match_indices('\n').map(|(i, _)| i + 1))
        .collect()
}

/// From `start`, the offset of the `{` opening the body, and of its matching `}`; `None` for a
/// declaration without a body (`fn f();`).
fn body_span(bytes: &[u8], start: usize) -> Option<(usize, usize)> {
    let mut depth = 0usize;
    // Brackets of the signature: `fn f() -> [u8; 4] {` is not a declaration.
    let mut brackets = 0usize;
    let mut opened = None;
    let mut i = start;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                let mut nest = 1;
                i += 2;
                while i < bytes.len() && nest > 0 {
                    if bytes[i] == b'/' && bytes.get(i + 1) == Some(&b'*') {
                        nest += 1;
                        i += 1;
                    } else if bytes[i] == b'*' && bytes.get(i + 1) == Some(&b'/') {
                        nest -= 1;
                        i += 1;
                    }
                    i += 1;
                }
                continue;
            }
            b'r' if matches!(bytes.get(i + 1), Some(b'#') | Some(b'"'))
                && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_')) =>
            {
                let hashes = bytes[i + 1..].iter().take_while(|&&b| b == b'#').count();
                if bytes.get(i + 1 + hashes) == Some(&b'"') {
                    i += 2 + hashes;
                    while i < bytes.len() {
                        if bytes[i] == b'"'
                            && bytes[i + 1..]
                                .iter()
                                .take(hashes)
                                .filter(|&&b| b == b'#')
                                .count()
                                == hashes
                        {
                            i += hashes;
                            break;
                        }
                        i += 1;
                    }
                }
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    if bytes[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'\'' => {
                // A character literal ('{', '\n', '\''), or else a lifetime ('a).
                if bytes.get(i + 1) == Some(&b'\\') {
                    i += 2;
                    while i < bytes.len() && bytes[i] != b'\'' {
                        i += 1;
                    }
                } else if bytes.get(i + 2) == Some(&b'\'') {
                    i += 2;
                }
            }
            b'(' | b'[' if opened.is_none() => brackets += 1,
            b')' | b']' if opened.is_none() => brackets = brackets.saturating_sub(1),
            b';' if opened.is_none() && brackets == 0 => return None,
            b'{' => {
                opened.get_or_insert(i);
                depth += 1;
            }
            b'}' => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return opened.map(|o| (o, i));
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// The functions of a Rust source with a body (trait declarations without one are left out).
pub fn rust_functions(text: &str) -> Vec<Function> {
    let starts = line_starts(text);
    let line_of = |offset: usize| starts.partition_point(|&s| s <= offset);
    let bytes = text.as_bytes();
    let mut found = Vec::new();
    for (index, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("//") {
            continue;
        }
        let Some(name) = rust_fn_name(line) else {
            continue;
        };
        if let Some((_, close)) = body_span(bytes, starts[index]) {
            found.push(Function {
                name,
                line: index + 1,
                lines: line_of(close) - index,
            });
        }
    }
    found
}

/// The functions (and methods) of a Python source.
pub fn python_functions(text: &str) -> Vec<Function> {
    let lines: Vec<&str> = text.lines().collect();
    let indent = |l: &str| l.len() - l.trim_start().len();
    let mut found = Vec::new();
    for (index, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let rest = trimmed
            .strip_prefix("async def ")
            .or_else(|| trimmed.strip_prefix("def "));
        let Some(rest) = rest else {
            continue;
        };
        let name: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let own = indent(line);
        let mut last = index;
        for (j, next) in lines.iter().enumerate().skip(index + 1) {
            let t = next.trim_start();
            if t.is_empty() {
                continue;
            }
            // A line at the `def`'s depth or less ends it, except the closing brackets of a
            // signature that spans lines.
            if indent(next) <= own && !t.starts_with(')') && !t.starts_with(']') {
                break;
            }
            last = j;
        }
        found.push(Function {
            name,
            line: index + 1,
            lines: last - index + 1,
        });
    }
    found
}

#[test]
fn rust_functions_are_measured_from_fn_to_closing_brace() {
    let text = "pub fn a() {\n    let s = \"}\";\n    let c = '{';\n    // }\n}\n\
                trait T {\n    fn decl(&self) -> [u8; 2];\n    fn with_body<'a>(&'a self) -> &'a str {\n        r#\"}\"#\n    }\n}\n";
    let f = rust_functions(text);
    assert_eq!(
        f,
        vec![
            Function {
                name: "a".into(),
                line: 1,
                lines: 5
            },
            Function {
                name: "with_body".into(),
                line: 8,
                lines: 3
            },
        ]
    );
}

#[test]
fn python_functions_end_at_the_next_line_as_shallow_as_their_def() {
    let text = "def f(\n    x,\n):\n    y = 1\n\n    return y\n\n\nclass C:\n    def m(self):\n        pass\n    x = 2\n";
    let f = python_functions(text);
    assert_eq!(
        f,
        vec![
            Function {
                name: "f".into(),
                line: 1,
                lines: 6
            },
            Function {
                name: "m".into(),
                line: 10,
                lines: 2
            },
        ]
    );
}
