//! Names in a module: a name from outside (the gun's signal) must be a RAPID identifier, not a
//! reserved word, and not a name the module declares itself.

use basepos_outfile::escape::one_line;

use crate::RapidError;

/// RAPID's reserved words (ABB, Technical reference manual RAPID kernel, "Reserved words"):
/// no identifier may be one, in any case.
const RESERVED_WORDS: [&str; 58] = [
    "ALIAS",
    "AND",
    "BACKWARD",
    "CASE",
    "CONNECT",
    "CONST",
    "DEFAULT",
    "DIV",
    "DO",
    "ELSE",
    "ELSEIF",
    "ENDFOR",
    "ENDFUNC",
    "ENDIF",
    "ENDMODULE",
    "ENDPROC",
    "ENDRECORD",
    "ENDTEST",
    "ENDTRAP",
    "ENDWHILE",
    "ERROR",
    "EXIT",
    "FALSE",
    "FOR",
    "FROM",
    "FUNC",
    "GOTO",
    "IF",
    "INOUT",
    "LOCAL",
    "MOD",
    "MODULE",
    "NOSTEPIN",
    "NOT",
    "NOVIEW",
    "OR",
    "PERS",
    "PROC",
    "RAISE",
    "READONLY",
    "RECORD",
    "RETRY",
    "RETURN",
    "STEP",
    "SYSMODULE",
    "TEST",
    "THEN",
    "TO",
    "TRAP",
    "TRUE",
    "TRYNEXT",
    "UNDO",
    "VAR",
    "VIEWONLY",
    "WHILE",
    "WITH",
    "XOR",
    "ERRNO",
];

/// The names a module declares itself (a gun signal of one of these names would clash).
const MODULE_NAMES: [&str; 9] = [
    "main",
    "gunOn",
    "gunOnStart",
    "gunOff",
    "tGun",
    "wCell",
    "vPaint",
    "jStart",
    "BasePos",
];

/// A RAPID identifier: a letter, then letters, digits or `_`, at most 32 characters; not a
/// reserved word nor a name the module declares (RAPID names are case-insensitive), nor a
/// target's name (`pNNNN`, `pRunInNN`, `pRunOutNN`).
pub fn identifier(text: &str) -> Result<String, RapidError> {
    let ok = text.len() <= 32
        && text.starts_with(|c: char| c.is_ascii_alphabetic())
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ok {
        return Err(RapidError::NotAnIdentifier(one_line(text).into_owned()));
    }
    let same = |w: &&str| w.eq_ignore_ascii_case(text);
    if RESERVED_WORDS.iter().any(same) {
        return Err(RapidError::ReservedWord(text.to_string()));
    }
    let lower = text.to_ascii_lowercase();
    let target = ["prunin", "prunout", "p", "station"].iter().any(|p| {
        lower
            .strip_prefix(p)
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
    });
    if MODULE_NAMES.iter().any(same) || target {
        return Err(RapidError::NameOfTheModule(text.to_string()));
    }
    Ok(text.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gun_signal_is_no_reserved_word_nor_a_name_of_the_module() {
        for good in ["doGunOn", "do_Gun2", "Station", "p12a", "stationGun"] {
            assert_eq!(identifier(good).as_deref(), Ok(good));
        }
        for reserved in ["ENDMODULE", "var", "AND", "If", "TRUE"] {
            let e = identifier(reserved).unwrap_err().to_string();
            assert!(e.contains("reserved word"), "{e}");
        }
        for own in ["gunOn", "TGUN", "main", "p0012", "pRunIn03", "Station01"] {
            let e = identifier(own).unwrap_err().to_string();
            assert!(e.contains("the module declares itself"), "{own}: {e}");
        }
    }
}
