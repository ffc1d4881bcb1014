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
/// checked before the file is read.) The scan errs on the safe side: it
/// takes every `[` and `{` outside quotes for a flow collection and counts
/// indentation inside flow collections too, so a pathological valid file
/// may be refused, but no nesting the parser sees goes uncounted.
pub(crate) fn check(text: &str) -> Result<(), Refusal> {
    let mut scan = Scan::default();
    for (k, line) in text.lines().enumerate() {
        scan.line(line, k + 1)?;
    }
    Ok(())
}

/// The scanner's state across lines: open block indentations, open flow
/// collections, and the quote a multi-line scalar is in.
#[derive(Default)]
struct Scan {
    indents: Vec<usize>,
    flow: usize,
    quote: Option<char>,
}

impl Scan {
    fn line(&mut self, line: &str, number: usize) -> Result<(), Refusal> {
        let chars: Vec<char> = line.chars().collect();
        let indent = chars
            .iter()
            .take_while(|c| **c == ' ' || **c == '\t')
            .count();
        let blank = chars[indent..].is_empty() || (self.quote.is_none() && chars[indent] == '#');
        if blank {
            return Ok(());
        }
        if self.quote.is_none() {
            while self.indents.last().is_some_and(|&i| i >= indent) {
                self.indents.pop();
            }
            self.indents.push(indent);
        }
        // `- ` and `? ` entries opened at the start of the line
        let mut entries = 0;
        let mut i = indent;
        if self.quote.is_none() {
            while i < chars.len()
                && matches!(chars[i], '-' | '?')
                && chars.get(i + 1).is_none_or(|c| *c == ' ' || *c == '\t')
            {
                entries += 1;
                i += 1;
                while i < chars.len() && (chars[i] == ' ' || chars[i] == '\t') {
                    i += 1;
                }
            }
        }
        let mut deepest = self.flow;
        let mut escaped = false;
        for j in indent..chars.len() {
            let c = chars[j];
            let previous = if j == 0 { ' ' } else { chars[j - 1] };
            let token_start = j == indent || matches!(previous, ' ' | '\t' | '[' | '{' | ',' | ':');
            match self.quote {
                Some('"') if escaped => escaped = false,
                Some('"') if c == '\\' => escaped = true,
                Some(q) if c == q => self.quote = None,
                Some(_) => {}
                None => match c {
                    '#' if previous == ' ' || previous == '\t' => break,
                    '"' | '\'' if token_start => self.quote = Some(c),
                    '[' | '{' => {
                        self.flow += 1;
                        deepest = deepest.max(self.flow);
                    }
                    ']' | '}' => self.flow = self.flow.saturating_sub(1),
                    '&' | '*' if token_start => {
                        let named = chars
                            .get(j + 1)
                            .is_some_and(|n| n.is_alphanumeric() || *n == '_' || *n == '-');
                        if named {
                            let token: String = chars[j..]
                                .iter()
                                .take_while(|c| !c.is_whitespace() && !matches!(c, ',' | ']' | '}'))
                                .collect();
                            return Err((
                                number,
                                format!(
                                    "`{token}`: YAML anchors and aliases are not read (model \
                                     files do not need them, and their expansion is \
                                     unbounded); write the values out"
                                ),
                            ));
                        }
                    }
                    _ => {}
                },
            }
        }
        let depth = self.indents.len() + entries + deepest;
        if depth > MAX_YAML_DEPTH {
            return Err((
                number,
                format!(
                    "the YAML nests {depth} levels deep here, deeper than the {MAX_YAML_DEPTH} \
                     levels a model file may have (openBF files nest 4)"
                ),
            ));
        }
        Ok(())
    }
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
        // what once slipped through: a quote inside a word, `? ` keys, an
        // alias after `:`, a quoted scalar over two lines, an unclosed `[`
        assert!(check("a: [x'y, &b [*a, *a]]\n").is_err());
        let deep_in_word = format!("a: [x'y, {}1{}]\n", "[".repeat(40), "]".repeat(40));
        assert!(check(&deep_in_word).is_err());
        assert!(check(&format!("{}x\n", "? ".repeat(40))).is_err());
        assert!(check("a: {\"k\":*a}\n").is_err());
        assert!(check("a: \"two\n  lines\" \nb: *c\n").is_err());
        let mut frozen = String::from("label: a[\n");
        for d in 1..40 {
            frozen += &format!("{}b:\n", "  ".repeat(d));
        }
        assert!(check(&frozen).is_err());
        // and what must still pass: apostrophes in words and comments
        assert_eq!(check("label: Jane's vessel # it's *v2*\n"), Ok(()));
    }
}
