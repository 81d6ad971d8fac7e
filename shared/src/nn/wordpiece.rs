//! BERT's uncased WordPiece tokenizer, reproducing what HF tokenizers does with the
//! `tokenizer.json` of all-MiniLM-L6-v2 (BertNormalizer, BertPreTokenizer, WordPiece model).
//!
//! Accent stripping covers Latin-1 and Latin Extended-A letters plus already-decomposed
//! combining marks; other scripts' precomposed accented letters are kept as they are.

use std::collections::HashMap;

use serde_json::Value;

use super::NnError;

/// A WordPiece vocabulary with the special tokens and limits of a BERT `tokenizer.json`.
#[derive(Debug, Clone)]
pub struct WordPiece {
    vocab: HashMap<String, u32>,
    /// Tokens matched verbatim in the raw text before normalisation (`[CLS]`, `[SEP]`, ...).
    added: Vec<(String, u32)>,
    unk: u32,
    cls: u32,
    sep: u32,
    prefix: String,
    max_word_chars: usize,
    max_id: u32,
}

impl WordPiece {
    /// Reads `model.vocab`, the unknown-token, continuation prefix and word-length settings, and
    /// the added tokens from the bytes of a HF `tokenizer.json` with a WordPiece model.
    pub fn from_tokenizer_json(bytes: &[u8]) -> Result<WordPiece, NnError> {
        let load = |m: String| NnError::Load(format!("tokenizer.json: {m}"));
        let json: Value = serde_json::from_slice(bytes).map_err(|e| load(e.to_string()))?;
        let model = json.get("model").ok_or_else(|| load("no `model`".into()))?;
        if let Some(kind) = model.get("type").and_then(Value::as_str)
            && kind != "WordPiece"
        {
            return Err(load(format!("model type is {kind}, expected WordPiece")));
        }
        let entries = model
            .get("vocab")
            .and_then(Value::as_object)
            .ok_or_else(|| load("no `model.vocab` object".into()))?;
        let mut vocab = HashMap::with_capacity(entries.len());
        for (token, id) in entries {
            let id = id
                .as_u64()
                .and_then(|i| u32::try_from(i).ok())
                .ok_or_else(|| load(format!("vocab id of {token:?} is not a u32")))?;
            vocab.insert(token.clone(), id);
        }
        let setting = |key: &str, default: &str| {
            model
                .get(key)
                .and_then(Value::as_str)
                .unwrap_or(default)
                .to_string()
        };
        let unk_token = setting("unk_token", "[UNK]");
        let prefix = setting("continuing_subword_prefix", "##");
        let max_word_chars = model
            .get("max_input_chars_per_word")
            .and_then(Value::as_u64)
            .and_then(|n| usize::try_from(n).ok())
            .unwrap_or(100);
        let id_of = |token: &str| {
            vocab
                .get(token)
                .copied()
                .ok_or_else(|| load(format!("vocab has no {token}")))
        };
        let (unk, cls, sep) = (id_of(&unk_token)?, id_of("[CLS]")?, id_of("[SEP]")?);

        let mut added = Vec::new();
        for token in json
            .get("added_tokens")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let content = token.get("content").and_then(Value::as_str);
            let id = token
                .get("id")
                .and_then(Value::as_u64)
                .and_then(|i| u32::try_from(i).ok());
            let normalized = token.get("normalized").and_then(Value::as_bool);
            match (content, id) {
                // Tokens matched after normalisation are not used by BERT files; skip them.
                (Some(content), Some(id)) if normalized != Some(true) && !content.is_empty() => {
                    added.push((content.to_string(), id));
                }
                (Some(_), Some(_)) => {}
                _ => return Err(load("an added token lacks `content` or `id`".into())),
            }
        }
        let max_id = vocab
            .values()
            .chain(added.iter().map(|(_, id)| id))
            .copied()
            .max()
            .unwrap_or(0);
        Ok(WordPiece {
            vocab,
            added,
            unk,
            cls,
            sep,
            prefix,
            max_word_chars,
            max_id,
        })
    }

    /// The largest id `encode` can return, to check it against an embedding table.
    pub fn max_id(&self) -> u32 {
        self.max_id
    }

    /// Token ids of `text`: `[CLS]`, the word pieces, `[SEP]`, keeping the first pieces so that
    /// the whole is at most `max_len` ids (as HF truncation does; `max_len < 2` cuts the specials).
    pub fn encode(&self, text: &str, max_len: usize) -> Vec<u32> {
        let budget = max_len.saturating_sub(2);
        let mut pieces = Vec::new();
        for (segment, added) in self.split_added(text) {
            if pieces.len() >= budget {
                break;
            }
            match added {
                Some(id) => pieces.push(id),
                None => self.push_segment(segment, budget, &mut pieces),
            }
        }
        pieces.truncate(budget);
        let mut ids = Vec::with_capacity(pieces.len() + 2);
        ids.push(self.cls);
        ids.extend(pieces);
        ids.push(self.sep);
        ids.truncate(max_len);
        ids
    }

    /// Splits raw `text` around the added tokens (leftmost, then longest match), pairing each
    /// added token with its id and each stretch of ordinary text with `None`.
    fn split_added<'t>(&self, text: &'t str) -> Vec<(&'t str, Option<u32>)> {
        let mut parts = Vec::new();
        let mut plain_start = 0;
        let mut at = 0;
        while let Some(rest) = text.get(at..) {
            let Some(c) = rest.chars().next() else { break };
            let matched = self
                .added
                .iter()
                .filter(|(content, _)| rest.starts_with(content.as_str()))
                .max_by_key(|(content, _)| content.len());
            match matched {
                Some((content, id)) => {
                    if let Some(plain) = text.get(plain_start..at) {
                        parts.push((plain, None));
                    }
                    parts.push((rest.get(..content.len()).unwrap_or_default(), Some(*id)));
                    at += content.len();
                    plain_start = at;
                }
                None => at += c.len_utf8(),
            }
        }
        if let Some(plain) = text.get(plain_start..) {
            parts.push((plain, None));
        }
        parts
    }

    /// Normalises and pre-tokenises a stretch of ordinary text, appending the word pieces of its
    /// words to `pieces` until it holds `budget` ids.
    fn push_segment(&self, segment: &str, budget: usize, pieces: &mut Vec<u32>) {
        let normalized = normalize(segment);
        for word in normalized.split(char::is_whitespace) {
            let mut start = 0;
            for (i, c) in word.char_indices() {
                if pieces.len() >= budget {
                    return;
                }
                if is_punctuation(c) {
                    if let Some(before) = word.get(start..i) {
                        self.push_word(before, pieces);
                    }
                    let end = i + c.len_utf8();
                    if let Some(punct) = word.get(i..end) {
                        self.push_word(punct, pieces);
                    }
                    start = end;
                }
            }
            if let Some(rest) = word.get(start..) {
                self.push_word(rest, pieces);
            }
        }
    }

    /// Greedy longest-match-first WordPiece of one word; `[UNK]` alone when some part of it has no
    /// match or it is longer than the word limit.
    fn push_word(&self, word: &str, pieces: &mut Vec<u32>) {
        if word.is_empty() {
            return;
        }
        if word.chars().count() > self.max_word_chars {
            pieces.push(self.unk);
            return;
        }
        let first = pieces.len();
        let mut key = String::with_capacity(word.len() + self.prefix.len());
        let mut start = 0;
        while let Some(rest) = word.get(start..).filter(|r| !r.is_empty()) {
            let longest = rest
                .char_indices()
                .rev()
                .map(|(i, c)| i + c.len_utf8())
                .find_map(|end| {
                    key.clear();
                    if start > 0 {
                        key.push_str(&self.prefix);
                    }
                    key.push_str(rest.get(..end)?);
                    self.vocab.get(key.as_str()).map(|&id| (id, end))
                });
            match longest {
                Some((id, end)) => {
                    pieces.push(id);
                    start += end;
                }
                None => {
                    pieces.truncate(first);
                    pieces.push(self.unk);
                    return;
                }
            }
        }
    }
}

/// BertNormalizer for an uncased model: drops control characters, turns whitespace into spaces,
/// puts spaces around CJK ideographs, strips accents, then lowercases (char by char).
fn normalize(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c == '\0' || c == '\u{FFFD}' || is_control(c) {
            continue;
        }
        if is_whitespace(c) {
            out.push(' ');
        } else if is_cjk(c) {
            out.push(' ');
            out.push(c);
            out.push(' ');
        } else if !is_combining_mark(c) {
            out.extend(strip_accent(c).to_lowercase());
        }
    }
    out
}

/// Whitespace as BERT counts it: tab, newline, carriage return and Unicode white space.
fn is_whitespace(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r') || c.is_whitespace()
}

/// Control characters as BERT counts them (Unicode Cc, Cf and Co, except tab and newlines).
fn is_control(c: char) -> bool {
    if matches!(c, '\t' | '\n' | '\r') {
        return false;
    }
    c.is_control()
        || matches!(
            u32::from(c),
            // Format characters (Cf).
            0x00AD
                | 0x0600..=0x0605
                | 0x061C
                | 0x06DD
                | 0x070F
                | 0x0890..=0x0891
                | 0x08E2
                | 0x180E
                | 0x200B..=0x200F
                | 0x202A..=0x202E
                | 0x2060..=0x2064
                | 0x2066..=0x206F
                | 0xFEFF
                | 0xFFF9..=0xFFFB
                | 0x110BD
                | 0x110CD
                | 0x13430..=0x13438
                | 0x1BCA0..=0x1BCA3
                | 0x1D173..=0x1D17A
                | 0xE0001
                | 0xE0020..=0xE007F
                // Private use (Co).
                | 0xE000..=0xF8FF
                | 0xF0000..=0xFFFFD
                | 0x100000..=0x10FFFD
        )
}

/// CJK ideographs, which BERT tokenises as words of their own.
fn is_cjk(c: char) -> bool {
    matches!(
        u32::from(c),
        0x4E00..=0x9FFF
            | 0x3400..=0x4DBF
            | 0x20000..=0x2A6DF
            | 0x2A700..=0x2B73F
            | 0x2B740..=0x2B81F
            | 0x2B920..=0x2CEAF
            | 0xF900..=0xFAFF
            | 0x2F800..=0x2FA1F
    )
}

/// Combining (non-spacing) diacritical marks, which accent stripping drops.
fn is_combining_mark(c: char) -> bool {
    matches!(
        u32::from(c),
        0x0300..=0x036F | 0x1AB0..=0x1ABD | 0x1DC0..=0x1DFF | 0x20D0..=0x20DC | 0xFE20..=0xFE2F
    )
}

/// The base letters of U+00C0..=U+017F after canonical decomposition and dropping marks; `.`
/// where the character has no decomposition (Æ, Ø, ß, Ł, Œ, ...) and stays as it is.
const LATIN_BASES: &str = concat!(
    "AAAAAA.CEEEEIIII.NOOOOO..UUUUY..aaaaaa.ceeeeiiii.nooooo..uuuuy.y", // U+00C0..=U+00FF
    "AaAaAaCcCcCcCcDd..EeEeEeEeEeGgGgGgGgHh..IiIiIiIiI...JjKk.LlLlLl.", // U+0100..=U+013F
    "...NnNnNn...OoOoOo..RrRrRrSsSsSsSsTtTt..UuUuUuUuUuUuWwYyYZzZzZz.", // U+0140..=U+017F
);

/// `c` without its accent when it is an accented Latin-1 or Latin Extended-A letter.
fn strip_accent(c: char) -> char {
    let Some(offset) = u32::from(c).checked_sub(0xC0) else {
        return c;
    };
    match usize::try_from(offset)
        .ok()
        .and_then(|i| LATIN_BASES.as_bytes().get(i))
    {
        Some(&base) if base != b'.' => char::from(base),
        _ => c,
    }
}

/// Punctuation as BERT splits on it: all ASCII punctuation (symbols such as `$` and `+`
/// included) and the Unicode punctuation (P*) of the Latin-1, Greek, general and supplemental
/// punctuation, CJK punctuation and fullwidth blocks.
fn is_punctuation(c: char) -> bool {
    c.is_ascii_punctuation()
        || matches!(
            u32::from(c),
            0x00A1
                | 0x00A7
                | 0x00AB
                | 0x00B6..=0x00B7
                | 0x00BB
                | 0x00BF
                | 0x037E
                | 0x0387
                | 0x2010..=0x2027
                | 0x2030..=0x2043
                | 0x2045..=0x2051
                | 0x2053..=0x205E
                | 0x2E00..=0x2E2E
                | 0x2E30..=0x2E4F
                | 0x2E52..=0x2E5D
                | 0x3001..=0x3003
                | 0x3008..=0x3011
                | 0x3014..=0x301F
                | 0x3030
                | 0x303D
                | 0xFE10..=0xFE19
                | 0xFE30..=0xFE52
                | 0xFE54..=0xFE61
                | 0xFE63
                | 0xFE68
                | 0xFE6A..=0xFE6B
                | 0xFF01..=0xFF03
                | 0xFF05..=0xFF0A
                | 0xFF0C..=0xFF0F
                | 0xFF1A..=0xFF1B
                | 0xFF1F..=0xFF20
                | 0xFF3B..=0xFF3D
                | 0xFF3F
                | 0xFF5B
                | 0xFF5D
                | 0xFF5F..=0xFF65
        )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latin_table_matches_its_code_points() {
        // 64 entries for U+00C0..=U+00FF and 128 for U+0100..=U+017F.
        assert_eq!(LATIN_BASES.len(), 0x180 - 0xC0);
        assert_eq!(strip_accent('À'), 'A');
        assert_eq!(strip_accent('ÿ'), 'y');
        assert_eq!(strip_accent('Ā'), 'A');
        assert_eq!(strip_accent('Ł'), 'Ł');
        assert_eq!(strip_accent('ń'), 'n');
        assert_eq!(strip_accent('ž'), 'z');
        assert_eq!(strip_accent('ſ'), 'ſ');
        assert_eq!(strip_accent('Æ'), 'Æ');
    }

    #[test]
    fn normalizes_like_bert() {
        assert_eq!(normalize("Café\tNAÏVE\u{200B}x e\u{301}"), "cafe naivex e");
        assert_eq!(normalize("a中b"), "a 中 b");
    }
}
