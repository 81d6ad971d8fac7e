//! The world model network: an object MLP, a per-vertex MLP, a learned null vertex token, two
//! joint object/vertex blocks with single-query cross-attention, and a linear head.
//!
//! Every operation here is one burn-onnx 0.22 can export (linear, relu, add/sub/mul/div, exp,
//! tanh, sqrt, sum_dim, cat, reshape, zeros): LayerNorm and softmax are built from those, and
//! single-query attention is an elementwise product followed by a head-sum matrix multiply.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::module::linear;
use burn::tensor::{Device, Tensor, TensorData};
use interdreamer_core::rng::Rng;

use super::WorldModelError;

/// Width of the object token, the vertex tokens and every hidden layer.
pub const LATENT: usize = 64;
/// Number of attention heads (each `LATENT / HEADS = 16` channels wide).
pub const HEADS: usize = 4;
/// Number of joint object/vertex blocks.
const BLOCKS: usize = 2;
/// Attention logits are soft-capped to `[-LOGIT_CAP, LOGIT_CAP]` with `cap * tanh(l / cap)` so
/// that `exp` cannot overflow without a per-set max (max_dim does not export). The same code runs
/// in training, in `predict` and in the exported graph.
const LOGIT_CAP: f64 = 10.0;
/// Variance floor of the hand-built LayerNorm.
const NORM_EPS: f64 = 1e-5;

/// The sizes of one world model variant: `history` past object states in, `future` object poses out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorldModelDims {
    /// `H`: number of past object states in the input (1 or 4 in InterDreamer).
    pub history: usize,
    /// `F`: number of predicted future object poses (15 or 12 in InterDreamer).
    pub future: usize,
}

impl WorldModelDims {
    /// Checks that both sizes are at least 1.
    pub fn new(history: usize, future: usize) -> Result<Self, WorldModelError> {
        if history == 0 || future == 0 {
            return Err(WorldModelError::Shape(format!(
                "history ({history}) and future ({future}) must be at least 1"
            )));
        }
        Ok(Self { history, future })
    }

    /// `G = 9*H + 7 + 9*F`: width of the `object` input `[1, G]` (the core's
    /// `ModelShape::object_features`).
    pub fn object_width(&self) -> usize {
        9 * self.history + 7 + 9 * self.future
    }

    /// `D = 3*(H+F) + 9`: width of one vertex feature in the `vertices` input `[1, N, D]`.
    pub fn vertex_width(&self) -> usize {
        3 * (self.history + self.future) + 9
    }

    /// `9*F`: width of the `future` output `[1, 9F]`.
    pub fn output_width(&self) -> usize {
        9 * self.future
    }
}

/// LayerNorm over the last axis (width [`LATENT`]) built from sum/sub/mul/div/sqrt, with a
/// learned gain and bias `[LATENT]`.
#[derive(Module, Debug)]
pub struct Norm {
    gain: Param<Tensor<1>>,
    bias: Param<Tensor<1>>,
}

impl Norm {
    fn new(device: &Device) -> Self {
        Self {
            gain: Param::from_tensor(Tensor::ones([LATENT], device)),
            bias: Param::from_tensor(Tensor::zeros([LATENT], device)),
        }
    }

    /// `[B, M, LATENT]` → `[B, M, LATENT]`, each row normalised to zero mean and unit variance.
    fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let width = LATENT as f64;
        let mean = x.clone().sum_dim(2).div_scalar(width);
        let centred = x - mean;
        let var = (centred.clone() * centred.clone())
            .sum_dim(2)
            .div_scalar(width);
        let normed = centred / var.add_scalar(NORM_EPS).sqrt();
        normed * self.gain.val().unsqueeze::<3>() + self.bias.val().unsqueeze::<3>()
    }
}

/// Two linear layers with a ReLU between: `[.., d_in]` → `[.., d_out]`.
#[derive(Module, Debug)]
pub struct Mlp {
    first: Linear,
    second: Linear,
}

impl Mlp {
    fn new(d_in: usize, d_hidden: usize, d_out: usize, init: &mut Init) -> Self {
        Self {
            first: init.linear(d_in, d_hidden),
            second: init.linear(d_hidden, d_out),
        }
    }

    fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        self.second.forward(relu(self.first.forward(x)))
    }
}

/// The vertex half of a block: `y_j' = y_j + MLP(norm(y_j + Linear(x')))`, with `x'` broadcast
/// over the set.
#[derive(Module, Debug)]
pub struct VertexUpdate {
    from_object: Linear,
    norm: Norm,
    mlp: Mlp,
}

/// One joint update `(x, {y_j}) → (x', {y_j'})`: pre-norm 4-head single-query cross-attention
/// from the object token to the vertex set (`x += attn`), then `x += MLP(norm(x))`, then the
/// vertex update. The last block has no vertex update because nothing reads its vertices.
#[derive(Module, Debug)]
pub struct Block {
    norm_query: Norm,
    norm_set: Norm,
    query: Linear,
    key: Linear,
    value: Linear,
    out: Linear,
    norm_object: Norm,
    object_mlp: Mlp,
    vertex: Option<VertexUpdate>,
}

impl Block {
    fn new(update_vertices: bool, init: &mut Init) -> Self {
        Self {
            norm_query: Norm::new(&init.device),
            norm_set: Norm::new(&init.device),
            query: init.linear(LATENT, LATENT),
            key: init.linear(LATENT, LATENT),
            value: init.linear(LATENT, LATENT),
            out: init.linear(LATENT, LATENT),
            norm_object: Norm::new(&init.device),
            object_mlp: Mlp::new(LATENT, LATENT, LATENT, init),
            vertex: update_vertices.then(|| VertexUpdate {
                from_object: init.linear(LATENT, LATENT),
                norm: Norm::new(&init.device),
                mlp: Mlp::new(LATENT, LATENT, LATENT, init),
            }),
        }
    }

    /// `x`: `[B, 1, LATENT]`, `y`: `[B, M, LATENT]` (M >= 1, entry 0 is the null token),
    /// `mask`: `[B, M, 1]` (1 = real, 0 = padding) or `None` when every entry is real.
    /// Returns `(x', y')` of the same shapes (`y'` is `y` unchanged in the last block).
    fn forward(
        &self,
        x: Tensor<3>,
        y: Tensor<3>,
        mask: Option<&Tensor<3>>,
        heads: &HeadMaps,
    ) -> (Tensor<3>, Tensor<3>) {
        let query = self.query.forward(self.norm_query.forward(x.clone()));
        let set = self.norm_set.forward(y.clone());
        let key = self.key.forward(set.clone());
        let value = self.value.forward(set);

        // Per-head dot products: [B,1,L] * [B,M,L] → [B,M,L], summed per head → [B,M,HEADS].
        let head_width = LATENT / HEADS;
        let scale = 1.0 / (head_width as f64).sqrt();
        let logits = linear(query * key, heads.sum.val(), None).mul_scalar(scale);
        let capped = logits.div_scalar(LOGIT_CAP).tanh().mul_scalar(LOGIT_CAP);
        let mut weights = capped.exp();
        if let Some(mask) = mask {
            // Exact: padded entries contribute 0 to the sum and get weight 0.
            weights = weights * mask.clone();
        }
        let weights = weights.clone() / weights.sum_dim(1);
        // Spread each head's weight over its channels: [B,M,HEADS] → [B,M,L].
        let weights = linear(weights, heads.spread.val(), None);
        let attended = (weights * value).sum_dim(1);
        let x = x + self.out.forward(attended);
        let x = x.clone() + self.object_mlp.forward(self.norm_object.forward(x));

        let y = match &self.vertex {
            Some(update) => {
                let mixed = y.clone() + update.from_object.forward(x.clone());
                y + update.mlp.forward(update.norm.forward(mixed))
            }
            None => y,
        };
        (x, y)
    }
}

/// Seeded weight initialisation on one device.
struct Init {
    rng: Rng,
    device: Device,
}

impl Init {
    /// A tensor of `shape` drawn from `U(-scale, scale)`.
    fn uniform<const D: usize>(&mut self, shape: Vec<usize>, scale: f32) -> Tensor<D> {
        let count = shape.iter().product();
        let values = (0..count)
            .map(|_| self.rng.range_f32(-scale, scale))
            .collect::<Vec<f32>>();
        Tensor::from_data(TensorData::new(values, shape), &self.device)
    }

    /// A `Linear` with weight `[d_in, d_out]` and bias `[d_out]` from `U(-1/sqrt(d_in), 1/sqrt(d_in))`.
    fn linear(&mut self, d_in: usize, d_out: usize) -> Linear {
        let scale = 1.0 / (d_in as f32).sqrt();
        Linear {
            weight: Param::from_tensor(self.uniform(vec![d_in, d_out], scale)),
            bias: Some(Param::from_tensor(self.uniform(vec![d_out], scale))),
        }
    }
}

/// The fixed head maps of single-query attention. They are frozen parameters rather than
/// tensors created in `forward`, because burn-onnx cannot prove the shape of a tensor created
/// inside a graph with a dynamic axis static.
#[derive(Module, Debug)]
pub struct HeadMaps {
    /// `[LATENT, HEADS]`: sums each head's channels.
    sum: Param<Tensor<2>>,
    /// `[HEADS, LATENT]`: spreads each head's weight over its channels.
    spread: Param<Tensor<2>>,
}

impl HeadMaps {
    fn new(device: &Device) -> Self {
        Self {
            sum: Param::from_tensor(head_sum(device)).set_require_grad(false),
            spread: Param::from_tensor(head_spread(device)).set_require_grad(false),
        }
    }
}

/// `[LATENT, HEADS]`: 1 where channel `c` belongs to head `c / (LATENT / HEADS)`, else 0.
fn head_sum(device: &Device) -> Tensor<2> {
    let head_width = LATENT / HEADS;
    let values = (0..LATENT * HEADS)
        .map(|i| f32::from(u8::from((i / HEADS) / head_width == i % HEADS)))
        .collect::<Vec<f32>>();
    Tensor::from_data(TensorData::new(values, [LATENT, HEADS]), device)
}

/// `[HEADS, LATENT]`: the transpose of [`head_sum`].
fn head_spread(device: &Device) -> Tensor<2> {
    let head_width = LATENT / HEADS;
    let values = (0..HEADS * LATENT)
        .map(|i| f32::from(u8::from((i % LATENT) / head_width == i / LATENT)))
        .collect::<Vec<f32>>();
    Tensor::from_data(TensorData::new(values, [HEADS, LATENT]), device)
}

/// The world model network (about 90k parameters at [`LATENT`] 64).
///
/// `forward(object [B, G], vertices [B, N, D], mask [B, N]) → future [B, 9F]`; see
/// [`WorldModelNet::forward`]. Train it on an autodiff device, then call `valid()` for inference
/// and export.
#[derive(Module, Debug)]
pub struct WorldModelNet {
    object_encoder: Mlp,
    vertex_encoder: Mlp,
    null_token: Param<Tensor<3>>,
    blocks: Vec<Block>,
    heads: HeadMaps,
    head: Linear,
}

impl WorldModelNet {
    /// A freshly initialised network for `dims` on `device`, its weights drawn from a generator
    /// seeded with `seed` (not from burn's global RNG, so concurrent training runs cannot disturb
    /// each other): linear layers `U(-1/sqrt(d_in), 1/sqrt(d_in))` as burn's default, the null
    /// token `U(-0.1, 0.1)`, LayerNorm gain 1 and bias 0.
    pub fn new(dims: WorldModelDims, device: &Device, seed: u64) -> Self {
        let mut init = Init {
            rng: Rng::new(seed).fork("world-model-init"),
            device: device.clone(),
        };
        Self {
            object_encoder: Mlp::new(dims.object_width(), LATENT, LATENT, &mut init),
            vertex_encoder: Mlp::new(dims.vertex_width(), LATENT, LATENT, &mut init),
            null_token: Param::from_tensor(init.uniform(vec![1, 1, LATENT], 0.1)),
            blocks: (0..BLOCKS)
                .map(|i| Block::new(i + 1 < BLOCKS, &mut init))
                .collect(),
            heads: HeadMaps::new(device),
            head: init.linear(LATENT, dims.output_width()),
        }
    }

    /// The sizes this network was built for, read back from its weight shapes.
    pub fn dims(&self) -> WorldModelDims {
        let [object_width, _] = self.object_encoder.first.weight.shape().dims();
        let [_, output_width] = self.head.weight.shape().dims();
        let future = output_width / 9;
        WorldModelDims {
            history: object_width.saturating_sub(7 + 9 * future) / 9,
            future,
        }
    }

    /// The device the parameters live on.
    pub fn device(&self) -> Device {
        self.head.weight.val().device()
    }

    /// The forward pass.
    ///
    /// - `object`: `[B, G]`;
    /// - `vertices`: `[B, N, D]`, or `None` for an empty set (N = 0);
    /// - `mask`: `[B, N]` with 1 for real and 0 for padded vertices, or `None` when all are real.
    ///   Padded vertices get exactly zero attention weight and never change the real ones, so a
    ///   padded batch gives the same output as each sample alone.
    ///
    /// Returns `future`: `[B, 9F]`. Shapes must agree with [`WorldModelNet::dims`] (burn panics
    /// otherwise); the public entry points [`super::fit`] and [`super::predict`] check them first.
    pub fn forward(
        &self,
        object: Tensor<2>,
        vertices: Option<Tensor<3>>,
        mask: Option<Tensor<2>>,
    ) -> Tensor<2> {
        let [batch, _] = object.dims();
        let device = object.device();
        let mut x = self
            .object_encoder
            .forward(object)
            .reshape([batch, 1, LATENT]);
        // Batch 1 (inference and export) uses the token as is: a tensor created in the graph
        // cannot be exported next to a dynamic axis. Adding zeros broadcasts it exactly.
        let null = if batch == 1 {
            self.null_token.val()
        } else {
            Tensor::<3>::zeros([batch, 1, LATENT], &device) + self.null_token.val()
        };
        let (mut y, mask) = match vertices {
            Some(vertices) => {
                let encoded = self.vertex_encoder.forward(vertices);
                let set = Tensor::cat(vec![null, encoded], 1);
                let mask = mask.map(|mask| {
                    let [batch, count] = mask.dims();
                    let real = Tensor::<2>::ones([batch, 1], &device);
                    Tensor::cat(vec![real, mask], 1).reshape([batch, count + 1, 1])
                });
                (set, mask)
            }
            None => (null, None),
        };
        for block in &self.blocks {
            (x, y) = block.forward(x, y, mask.as_ref(), &self.heads);
        }
        self.head.forward(x.reshape([batch, LATENT]))
    }

    /// The exported graph's forward pass: `object [1, G]`, `vertices [1, N, D]` (all real) →
    /// `future [1, 9F]`.
    pub fn forward_export(&self, inputs: (Tensor<2>, Tensor<3>)) -> Tensor<2> {
        let (object, vertices) = inputs;
        self.forward(object, Some(vertices), None)
    }
}
