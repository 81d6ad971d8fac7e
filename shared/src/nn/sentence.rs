//! all-MiniLM-L6-v2 sentence embeddings in pure Rust: WordPiece ids through a 6-layer BERT,
//! mean pooled over the tokens and L2-normalised, as sentence-transformers computes them.
//!
//! Weights come from the model's `model.safetensors` (f32); products run on ndarray's sgemm.

use serde_json::Value;
use tract_onnx::prelude::tract_ndarray::{Array1, Array2, Axis, s};

use super::NnError;
use super::wordpiece::WordPiece;

const LAYERS: usize = 6;
const HEADS: usize = 12;
const HEAD_DIM: usize = SentenceEncoder::DIM / HEADS;
const FFN_DIM: usize = 1536;
const LAYER_NORM_EPS: f32 = 1e-12;
/// The largest safetensors JSON header accepted (the format's own limit).
const MAX_HEADER_BYTES: u64 = 100 << 20;

/// A sentence encoder: the tokenizer and the BERT weights, pre-transposed for `x · W`.
pub struct SentenceEncoder {
    tokenizer: WordPiece,
    /// `[vocab, DIM]` row-major.
    word: Vec<f32>,
    /// `[positions, DIM]` row-major.
    position: Vec<f32>,
    /// Row 0 of the token-type table (every token is of type 0).
    token_type: Array1<f32>,
    embed_norm: LayerNorm,
    layers: Vec<Layer>,
}

impl std::fmt::Debug for SentenceEncoder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SentenceEncoder")
            .field("vocab", &(self.word.len() / Self::DIM))
            .field("layers", &self.layers.len())
            .finish_non_exhaustive()
    }
}

/// A dense layer, `x · w + b` with `w` stored `[in, out]`.
struct Linear {
    w: Array2<f32>,
    b: Array1<f32>,
}

impl Linear {
    fn apply(&self, x: &Array2<f32>) -> Array2<f32> {
        x.dot(&self.w) + &self.b
    }
}

/// Layer normalisation over the hidden axis.
struct LayerNorm {
    gamma: Array1<f32>,
    beta: Array1<f32>,
}

impl LayerNorm {
    fn apply(&self, x: &mut Array2<f32>) {
        let n = x.ncols() as f32;
        for mut row in x.rows_mut() {
            let mean = row.sum() / n;
            let var = row.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / n;
            let inv = 1.0 / libm::sqrtf(var + LAYER_NORM_EPS);
            for ((v, g), b) in row.iter_mut().zip(&self.gamma).zip(&self.beta) {
                *v = (*v - mean) * inv * g + b;
            }
        }
    }
}

/// One post-LN transformer layer: self-attention then the feed-forward block.
struct Layer {
    query: Linear,
    key: Linear,
    value: Linear,
    attn_out: Linear,
    attn_norm: LayerNorm,
    ffn_in: Linear,
    ffn_out: Linear,
    ffn_norm: LayerNorm,
}

impl Layer {
    fn apply(&self, x: &mut Array2<f32>) {
        let attended = self.attention(x);
        *x += &attended;
        self.attn_norm.apply(x);
        let mut hidden = self.ffn_in.apply(x);
        hidden.mapv_inplace(gelu);
        *x += &self.ffn_out.apply(&hidden);
        self.ffn_norm.apply(x);
    }

    /// Multi-head self-attention over all tokens, `softmax(Q Kᵀ / √d) V` per head.
    fn attention(&self, x: &Array2<f32>) -> Array2<f32> {
        let (q, k, v) = (self.query.apply(x), self.key.apply(x), self.value.apply(x));
        let scale = libm::sqrtf(HEAD_DIM as f32);
        let mut context = Array2::<f32>::zeros(x.raw_dim());
        for head in 0..HEADS {
            let cols = s![.., head * HEAD_DIM..(head + 1) * HEAD_DIM];
            let mut scores = q.slice(cols).dot(&k.slice(cols).t()) / scale;
            for mut row in scores.rows_mut() {
                let max = row.fold(f32::NEG_INFINITY, |m, &v| m.max(v));
                row.mapv_inplace(|v| libm::expf(v - max));
                let sum = row.sum();
                row.mapv_inplace(|v| v / sum);
            }
            context.slice_mut(cols).assign(&scores.dot(&v.slice(cols)));
        }
        self.attn_out.apply(&context)
    }
}

/// GELU in its exact form, `x Φ(x)`.
fn gelu(x: f32) -> f32 {
    0.5 * x * (1.0 + libm::erff(x * std::f32::consts::FRAC_1_SQRT_2))
}

impl SentenceEncoder {
    /// The embedding width.
    pub const DIM: usize = 384;
    /// The most tokens a text is encoded with, `[CLS]` and `[SEP]` included (sentence-transformers'
    /// `max_seq_length`); longer texts are truncated.
    pub const MAX_TOKENS: usize = 256;

    /// Loads the model from the bytes of its `model.safetensors` (f32 BertModel weights, with or
    /// without a `bert.` prefix) and `tokenizer.json`, checking every tensor used.
    pub fn from_bytes(safetensors: &[u8], tokenizer_json: &[u8]) -> Result<Self, NnError> {
        let tokenizer = WordPiece::from_tokenizer_json(tokenizer_json)?;
        let tensors = SafeTensors::parse(safetensors)?;
        let dim = Self::DIM;

        let word = tensors.matrix("embeddings.word_embeddings.weight", None, dim)?;
        let vocab = word.len() / dim;
        if !usize::try_from(tokenizer.max_id()).is_ok_and(|id| id < vocab) {
            return Err(NnError::Shape(format!(
                "tokenizer id {} is outside the {vocab}-row word embedding table",
                tokenizer.max_id()
            )));
        }
        let position = tensors.matrix("embeddings.position_embeddings.weight", None, dim)?;
        if position.len() / dim < Self::MAX_TOKENS {
            return Err(NnError::Shape(format!(
                "{} position embeddings, need {}",
                position.len() / dim,
                Self::MAX_TOKENS
            )));
        }
        let token_types = tensors.matrix("embeddings.token_type_embeddings.weight", None, dim)?;
        let token_type = Array1::from(token_types.get(..dim).unwrap_or_default().to_vec());
        let embed_norm = tensors.layer_norm("embeddings.LayerNorm")?;

        let layers = (0..LAYERS)
            .map(|i| {
                let p = format!("encoder.layer.{i}");
                Ok(Layer {
                    query: tensors.linear(&format!("{p}.attention.self.query"), dim, dim)?,
                    key: tensors.linear(&format!("{p}.attention.self.key"), dim, dim)?,
                    value: tensors.linear(&format!("{p}.attention.self.value"), dim, dim)?,
                    attn_out: tensors.linear(&format!("{p}.attention.output.dense"), dim, dim)?,
                    attn_norm: tensors.layer_norm(&format!("{p}.attention.output.LayerNorm"))?,
                    ffn_in: tensors.linear(&format!("{p}.intermediate.dense"), dim, FFN_DIM)?,
                    ffn_out: tensors.linear(&format!("{p}.output.dense"), FFN_DIM, dim)?,
                    ffn_norm: tensors.layer_norm(&format!("{p}.output.LayerNorm"))?,
                })
            })
            .collect::<Result<Vec<_>, NnError>>()?;

        Ok(SentenceEncoder {
            tokenizer,
            word,
            position,
            token_type,
            embed_norm,
            layers,
        })
    }

    /// The tokenizer the encoder reads text with.
    pub fn tokenizer(&self) -> &WordPiece {
        &self.tokenizer
    }

    /// The unit-length [`Self::DIM`]-value embedding of `text` (truncated to
    /// [`Self::MAX_TOKENS`] tokens).
    pub fn encode(&self, text: &str) -> Vec<f32> {
        let ids = self.tokenizer.encode(text, Self::MAX_TOKENS);
        let mut x = self.embed(&ids);
        for layer in &self.layers {
            layer.apply(&mut x);
        }
        let mut pooled = x.sum_axis(Axis(0)) / x.nrows().max(1) as f32;
        let norm = libm::sqrtf(pooled.iter().map(|v| v * v).sum::<f32>());
        pooled /= norm.max(1e-12);
        pooled.to_vec()
    }

    /// [`Self::encode`] of each text, in order.
    pub fn encode_batch(&self, texts: &[&str]) -> Vec<Vec<f32>> {
        texts.iter().map(|t| self.encode(t)).collect()
    }

    /// The normalised sum of word, position and token-type embeddings, `[ids, DIM]`.
    fn embed(&self, ids: &[u32]) -> Array2<f32> {
        let dim = Self::DIM;
        let mut x = Array2::<f32>::zeros((ids.len(), dim));
        for (pos, (mut row, &id)) in x.rows_mut().into_iter().zip(ids).enumerate() {
            let word = usize::try_from(id)
                .ok()
                .and_then(|id| self.word.get(id * dim..(id + 1) * dim));
            let position = self.position.get(pos * dim..(pos + 1) * dim);
            // Both are present: ids and positions were checked against the tables at load.
            if let (Some(word), Some(position)) = (word, position) {
                for (((v, w), p), t) in row.iter_mut().zip(word).zip(position).zip(&self.token_type)
                {
                    *v = w + p + t;
                }
            }
        }
        self.embed_norm.apply(&mut x);
        x
    }
}

/// Cosine similarity of two vectors; 0 when their lengths differ or either is zero.
pub fn cosine(a: &[f32], b: &[f32]) -> f32 {
    if a.len() != b.len() {
        return 0.0;
    }
    let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let na = libm::sqrtf(a.iter().map(|x| x * x).sum::<f32>());
    let nb = libm::sqrtf(b.iter().map(|x| x * x).sum::<f32>());
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        dot / (na * nb)
    }
}

/// A parsed safetensors file: the JSON header's tensor entries over the data bytes.
struct SafeTensors<'a> {
    header: serde_json::Map<String, Value>,
    data: &'a [u8],
    /// `"bert."` when the tensor names carry that prefix, else empty.
    prefix: &'static str,
}

impl<'a> SafeTensors<'a> {
    /// Splits `bytes` into the header (8-byte little-endian length, then JSON) and the data.
    fn parse(bytes: &'a [u8]) -> Result<Self, NnError> {
        let load = |m: String| NnError::Load(format!("safetensors: {m}"));
        let (len, rest) = bytes
            .split_first_chunk::<8>()
            .ok_or_else(|| load("shorter than its 8-byte header length".into()))?;
        let len = u64::from_le_bytes(*len);
        let header_len = usize::try_from(len)
            .ok()
            .filter(|&n| len <= MAX_HEADER_BYTES && n <= rest.len())
            .ok_or_else(|| {
                load(format!(
                    "header of {len} bytes does not fit the {}-byte file",
                    bytes.len()
                ))
            })?;
        let (header, data) = rest.split_at(header_len);
        let header: Value =
            serde_json::from_slice(header).map_err(|e| load(format!("header: {e}")))?;
        let Value::Object(header) = header else {
            return Err(load("header is not a JSON object".into()));
        };
        let prefix = if header.contains_key("bert.embeddings.word_embeddings.weight") {
            "bert."
        } else {
            ""
        };
        Ok(SafeTensors {
            header,
            data,
            prefix,
        })
    }

    /// The f32 values of tensor `name`, checked to have shape `shape`.
    fn tensor(&self, name: &str, shape: &[Option<usize>]) -> Result<Vec<f32>, NnError> {
        let full = format!("{}{name}", self.prefix);
        let load = |m: &str| NnError::Load(format!("safetensors tensor {full}: {m}"));
        let entry = self.header.get(&full).ok_or_else(|| load("missing"))?;
        let dtype = entry.get("dtype").and_then(Value::as_str);
        if dtype != Some("F32") {
            return Err(load(&format!("dtype {dtype:?}, expected F32")));
        }
        let dims = entry
            .get("shape")
            .and_then(Value::as_array)
            .and_then(|dims| {
                dims.iter()
                    .map(|d| d.as_u64().and_then(|d| usize::try_from(d).ok()))
                    .collect::<Option<Vec<usize>>>()
            })
            .ok_or_else(|| load("no valid `shape`"))?;
        let fits = dims.len() == shape.len()
            && dims
                .iter()
                .zip(shape)
                .all(|(&d, want)| d > 0 && want.is_none_or(|w| w == d));
        if !fits {
            let want: Vec<String> = shape
                .iter()
                .map(|w| w.map_or("_".to_string(), |w| w.to_string()))
                .collect();
            return Err(NnError::Shape(format!(
                "safetensors tensor {full} has shape {dims:?}, expected [{}]",
                want.join(", ")
            )));
        }
        let offsets = entry
            .get("data_offsets")
            .and_then(Value::as_array)
            .and_then(|o| {
                let start = usize::try_from(o.first()?.as_u64()?).ok()?;
                let end = usize::try_from(o.get(1)?.as_u64()?).ok()?;
                Some((start, end))
            })
            .ok_or_else(|| load("no valid `data_offsets`"))?;
        let count = dims
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .ok_or_else(|| load("shape overflows"))?;
        let raw = self.data.get(offsets.0..offsets.1).ok_or_else(|| {
            load(&format!(
                "data {offsets:?} outside the {}-byte data",
                self.data.len()
            ))
        })?;
        if Some(raw.len()) != count.checked_mul(4) {
            return Err(load(&format!(
                "{} data bytes for {count} f32 values",
                raw.len()
            )));
        }
        let values = raw
            .as_chunks::<4>()
            .0
            .iter()
            .map(|b| f32::from_le_bytes(*b))
            .collect();
        Ok(values)
    }

    /// A row-major `[rows, cols]` table; `rows` of `None` accepts any non-zero number.
    fn matrix(&self, name: &str, rows: Option<usize>, cols: usize) -> Result<Vec<f32>, NnError> {
        self.tensor(name, &[rows, Some(cols)])
    }

    /// A vector of `len` values.
    fn vector(&self, name: &str, len: usize) -> Result<Array1<f32>, NnError> {
        Ok(Array1::from(self.tensor(name, &[Some(len)])?))
    }

    /// The dense layer `name` (`.weight` `[out, in]`, `.bias` `[out]`), transposed to `[in, out]`.
    fn linear(&self, name: &str, inputs: usize, outputs: usize) -> Result<Linear, NnError> {
        let w = self.matrix(&format!("{name}.weight"), Some(outputs), inputs)?;
        let w = Array2::from_shape_vec((outputs, inputs), w)
            .map_err(|e| NnError::Shape(format!("{name}.weight: {e}")))?;
        Ok(Linear {
            w: w.t().as_standard_layout().into_owned(),
            b: self.vector(&format!("{name}.bias"), outputs)?,
        })
    }

    /// The layer norm `name` (`.weight` and `.bias`, each [`SentenceEncoder::DIM`] values).
    fn layer_norm(&self, name: &str) -> Result<LayerNorm, NnError> {
        Ok(LayerNorm {
            gamma: self.vector(&format!("{name}.weight"), SentenceEncoder::DIM)?,
            beta: self.vector(&format!("{name}.bias"), SentenceEncoder::DIM)?,
        })
    }
}
