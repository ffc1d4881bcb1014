//! Limits on YAML model files, checked on the text before the parser sees
//! it: the YAML parser's time grows with the square of the nesting depth
//! (a 200 kB list nested 20,000 deep takes over a minute) and anchors with
//! aliases expand a few kilobytes into gigabytes, while openBF model files
//! are a few kilobytes deep four levels and use neither anchors nor
//! aliases. So: a size limit, a depth limit, and no anchors or aliases.
//!
//! May import: [`crate::error`].

/// The largest YAML model file read, in bytes (ADAN56, 77 vessels, is
/// 17 kB; 4 MiB is room for about 20,000 vessels).
pub const MAX_YAML_BYTES: u64 = 4 << 20;

/// The deepest nesting read: indentation levels, `- ` sequence entries
/// opened on one line, and `[` or `{` flow collections, together (openBF
/// files nest 4 deep).
pub const MAX_YAML_DEPTH: usize = 32;

/// Where and why a text is refused: (1-based line, reason).
pub(crate) type Refusal = (usize, String);

/// An error unless `text` is within [`MAX_YAML_DEPTH`] and has no anchor
/// (`&name`) or alias (`*name`) outside quotes and comments. (The size is
/// checked before the file is read.)
pub(crate) fn check(text: &str) -> Result<(), Refusal> {
    // indentation widths of the open block collections
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    for (k, line) in text.lines().enumerate() {
        let number = k + 1;
        let content = strip_comment(line);
        if content.trim().is_empty() {
            continue;
        }
        let indent = content.len() - content.trim_start_matches(' ').len();
        if flow == 0 {
            while indents.last().is_some_and(|&i| i >= indent) {
                indents.pop();
            }
            indents.push(indent);
        }
        let rest = content.trim_start_matches(' ');
        let dashes = count_entries(rest);
        let mut depth_here = flow;
        for (c, quoted) in unquoted(rest) {
            if quoted {
                continue;
            }
            match c {
                '[' | '{' => {
                    flow += 1;
                    depth_here = depth_here.max(flow);
                }
                ']' | '}' => flow = flow.saturating_sub(1),
                _ => {}
            }
        }
        let depth = indents.len() + dashes + depth_here;
        if depth > MAX_YAML_DEPTH {
            return Err((
                number,
                format!(
                    "the YAML nests {depth} levels deep here, deeper than the {MAX_YAML_DEPTH} \
                     levels a model file may have (openBF files nest 4)"
                ),
            ));
        }
        if let Some(token) = anchor_or_alias(rest) {
            return Err((
                number,
                format!(
                    "`{token}`: YAML anchors and aliases are not read (model files do not \
                     need them, and their expansion is unbounded); write the values out"
                ),
            ));
        }
    }
    Ok(())
}

/// The line without a comment (a `#` at its start or after white space,
/// outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut previous = ' ';
    for (i, (c, quoted)) in unquoted(line).enumerate() {
        if c == '#' && !quoted && previous.is_whitespace() {
            let byte = line.char_indices().nth(i).map_or(line.len(), |(b, _)| b);
            return &line[..byte];
        }
        previous = c;
    }
    line
}

/// The `- ` sequence entries that open at the start of `rest`.
fn count_entries(rest: &str) -> usize {
    let mut n = 0;
    let mut s = rest;
    while let Some(tail) = s.strip_prefix('-') {
        if tail.is_empty() || tail.starts_with(' ') {
            n += 1;
            s = tail.trim_start_matches(' ');
        } else {
            break;
        }
    }
    n
}

/// The characters of a line, each with whether it is inside a quoted
/// scalar (single or double quotes, with `\"` and `''` escapes).
fn unquoted(line: &str) -> impl Iterator<Item = (char, bool)> + '_ {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    line.chars().map(move |c| {
        let inside = quote.is_some();
        match quote {
            Some('"') if escaped => escaped = false,
            Some('"') if c == '\\' => escaped = true,
            Some(q) if c == q => quote = None,
            None if c == '"' || c == '\'' => quote = Some(c),
            _ => {}
        }
        (c, inside || quote.is_some())
    })
}

/// The first anchor or alias token of a line: `&` or `*` where a node may
/// start (the line's start, or after white space, `[`, `{` or `,`),
/// followed by a name character, outside quotes.
fn anchor_or_alias(rest: &str) -> Option<String> {
    let chars: Vec<(char, bool)> = unquoted(rest).collect();
    for (i, &(c, quoted)) in chars.iter().enumerate() {
        if quoted || !(c == '&' || c == '*') {
            continue;
        }
        let starts = i == 0 || matches!(chars[i - 1].0, ' ' | '\t' | '[' | '{' | ',');
        let named = chars
            .get(i + 1)
            .is_some_and(|&(n, _)| n.is_alphanumeric() || n == '_' || n == '-');
        if starts && named {
            let token: String = chars[i..]
                .iter()
                .map(|&(c, _)| c)
                .take_while(|c| !c.is_whitespace() && !matches!(c, ',' | ']' | '}'))
                .collect();
            return Some(token);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_files_pass_and_bombs_do_not() {
        let model = "project_name: x # a comment with & and *\nblood:\n  rho: 1060 \
                     # *not an alias\nnetwork:\n  - label: 'a & *b'\n    sn: 1\n    E: 5*10\n    \
                     list: [1, [2, 3]]\n";
        assert_eq!(check(model), Ok(()));
        let deep = format!("a: {}1{}\n", "[".repeat(40), "]".repeat(40));
        assert_eq!(check(&deep).unwrap_err().0, 1);
        let dashes = format!("a:\n  {}x\n", "- ".repeat(40));
        assert_eq!(check(&dashes).unwrap_err().0, 2);
        let mut indented = String::from("a:\n");
        for d in 1..40 {
            indented += &format!("{}- \n", "  ".repeat(d));
        }
        assert!(check(&indented).unwrap_err().1.contains("nests"));
        let bomb = "a: &a [1, 1]\nb: &b [*a, *a]\n";
        let (line, reason) = check(bomb).unwrap_err();
        assert_eq!(line, 1);
        assert!(reason.contains("`&a`"), "{reason}");
        assert!(check("a: [*x]\n").unwrap_err().1.contains("`*x`"));
        assert_eq!(check("a: \"quoted \\\" &x\"\n"), Ok(()));
    }
}
