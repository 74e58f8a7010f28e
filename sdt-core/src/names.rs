//! Names as a user types them: the suggestion for a misspelled one
//! ("did you mean `theta`?"), shared by model files, the macro and the CLI.
//! What a name must be is [`crate::codegen::identifiers`].

/// Edit distance between `a` and `b` with adjacent transpositions counted
/// as one edit (optimal string alignment), on Unicode scalar values.
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    // rows[i][j]: distance between a[..i] and b[..j]; three rows suffice.
    let mut prev2 = vec![0usize; b.len() + 1];
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    let mut cur = vec![0usize; b.len() + 1];
    for i in 1..=a.len() {
        cur[0] = i;
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (prev[j] + 1).min(cur[j - 1] + 1).min(prev[j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(prev2[j - 2] + 1);
            }
            cur[j] = d;
        }
        std::mem::swap(&mut prev2, &mut prev);
        std::mem::swap(&mut prev, &mut cur);
    }
    prev[b.len()]
}

/// The candidate closest to `name`, if it is close enough to be a typo: at
/// most a third of the name's length in edits (at least one), or equal to
/// it ignoring ASCII case. Ties go to the first candidate.
pub(crate) fn suggest<'a, I>(name: &str, candidates: I) -> Option<&'a str>
where
    I: IntoIterator<Item = &'a str>,
{
    let limit = (name.chars().count() / 3).max(1);
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        if c == name {
            continue;
        }
        let d = if c.eq_ignore_ascii_case(name) {
            0
        } else {
            edit_distance(name, c)
        };
        if d <= limit && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| c)
}

/// `"; did you mean `x`?"` when a candidate is close to `name`, else `""`:
/// to append to an "unknown name" message.
pub fn did_you_mean<'a, I>(name: &str, candidates: I) -> String
where
    I: IntoIterator<Item = &'a str>,
{
    match suggest(name, candidates) {
        Some(c) => format!("; did you mean `{c}`?"),
        None => String::new(),
    }
}

/// At most `max` characters of a text the user wrote, for an error message
/// of one line: control characters escaped (`\n`, `\0`), longer texts cut,
/// with their length said.
pub(crate) fn echo(text: &str, max: usize) -> String {
    let n = text.chars().count();
    let shown: String = text
        .chars()
        .take(max)
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect();
    if n > max {
        format!("{shown}... ({n} characters)")
    } else {
        shown
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echoes_are_cut() {
        assert_eq!(echo("abc", 200), "abc");
        assert_eq!(echo("a\nb\0", 200), "a\\nb\\0");
        let e = echo(&"1 + ".repeat(100), 200);
        assert!(
            e.ends_with("... (400 characters)") && e.chars().count() < 230,
            "{e}"
        );
    }

    #[test]
    fn distances() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("theta", "theta"), 0);
        assert_eq!(edit_distance("thetta", "theta"), 1);
        assert_eq!(edit_distance("thtea", "theta"), 1); // transposition
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
    }

    #[test]
    fn suggestions() {
        let names = ["theta", "m_hub", "sadm1", "sadm2"];
        assert_eq!(suggest("thetta", names), Some("theta"));
        assert_eq!(suggest("M_HUB", names), Some("m_hub"));
        assert_eq!(suggest("sadm3", names), Some("sadm1"));
        assert_eq!(suggest("omega", names), None);
        assert_eq!(suggest("x", ["y"]), Some("y"));
        assert_eq!(
            did_you_mean("thetta", names),
            "; did you mean `theta`?".to_string()
        );
        assert_eq!(did_you_mean("zzz", names), "");
    }
}
