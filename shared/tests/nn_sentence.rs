//! The all-MiniLM-L6-v2 sentence encoder: the tokenizer gives HF tokenizers' ids, the
//! embeddings match an independent forward pass, similar sentences score higher than unrelated
//! ones, and bad files are errors, not panics.
#![cfg(feature = "nn")]

use std::path::PathBuf;
use std::sync::OnceLock;

use interdreamer_core::nn::NnError;
use interdreamer_core::nn::sentence::{SentenceEncoder, cosine};
use interdreamer_core::nn::wordpiece::WordPiece;

/// The model folder: `INTERDREAMER_ENCODER_DIR`, else `<target>/encoder/all-MiniLM-L6-v2`.
fn model_dir() -> PathBuf {
    if let Ok(dir) = std::env::var("INTERDREAMER_ENCODER_DIR") {
        return PathBuf::from(dir);
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target"));
    target.join("encoder/all-MiniLM-L6-v2")
}

fn read(name: &str) -> Vec<u8> {
    let path = model_dir().join(name);
    std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "cannot read {} ({e}): run `cargo xtask setup`, which fetches the sentence encoder, \
             or set INTERDREAMER_ENCODER_DIR to the all-MiniLM-L6-v2 folder",
            path.display()
        )
    })
}

fn tokenizer() -> WordPiece {
    WordPiece::from_tokenizer_json(&read("tokenizer.json")).expect("tokenizer.json loads")
}

/// The encoder, loaded once for all tests of this file.
fn encoder() -> &'static SentenceEncoder {
    static ENCODER: OnceLock<SentenceEncoder> = OnceLock::new();
    ENCODER.get_or_init(|| {
        SentenceEncoder::from_bytes(&read("model.safetensors"), &read("tokenizer.json"))
            .expect("the model loads")
    })
}

/// Token ids from HF tokenizers 0.22.2 (Python) on this model's tokenizer.json, with padding and
/// truncation turned off.
const REFERENCE_IDS: &[(&str, &[u32])] = &[
    (
        "A person picks up the box.",
        &[101, 1037, 2711, 11214, 2039, 1996, 3482, 1012, 102],
    ),
    (
        "Café naïve résumé, Ångström and São Paulo!",
        &[
            101, 7668, 15743, 13746, 1010, 17076, 15687, 1998, 7509, 9094, 999, 102,
        ],
    ),
    (
        "The well-known actor's \"quick\" jump (over 3.5 m) costs $20, 100% sure?",
        &[
            101, 1996, 2092, 1011, 2124, 3364, 1005, 1055, 1000, 4248, 1000, 5376, 1006, 2058,
            1017, 1012, 1019, 1049, 1007, 5366, 1002, 2322, 1010, 2531, 1003, 2469, 1029, 102,
        ],
    ),
    (
        "Supercalifragilisticexpialidocious antidisestablishmentarianism",
        &[
            101, 3565, 9289, 10128, 29181, 24411, 4588, 10288, 19312, 21273, 10085, 6313, 3424,
            10521, 4355, 7875, 13602, 3672, 12199, 2964, 102,
        ],
    ),
    (
        "HELLO World, Mr. O'Neil doesn't pick it UP.",
        &[
            101, 7592, 2088, 1010, 2720, 1012, 1051, 1005, 6606, 2987, 1005, 1056, 4060, 2009,
            2039, 1012, 102,
        ],
    ),
    (
        "He turns off the light, sits down and looks around...",
        &[
            101, 2002, 4332, 2125, 1996, 2422, 1010, 7719, 2091, 1998, 3504, 2105, 1012, 1012,
            1012, 102,
        ],
    ),
    (
        "Numbers: 1234567 3.14159 2nd 10th 1,000,000",
        &[
            101, 3616, 1024, 13138, 19961, 2575, 2581, 1017, 1012, 15471, 28154, 3416, 6049, 1015,
            1010, 2199, 1010, 2199, 102,
        ],
    ),
    (
        "Tabs\tand\nnewlines\r\n  and   spaces",
        &[101, 21628, 2015, 1998, 2047, 12735, 1998, 7258, 102],
    ),
    (
        "中文字符 and 日本語 mixed — with “quotes” and… ellipsis",
        &[
            101, 1746, 1861, 100, 100, 1998, 1864, 1876, 1950, 3816, 1517, 2007, 1523, 16614, 1524,
            1998, 1529, 3449, 15000, 6190, 102,
        ],
    ),
    (
        "xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx",
        &[101, 100, 102],
    ),
    (
        "Łódź Œuvre straße ĳssel İstanbul",
        &[101, 17814, 1107, 2226, 12229, 2358, 27807, 100, 9960, 102],
    ),
    (
        "emoji 🙂 ok [SEP] inside [MASK] text",
        &[101, 7861, 29147, 2072, 100, 7929, 102, 2503, 103, 3793, 102],
    ),
    ("", &[101, 102]),
    (
        "zero\u{200B}width soft\u{00AD}hyphen e\u{0301}",
        &[
            101, 5717, 9148, 11927, 2232, 3730, 10536, 8458, 2368, 1041, 102,
        ],
    ),
];

#[test]
fn tokenizer_matches_hf_tokenizers() {
    let tok = tokenizer();
    for (text, want) in REFERENCE_IDS {
        assert_eq!(tok.encode(text, 512), *want, "ids of {text:?}");
    }
}

#[test]
fn tokenizer_truncates_keeping_cls_and_sep() {
    let tok = tokenizer();
    let long = "the person picks up the box and puts it down again. ".repeat(60);
    let full = tok.encode(&long, 10_000);
    assert!(full.len() > 256, "{} ids", full.len());
    let cut = tok.encode(&long, 256);
    assert_eq!(cut.len(), 256);
    assert_eq!(cut.first(), Some(&101));
    assert_eq!(cut.last(), Some(&102));
    assert_eq!(cut[..255], full[..255]);
    assert_eq!(tok.encode("a person", 1), vec![101]);
    assert!(tok.encode("a person", 0).is_empty());
}

/// The first 8 values of the embeddings from an independent NumPy 2.4.6 forward pass (float64,
/// weights read with safetensors 0.8.0, ids from HF tokenizers 0.22.2).
const REFERENCE_EMBEDDINGS: &[(&str, [f32; 8])] = &[
    (
        "A person picks up the box.",
        [
            -0.063427, 0.065283, -0.020713, 0.031208, -0.009636, 0.002536, 0.106013, -0.019976,
        ],
    ),
    (
        "The woman waves hello to her friend.",
        [
            -0.027420, 0.032715, 0.067817, -0.012221, 0.016437, -0.074049, -0.005627, -0.011791,
        ],
    ),
    (
        "Café naïve résumé, Ångström and São Paulo!",
        [
            0.027652, -0.046729, 0.016854, 0.082892, 0.043159, 0.057768, -0.062599, -0.040818,
        ],
    ),
];

#[test]
fn embeddings_match_an_independent_forward_pass() {
    let enc = encoder();
    for (text, want) in REFERENCE_EMBEDDINGS {
        let got = enc.encode(text);
        assert_eq!(got.len(), SentenceEncoder::DIM);
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!((g - w).abs() < 1e-4, "{text:?}[{i}]: {g} vs {w}");
        }
    }
    // The same pair's similarity from the reference, 0.036801.
    let (a, b) = (
        enc.encode(REFERENCE_EMBEDDINGS[0].0),
        enc.encode(REFERENCE_EMBEDDINGS[1].0),
    );
    assert!(
        (cosine(&a, &b) - 0.036801).abs() < 1e-4,
        "{}",
        cosine(&a, &b)
    );
}

#[test]
fn similar_sentences_are_closer_than_unrelated_ones() {
    let enc = encoder();
    let triples = [
        (
            "a person jumps over the box",
            "a person hops over the box",
            "a person reads a newspaper",
        ),
        (
            "a man waves at his friend",
            "a man greets his friend",
            "a man eats a sandwich",
        ),
        (
            "she lifts the chair",
            "she raises the chair",
            "she sleeps on the bed",
        ),
        (
            "a person picks up the cup",
            "a person grabs the cup",
            "a person sits on the sofa",
        ),
        (
            "the boy kicks the ball",
            "the boy boots the football",
            "the boy writes a letter",
        ),
    ];
    for (anchor, similar, unrelated) in triples {
        let e = enc.encode_batch(&[anchor, similar, unrelated]);
        let (near, far) = (cosine(&e[0], &e[1]), cosine(&e[0], &e[2]));
        assert!(
            near > far + 0.2,
            "{anchor:?}: {similar:?} {near} vs {unrelated:?} {far}"
        );
    }
}

#[test]
fn embeddings_are_unit_length_and_deterministic() {
    let enc = encoder();
    let long = "a person walks to the table, picks up the cup and drinks. ".repeat(40);
    for text in ["a person sits down", "", "!!!", long.as_str()] {
        let e = enc.encode(text);
        assert_eq!(e.len(), SentenceEncoder::DIM);
        assert!(e.iter().all(|v| v.is_finite()), "{text:?}");
        let norm = e.iter().map(|v| v * v).sum::<f32>().sqrt();
        assert!((norm - 1.0).abs() < 1e-5, "{text:?}: norm {norm}");
        let again = enc.encode(text);
        assert!(
            e.iter()
                .zip(&again)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "{text:?} differs between runs"
        );
        assert!((cosine(&e, &e) - 1.0).abs() < 1e-5);
    }
    assert_eq!(
        enc.encode_batch(&["a", "b"]),
        vec![enc.encode("a"), enc.encode("b")]
    );
    assert_eq!(cosine(&[1.0, 0.0], &[0.0, 0.0]), 0.0);
    assert_eq!(cosine(&[1.0, 0.0], &[1.0]), 0.0);
}

/// `bytes` (a safetensors file) with its JSON header edited by `edit`; the data offsets count
/// from the end of the header, so the header may change length.
fn with_header_edit(bytes: &[u8], edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let len = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + len]).unwrap();
    edit(&mut header);
    let text = serde_json::to_vec(&header).unwrap();
    let mut out = (text.len() as u64).to_le_bytes().to_vec();
    out.extend(text);
    out.extend(&bytes[8 + len..]);
    out
}

#[test]
fn loads_tensor_names_with_a_bert_prefix() {
    let model = with_header_edit(&read("model.safetensors"), |h| {
        let map = std::mem::take(h.as_object_mut().unwrap());
        *h = map
            .into_iter()
            .map(|(k, v)| match k.as_str() {
                "__metadata__" => (k, v),
                _ => (format!("bert.{k}"), v),
            })
            .collect();
    });
    let prefixed = SentenceEncoder::from_bytes(&model, &read("tokenizer.json")).expect("loads");
    let text = "a person picks up the box";
    assert_eq!(prefixed.encode(text), encoder().encode(text));
}

#[test]
fn bad_files_are_errors_not_panics() {
    let model = read("model.safetensors");
    let tokens = read("tokenizer.json");
    let load = |bytes: &[u8]| SentenceEncoder::from_bytes(bytes, &tokens);
    let name = "encoder.layer.3.intermediate.dense.weight";

    assert!(matches!(load(&[]), Err(NnError::Load(_))));
    assert!(matches!(load(&model[..1000]), Err(NnError::Load(_))));
    assert!(matches!(
        load(&model[..model.len() / 2]),
        Err(NnError::Load(_))
    ));
    let mut huge = model.clone();
    huge[..8].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(matches!(load(&huge), Err(NnError::Load(_))));

    let reshaped = with_header_edit(&model, |h| {
        h[name]["shape"] = serde_json::json!([384, 1536])
    });
    match load(&reshaped) {
        Err(NnError::Shape(m)) => assert!(m.contains(name), "{m}"),
        other => panic!("wrong shape loaded: {other:?}"),
    }
    let missing = with_header_edit(&model, |h| {
        let entry = h.as_object_mut().unwrap().remove(name).unwrap();
        h["renamed.weight"] = entry;
    });
    match load(&missing) {
        Err(NnError::Load(m)) => assert!(m.contains(name) && m.contains("missing"), "{m}"),
        other => panic!("missing tensor loaded: {other:?}"),
    }
    let retyped = with_header_edit(&model, |h| h[name]["dtype"] = serde_json::json!("F16"));
    assert!(matches!(load(&retyped), Err(NnError::Load(_))));
    let short = with_header_edit(&model, |h| {
        h[name]["data_offsets"] = serde_json::json!([0, 8])
    });
    assert!(matches!(load(&short), Err(NnError::Load(_))));
    let last = "encoder.layer.5.output.dense.weight";
    let outside = with_header_edit(&model, |h| {
        h[last]["data_offsets"] = serde_json::json!([88906304, 91265600])
    });
    match load(&outside) {
        Err(NnError::Load(m)) => assert!(m.contains(last) && m.contains("outside"), "{m}"),
        other => panic!("tensor outside the file loaded: {other:?}"),
    }

    assert!(matches!(
        SentenceEncoder::from_bytes(&model, b"{}"),
        Err(NnError::Load(_))
    ));
    assert!(matches!(
        SentenceEncoder::from_bytes(&model, &tokens[..tokens.len() / 2]),
        Err(NnError::Load(_))
    ));
}
