//! Text from outside (file names, values, the command line) made safe for what we write: one
//! function per format, so that no control character ever reaches a written file or the
//! terminal raw.
//!
//! - [`one_line`]: one line of a comment (RAPID `!`, CSV `#`) or of a terminal message: every
//!   control character, and the Unicode line and paragraph separators, shown as an escape
//!   (`\n`, `\x1b`, `\u{2028}`), so the text can never end the comment and start a line of code,
//!   or move the terminal's cursor.
//! - [`shell_word`] and [`shell_command`]: a command as a user can paste it into a POSIX shell:
//!   plain words bare, others in single quotes, words with control characters in bash's
//!   `$'...'` form; never a raw control character.
//!
//! - [`toml_string`]: a TOML basic string, quoted, with TOML's own escapes (`\"`, `\\`,
//!   `\n`, `\uXXXX`): read back, it is the text given, and it can never end the string.
//!
//! HTML is escaped by the report's own writer (`basepos_report`), which also leaves no control
//! character raw.

use std::borrow::Cow;
use std::ffi::OsStr;
use std::fmt::Write as _;

/// Whether `c` must not appear raw in a line we write.
fn is_unsafe(c: char) -> bool {
    c.is_control() || matches!(c, '\u{2028}' | '\u{2029}')
}

/// `c` as a visible escape.
fn escaped(c: char, out: &mut String) {
    match c {
        '\n' => out.push_str("\\n"),
        '\r' => out.push_str("\\r"),
        '\t' => out.push_str("\\t"),
        c if (c as u32) < 0x100 => {
            let _ = write!(out, "\\x{:02x}", c as u32);
        }
        c => {
            let _ = write!(out, "\\u{{{:x}}}", c as u32);
        }
    }
}

/// `s` with every character `unsafe_here` says must not stay raw shown as an escape.
fn escaping(s: &str, unsafe_here: impl Fn(char) -> bool) -> Cow<'_, str> {
    if !s.chars().any(&unsafe_here) {
        return Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if unsafe_here(c) {
            escaped(c, &mut out);
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// One line of text for a comment in a file we write (RAPID `!`, CSV `#`) or a message on the
/// terminal: every control character shown as an escape, so none stays raw.
pub fn one_line(s: &str) -> Cow<'_, str> {
    escaping(s, is_unsafe)
}

/// `s` as a TOML basic string, quotes included (TOML 1.0, section "String").
pub fn toml_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if is_unsafe(c) => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Text of several lines for the terminal (a command's answer): each line as [`one_line`]
/// makes it, the line breaks and tabs kept, so a name in it (a mesh file's, a robot's) can
/// never move the cursor or clear the screen.
pub fn lines(s: &str) -> Cow<'_, str> {
    escaping(s, |c| is_unsafe(c) && c != '\n' && c != '\t')
}

/// Characters a shell word may hold without quotes.
fn is_plain(c: char) -> bool {
    c.is_ascii_alphanumeric() || "%+,-./:=@_".contains(c)
}

/// One word of a command line, quoted for a POSIX shell (bash's `$'...'` where it holds a
/// control character). Not valid UTF-8 is shown lossily.
pub fn shell_word(word: &OsStr) -> String {
    let w = word.to_string_lossy();
    if !w.is_empty() && w.chars().all(is_plain) {
        return w.into_owned();
    }
    if !w.chars().any(is_unsafe) {
        return format!("'{}'", w.replace('\'', "'\\''"));
    }
    let mut out = String::from("$'");
    for c in w.chars() {
        match c {
            '\'' => out.push_str("\\'"),
            '\\' => out.push_str("\\\\"),
            c if is_unsafe(c) => escaped(c, &mut out),
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

/// A whole command line, each word quoted by [`shell_word`], joined by spaces.
pub fn shell_command<I, S>(words: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    words
        .into_iter()
        .map(|w| shell_word(w.as_ref()))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toml_string_cannot_end_itself_or_hold_a_raw_control_character() {
        assert_eq!(toml_string("joint_1"), "\"joint_1\"");
        assert_eq!(
            toml_string("j1\nik = \"numeric\"\\\u{1b}"),
            "\"j1\\nik = \\\"numeric\\\"\\\\\\u001B\""
        );
    }

    #[test]
    fn a_line_holds_no_line_break_or_escape_sequence() {
        let evil = "a\nENDMODULE\r\nMODULE evil\u{1b}[2J\0\u{2028}\u{85}";
        let c = one_line(evil);
        assert!(!c.chars().any(is_unsafe), "{c}");
        assert_eq!(
            c,
            "a\\nENDMODULE\\r\\nMODULE evil\\x1b[2J\\x00\\u{2028}\\x85"
        );
        assert!(matches!(one_line("plain text"), Cow::Borrowed(_)));
    }

    #[test]
    fn shell_words_quote_what_a_shell_would_split_or_expand() {
        assert_eq!(shell_word(OsStr::new("--platform=-1,2")), "--platform=-1,2");
        assert_eq!(shell_word(OsStr::new("my file.csv")), "'my file.csv'");
        assert_eq!(shell_word(OsStr::new("it's")), "'it'\\''s'");
        assert_eq!(shell_word(OsStr::new("")), "''");
        assert_eq!(shell_word(OsStr::new("$HOME")), "'$HOME'");
        assert_eq!(shell_word(OsStr::new("a\nb'\\")), "$'a\\nb\\'\\\\'");
        assert_eq!(
            shell_command(["basepos", "plan", "a b.csv"]),
            "basepos plan 'a b.csv'"
        );
    }
}
