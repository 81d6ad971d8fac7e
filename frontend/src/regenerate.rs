//! The regenerate link: `#prompt=…&seed=…&v=<model version>`. It needs no server storage:
//! generation is deterministic, so the same prompt, seed and version give the same sequence
//! byte for byte. This module writes and reads the fragment; the page acts on it.

use crate::seed::parse_seed;

/// What a regenerate link asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RegenerateLink {
    pub prompt: String,
    pub seed: u64,
    /// The model version that made the link (`Sequence.generator.version`).
    pub version: String,
}

/// Percent-encodes everything but RFC 3986's unreserved characters (UTF-8 bytes).
fn encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for b in text.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(char::from(b));
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Decodes `%XX` escapes (and `+` as a space, as forms write it); the result must be UTF-8.
fn decode(text: &str) -> Result<String, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = text
                    .get(i + 1..i + 3)
                    .and_then(|h| u8::from_str_radix(h, 16).ok())
                    .ok_or_else(|| "the link has a broken %-escape".to_string())?;
                out.push(hex);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).map_err(|_| "the link's text is not UTF-8".to_string())
}

/// The fragment (without `#`) of the link for `prompt`, `seed` and `version`.
pub fn fragment(prompt: &str, seed: u64, version: &str) -> String {
    format!(
        "prompt={}&seed={seed}&v={}",
        encode(prompt),
        encode(version)
    )
}

/// Reads a fragment (with or without the leading `#`). `Ok(None)` when it is not a
/// regenerate link (no `prompt`); an error when it is one but is broken.
pub fn parse(fragment: &str) -> Result<Option<RegenerateLink>, String> {
    let fragment = fragment.trim_start_matches('#');
    let mut prompt = None;
    let mut seed = None;
    let mut version = None;
    for pair in fragment.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        match key {
            "prompt" => prompt = Some(decode(value)?),
            "seed" => seed = Some(parse_seed(&decode(value)?)?),
            "v" => version = Some(decode(value)?),
            _ => {}
        }
    }
    let Some(prompt) = prompt else {
        return Ok(None);
    };
    if prompt.trim().is_empty() {
        return Err("the link has an empty prompt".to_string());
    }
    Ok(Some(RegenerateLink {
        prompt,
        seed: seed.ok_or_else(|| "the link has no seed".to_string())?,
        version: version.ok_or_else(|| "the link has no model version".to_string())?,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn links_round_trip_any_text() {
        for prompt in [
            "a person lifts the small box with both hands",
            "sit & stand #2 = 100% ok?",
            "ein Mensch hebt die Kiste – 箱を持ち上げる",
            "+plus+ and %41 literally",
        ] {
            let f = fragment(prompt, 42, "0.1.0");
            assert!(!f.contains(' ') && !f.contains('#'), "{f}");
            let link = parse(&format!("#{f}")).expect("parses").expect("a link");
            assert_eq!(link.prompt, prompt);
            assert_eq!(link.seed, 42);
            assert_eq!(link.version, "0.1.0");
        }
    }

    #[test]
    fn other_fragments_are_not_links_and_broken_links_say_why() {
        assert_eq!(parse(""), Ok(None));
        assert_eq!(parse("#section-2"), Ok(None));
        assert!(parse("prompt=box&v=0.1.0").unwrap_err().contains("seed"));
        assert!(parse("prompt=box&seed=1").unwrap_err().contains("version"));
        assert!(
            parse("prompt=box&seed=-3&v=1")
                .unwrap_err()
                .contains("seed")
        );
        assert!(
            parse("prompt=%E2%28&seed=1&v=1")
                .unwrap_err()
                .contains("UTF-8")
        );
        assert!(
            parse("prompt=%4&seed=1&v=1")
                .unwrap_err()
                .contains("escape")
        );
        assert!(
            parse("prompt=%20&seed=1&v=1")
                .unwrap_err()
                .contains("empty")
        );
    }
}
