//! Offline training of the RBFN: k-means initialisation of the neurons, then Adam on the
//! smooth-L1 loss of the velocity error (eqs. 8-10), with hand-derived gradients for the
//! centres mu, the widths sigma and the weights W.
//!
//! Reads [`Dataset`]s, writes an [`Rbfn`]. The heavy products run on `matrixmultiply`'s sgemm.
//! Each mini-batch is cut into fixed chunks whose gradients are computed independently (in
//! parallel when there are threads) and summed in chunk order, so the trained model is the same
//! bit for bit whatever the thread count. With a prior ([`TrainSpec::prior`]), the prior is
//! fitted first and the network trained on what it leaves: `e = xdot - (J_prior + J_hat) rdot`.
//!
//! Gradients, for one sample with `e = xdot - J_hat rdot` (eq. 8), `h` the smooth-L1 loss and
//! `g = h'(e)`: `dL/dout_{(i,c,j)} = -g_{ij} rdot_c`; `dL/dW = dL/dout theta^T`;
//! `dL/dtheta = W^T dL/dout`; with `t_k = dL/dtheta_k theta_k` and `d_k = ||phi - mu_k||^2`:
//! `dL/dmu_k = 2 t_k (phi - mu_k) / sigma_k^2` and `dL/dsigma_k = 2 t_k d_k / sigma_k^3`.

use super::dataset::{Dataset, DatasetError};
use super::kmeans::{self, KMeansConfig};
use super::linalg::gemm;
use super::prior::JacobianPrior;
use super::rbfn::{Normalisation, Rbfn, neuron_exp};
use crate::common::progress::{Progress, ProgressFn, Stage};
use crate::common::rng::Rng;
use crate::scene::TrainSpec;
use rayon::prelude::*;
use std::time::Instant;

/// Rows per gradient chunk: fixed so that results never depend on the thread count.
const CHUNK: usize = 256;

/// An error while training.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The data sets cannot be used.
    #[error(transparent)]
    Data(#[from] DatasetError),
    /// Too little data for the requested network.
    #[error("{samples} samples are too few for {neurons} neurons")]
    TooFewSamples {
        /// Samples available.
        samples: usize,
        /// Neurons requested.
        neurons: usize,
    },
    /// The loss became NaN or infinite.
    #[error("training diverged at epoch {epoch} (loss {loss}); lower the learning rate")]
    Diverged {
        /// The epoch (1-based).
        epoch: usize,
        /// The loss.
        loss: f64,
    },
    /// The input representation cannot be made from the data's features.
    #[error("the {input:?} input needs at least {needed} features, the data have m = {m}")]
    Representation {
        /// The representation asked for.
        input: crate::scene::InputRepresentation,
        /// Features it needs.
        needed: usize,
        /// Features the data have.
        m: usize,
    },
    /// The thread pool could not be built.
    #[error("cannot start {threads} training threads: {message}")]
    Threads {
        /// Threads requested.
        threads: usize,
        /// Why not.
        message: String,
    },
}

/// Training data, normalised, as flat row-major arrays.
#[derive(Clone, Debug)]
#[doc(hidden)] // Public for the `train_speed` bench, not part of the API.
pub struct TrainData {
    /// Features m.
    pub m: usize,
    /// Feature dimension l.
    pub l: usize,
    /// Command dimension n.
    pub n: usize,
    /// Input dimension d.
    pub d: usize,
    /// Normalised inputs, `d` per row.
    pub phi: Vec<f32>,
    /// Normalised feature velocities, `m l` per row.
    pub xdot: Vec<f32>,
    /// Normalised commands, `n` per row.
    pub rdot: Vec<f32>,
}

impl TrainData {
    /// Rows.
    pub fn len(&self) -> usize {
        self.rdot.len() / self.n
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rdot.is_empty()
    }

    /// The data sets encoded in `spec`'s input representation, the normalisation fitted to
    /// them (mean input, one scale per input group, RMS speeds per command group) and the
    /// normalised data. The targets are what the network has to add to `prior`: the feature
    /// velocities less the prior's prediction.
    ///
    /// # Errors
    /// [`TrainError::Data`] for sets that do not fit together, [`TrainError::Representation`]
    /// for a representation the features cannot give.
    pub fn prepare(
        sets: &[&Dataset],
        spec: &TrainSpec,
        prior: &JacobianPrior,
    ) -> Result<(Normalisation, TrainData), TrainError> {
        Dataset::check_compatible(sets)?;
        let layout = sets[0].meta.layout();
        let input = spec.input;
        if layout.m < input.min_features() {
            return Err(TrainError::Representation {
                input,
                needed: input.min_features(),
                m: layout.m,
            });
        }
        let (d, n, ml) = (input.dim(&layout), layout.n(), layout.feature_values());
        let shape = input.shape_dim(&layout);
        let angular: Vec<bool> = (0..n).map(|c| layout.is_angular(c)).collect();
        // Encoded inputs and commands, angular components times the rope-length proxy when
        // the model predicts angular columns per unit length.
        let mut phi = Vec::new();
        let mut rdot = Vec::new();
        let mut xdot = Vec::new();
        for s in sets {
            let start = phi.len();
            phi.resize(start + s.len() * d, 0.0);
            for (t, out) in phi[start..].chunks_exact_mut(d).enumerate() {
                input.encode(&layout, s.shape(t), s.poses(t), out);
            }
            for t in 0..s.len() {
                let length = if spec.angular_by_length {
                    super::input::feature_polyline_length(s.shape(t))
                } else {
                    1.0
                };
                rdot.extend(s.command(t).iter().zip(&angular).map(|(v, a)| {
                    if *a && spec.angular_by_length {
                        v * length
                    } else {
                        *v
                    }
                }));
            }
            let start = xdot.len();
            xdot.extend_from_slice(&s.xdot);
            if !prior.is_none() {
                let mut jac = vec![0.0; ml * n];
                for (t, row) in xdot[start..].chunks_exact_mut(ml).enumerate() {
                    jac.fill(0.0);
                    prior.add_to(&layout, s.shape(t), s.poses(t), &mut jac);
                    let command = s.command(t);
                    for (k, v) in row.iter_mut().enumerate() {
                        let (i, j) = (k / 3, k % 3);
                        let column = |c: usize| jac[i * 3 * n + c * 3 + j] * command[c];
                        *v -= (0..n).map(column).sum::<f32>();
                    }
                }
            }
        }
        let rows = rdot.len() / n;
        let mut mean = vec![0.0f64; d];
        for row in phi.chunks_exact(d) {
            for (acc, v) in mean.iter_mut().zip(row) {
                *acc += *v as f64;
            }
        }
        mean.iter_mut().for_each(|v| *v /= rows.max(1) as f64);
        let (mut var_shape, mut var_orientation) = (0.0f64, 0.0f64);
        for row in phi.chunks_exact(d) {
            var_shape += row[..shape]
                .iter()
                .zip(&mean)
                .map(|(v, m)| (*v as f64 - m).powi(2))
                .sum::<f64>();
            var_orientation += row[shape..]
                .iter()
                .zip(&mean[shape..])
                .map(|(v, m)| (*v as f64 - m).powi(2))
                .sum::<f64>();
        }
        let xdot2 = xdot.iter().map(|v| (*v as f64).powi(2)).sum::<f64>();
        let (mut linear2, mut angular2) = (0.0f64, 0.0f64);
        for row in rdot.chunks_exact(n) {
            for (v, a) in row.iter().zip(&angular) {
                if *a {
                    angular2 += (*v as f64).powi(2);
                } else {
                    linear2 += (*v as f64).powi(2);
                }
            }
        }
        let count = rows.max(1) as f64;
        let rms = |sum: f64, per_row: usize| {
            if per_row == 0 {
                1.0
            } else {
                ((sum / (count * per_row as f64)).sqrt() as f32).max(1e-9)
            }
        };
        let angular_count = angular.iter().filter(|a| **a).count();
        let nrm = Normalisation {
            phi_mean: mean.iter().map(|v| *v as f32).collect(),
            phi_scale: rms(var_shape, shape),
            phi_scale_orientation: rms(var_orientation, d - shape),
            xdot_scale: rms(xdot2, ml),
            rdot_scale: rms(linear2, n - angular_count),
            rdot_scale_angular: rms(angular2, angular_count),
        };
        for row in phi.chunks_exact_mut(d) {
            for (a, (v, mu)) in row.iter_mut().zip(&nrm.phi_mean).enumerate() {
                let scale = if a < shape {
                    nrm.phi_scale
                } else {
                    nrm.phi_scale_orientation
                };
                *v = (*v - mu) / scale;
            }
        }
        xdot.iter_mut().for_each(|v| *v /= nrm.xdot_scale);
        for row in rdot.chunks_exact_mut(n) {
            for (v, a) in row.iter_mut().zip(&angular) {
                *v /= if *a {
                    nrm.rdot_scale_angular
                } else {
                    nrm.rdot_scale
                };
            }
        }
        let data = TrainData {
            m: layout.m,
            l: super::layout::FEATURE_DIM,
            n,
            d,
            phi,
            xdot,
            rdot,
        };
        Ok((nrm, data))
    }
}

/// Gradients of the loss with respect to every parameter, laid out as in [`Rbfn`].
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Gradients {
    /// d loss / d W.
    pub w: Vec<f32>,
    /// d loss / d mu.
    pub mu: Vec<f32>,
    /// d loss / d sigma.
    pub sigma: Vec<f32>,
}

impl Gradients {
    fn zeros(model: &Rbfn) -> Self {
        Gradients {
            w: vec![0.0; model.w.len()],
            mu: vec![0.0; model.mu.len()],
            sigma: vec![0.0; model.sigma.len()],
        }
    }

    fn clear(&mut self) {
        self.w.fill(0.0);
        self.mu.fill(0.0);
        self.sigma.fill(0.0);
    }

    fn add(&mut self, other: &Gradients) {
        for (a, b) in [
            (&mut self.w, &other.w),
            (&mut self.mu, &other.mu),
            (&mut self.sigma, &other.sigma),
        ] {
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
    }
}

/// Buffers for one chunk's forward and backward pass: allocated once per training run.
struct Workspace {
    phi: Vec<f32>,
    xdot: Vec<f32>,
    rdot: Vec<f32>,
    dist: Vec<f32>,
    theta: Vec<f32>,
    out: Vec<f32>,
    g_out: Vec<f32>,
    g_theta: Vec<f32>,
    g_mu: Vec<f32>,
    mu_norm2: Vec<f32>,
    inv_sigma2: Vec<f32>,
    col_sum: Vec<f32>,
    sigma_acc: Vec<f32>,
    grad: Gradients,
}

impl Workspace {
    fn new(model: &Rbfn, rows: usize) -> Self {
        let (d, q, o) = (model.input_dim(), model.q, model.output_dim());
        Workspace {
            phi: vec![0.0; rows * d],
            xdot: vec![0.0; rows * model.m * model.l],
            rdot: vec![0.0; rows * model.n],
            dist: vec![0.0; rows * q],
            theta: vec![0.0; rows * q],
            out: vec![0.0; rows * o],
            g_out: vec![0.0; rows * o],
            g_theta: vec![0.0; rows * q],
            g_mu: vec![0.0; q * d],
            mu_norm2: vec![0.0; q],
            inv_sigma2: vec![0.0; q],
            col_sum: vec![0.0; q],
            sigma_acc: vec![0.0; q],
            grad: Gradients::zeros(model),
        }
    }
}

/// Smooth-L1 loss summed over the chunk's rows and components, and its gradient scaled by
/// `grad_scale`, accumulated into `ws.grad`.
fn chunk_loss_and_grad(
    model: &Rbfn,
    data: &TrainData,
    rows: &[usize],
    beta: f32,
    grad_scale: f32,
    ws: &mut Workspace,
) -> f64 {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, the only feature the clone is compiled for. Rust never
        // reassociates float arithmetic, so the clone computes the same bits, only wider.
        return unsafe { chunk_loss_and_grad_avx2(model, data, rows, beta, grad_scale, ws) };
    }
    chunk_loss_and_grad_body(model, data, rows, beta, grad_scale, ws)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn chunk_loss_and_grad_avx2(
    model: &Rbfn,
    data: &TrainData,
    rows: &[usize],
    beta: f32,
    grad_scale: f32,
    ws: &mut Workspace,
) -> f64 {
    chunk_loss_and_grad_body(model, data, rows, beta, grad_scale, ws)
}

#[inline(always)]
fn chunk_loss_and_grad_body(
    model: &Rbfn,
    data: &TrainData,
    rows: &[usize],
    beta: f32,
    grad_scale: f32,
    ws: &mut Workspace,
) -> f64 {
    let (d, q, o) = (model.input_dim(), model.q, model.output_dim());
    let (l, n, ml) = (model.l, model.n, model.m * model.l);
    let b = rows.len();
    for (r, &row) in rows.iter().enumerate() {
        ws.phi[r * d..(r + 1) * d].copy_from_slice(&data.phi[row * d..(row + 1) * d]);
        ws.xdot[r * ml..(r + 1) * ml].copy_from_slice(&data.xdot[row * ml..(row + 1) * ml]);
        ws.rdot[r * n..(r + 1) * n].copy_from_slice(&data.rdot[row * n..(row + 1) * n]);
    }
    for (k, norm2) in ws.mu_norm2.iter_mut().enumerate() {
        *norm2 = model.mu[k * d..(k + 1) * d].iter().map(|v| v * v).sum();
    }
    // dist = |phi|^2 + |mu|^2 - 2 phi mu^T, then theta = exp(-dist / sigma^2)   (eq. 4)
    gemm(
        b,
        d,
        q,
        &ws.phi,
        (d, 1),
        &model.mu,
        (1, d),
        0.0,
        &mut ws.dist,
        q,
    );
    for (k, inv) in ws.inv_sigma2.iter_mut().enumerate() {
        *inv = 1.0 / (model.sigma[k] * model.sigma[k]);
    }
    for r in 0..b {
        let phi2: f32 = ws.phi[r * d..(r + 1) * d].iter().map(|v| v * v).sum();
        let dist = &mut ws.dist[r * q..(r + 1) * q];
        let theta = &mut ws.theta[r * q..(r + 1) * q];
        for (((dist, theta), mu2), inv) in dist
            .iter_mut()
            .zip(theta)
            .zip(&ws.mu_norm2)
            .zip(&ws.inv_sigma2)
        {
            *dist = (phi2 + mu2 - 2.0 * *dist).max(0.0);
            *theta = neuron_exp(-*dist * inv);
        }
    }
    // out = theta W^T   (eq. 7: vec J_hat = W_hat theta)
    gemm(
        b,
        q,
        o,
        &ws.theta,
        (q, 1),
        &model.w,
        (1, q),
        0.0,
        &mut ws.out,
        o,
    );
    let mut loss = 0.0f64;
    for r in 0..b {
        let rdot = &ws.rdot[r * n..(r + 1) * n];
        for i in 0..model.m {
            for j in 0..l {
                let base = r * o + i * l * n + j;
                let pred: f32 = (0..n).map(|c| ws.out[base + c * l] * rdot[c]).sum();
                let e = ws.xdot[r * ml + i * l + j] - pred; // eq. 8
                let abs = e.abs();
                loss += if abs < beta {
                    0.5 * e * e / beta
                } else {
                    abs - 0.5 * beta
                } as f64; // eqs. 9-10
                let g = (e / beta).clamp(-1.0, 1.0) * grad_scale;
                for (c, r) in rdot.iter().enumerate() {
                    ws.g_out[base + c * l] = -g * r;
                }
            }
        }
    }
    gemm(
        o,
        b,
        q,
        &ws.g_out,
        (1, o),
        &ws.theta,
        (q, 1),
        1.0,
        &mut ws.grad.w,
        q,
    );
    gemm(
        b,
        o,
        q,
        &ws.g_out,
        (o, 1),
        &model.w,
        (q, 1),
        0.0,
        &mut ws.g_theta,
        q,
    );
    for (g, t) in ws.g_theta[..b * q].iter_mut().zip(&ws.theta) {
        *g *= t;
    }
    gemm(
        q,
        b,
        d,
        &ws.g_theta,
        (1, q),
        &ws.phi,
        (d, 1),
        0.0,
        &mut ws.g_mu,
        d,
    );
    ws.col_sum.fill(0.0);
    ws.sigma_acc.fill(0.0);
    for r in 0..b {
        let g = &ws.g_theta[r * q..(r + 1) * q];
        let dist = &ws.dist[r * q..(r + 1) * q];
        for (((c, a), g), dist) in ws
            .col_sum
            .iter_mut()
            .zip(&mut ws.sigma_acc)
            .zip(g)
            .zip(dist)
        {
            *c += g;
            *a += g * dist;
        }
    }
    for k in 0..q {
        let s = model.sigma[k];
        let col_sum = ws.col_sum[k];
        ws.grad.sigma[k] += 2.0 * ws.sigma_acc[k] / (s * s * s);
        let f = 2.0 / (s * s);
        let mu = &model.mu[k * d..(k + 1) * d];
        for ((g, a), m) in ws.grad.mu[k * d..(k + 1) * d]
            .iter_mut()
            .zip(&ws.g_mu[k * d..(k + 1) * d])
            .zip(mu)
        {
            *g += f * (a - col_sum * m);
        }
    }
    loss
}

/// Mean smooth-L1 loss over `rows` (summed over components, eq. 9) and its gradient.
#[cfg(test)] // The reference for the gradient checks; training runs the batched path.
fn loss_and_gradient(
    model: &Rbfn,
    data: &TrainData,
    rows: &[usize],
    beta: f32,
) -> (f64, Gradients) {
    let mut ws = Workspace::new(model, rows.len().max(1));
    let loss = chunk_loss_and_grad(model, data, rows, beta, 1.0 / rows.len() as f32, &mut ws);
    (loss / rows.len() as f64, ws.grad)
}

/// Adam (Kingma and Ba) state for one parameter vector.
struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    fn new(len: usize) -> Self {
        Adam {
            m: vec![0.0; len],
            v: vec![0.0; len],
        }
    }

    fn step(&mut self, params: &mut [f32], grad: &[f32], lr: f32, t: i32) {
        let (b1, b2, eps) = (0.9f32, 0.999f32, 1e-8f32);
        let c1 = 1.0 - b1.powi(t);
        let c2 = 1.0 - b2.powi(t);
        for (((p, g), m), v) in params
            .iter_mut()
            .zip(grad)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= lr * (*m / c1) / ((*v / c2).sqrt() + eps);
        }
    }
}

/// What a training run measured.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct TrainReport {
    /// Mean loss per sample in each epoch (normalised units).
    pub epoch_loss: Vec<f64>,
    /// Wall time of each epoch, s.
    pub epoch_seconds: Vec<f64>,
    /// Training samples.
    pub samples: usize,
    /// Wall time of k-means, s.
    pub kmeans_seconds: f64,
    /// Wall time of the epochs, s.
    pub train_seconds: f64,
}

/// The k-means settings of a training spec.
#[doc(hidden)] // Public for the `train_speed` bench, not part of the API.
pub fn kmeans_config(spec: &TrainSpec) -> KMeansConfig {
    KMeansConfig {
        clusters: spec.neurons.get(),
        samples: spec.kmeans_samples.get(),
        restarts: spec.kmeans_restarts.get(),
        iterations: spec.kmeans_iterations.get(),
        width_scale: spec.width_scale.get(),
    }
}

/// Runs `f` on a pool of `threads` threads (all cores when `None`).
#[doc(hidden)] // Public for the `train_speed` bench, not part of the API.
pub fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T, TrainError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build().map_err(|e| TrainError::Threads {
        threads: threads.unwrap_or(0),
        message: e.to_string(),
    })?;
    Ok(pool.install(f))
}

/// Trains a network on the data sets: normalisation, k-means initialisation, then
/// `spec.epochs` of Adam. `progress` hears of every epoch and its loss.
///
/// # Errors
/// [`TrainError::Data`] for data sets that do not fit together (dimensions, sample period, or
/// rope and features unless `spec.mix_ropes`), [`TrainError::TooFewSamples`],
/// [`TrainError::Diverged`] naming the epoch, [`TrainError::Threads`].
pub fn train(
    sets: &[&Dataset],
    spec: &TrainSpec,
    progress: ProgressFn<'_>,
) -> Result<(Rbfn, TrainReport), TrainError> {
    with_threads(spec.threads.map(|t| t.get()), || {
        train_in_pool(sets, spec, progress)
    })?
}

fn train_in_pool(
    sets: &[&Dataset],
    spec: &TrainSpec,
    progress: ProgressFn<'_>,
) -> Result<(Rbfn, TrainReport), TrainError> {
    let sources = Dataset::sources(sets, spec.mix_ropes)?;
    let prior = JacobianPrior::fit(spec.prior, spec.angular_by_length, sets);
    let (nrm, data) = TrainData::prepare(sets, spec, &prior)?;
    let q = spec.neurons.get();
    if data.len() < q.max(2) {
        return Err(TrainError::TooFewSamples {
            samples: data.len(),
            neurons: q,
        });
    }
    let clock = Instant::now();
    let mut rng = Rng::new(spec.seed);
    let (mu, sigma) = kmeans::init_neurons(&data.phi, data.d, &kmeans_config(spec), &mut rng);
    let kmeans_seconds = clock.elapsed().as_secs_f64();
    let mut model = Rbfn::with_input(
        &sets[0].meta.layout(),
        spec.input,
        spec.angular_by_length,
        nrm,
        mu,
        sigma,
    );
    model.provenance = sources;
    model.prior = prior;
    let mut report = TrainReport {
        samples: data.len(),
        kmeans_seconds,
        ..TrainReport::default()
    };
    let clock = Instant::now();
    fit(&mut model, &data, spec, &mut rng, progress, &mut report)?;
    report.train_seconds = clock.elapsed().as_secs_f64();
    Ok((model, report))
}

/// Adam epochs on an initialised model (the inner loop of [`train`]).
#[doc(hidden)] // Public for the `train_speed` bench, not part of the API.
pub fn fit(
    model: &mut Rbfn,
    data: &TrainData,
    spec: &TrainSpec,
    rng: &mut Rng,
    progress: ProgressFn<'_>,
    report: &mut TrainReport,
) -> Result<(), TrainError> {
    let batch = spec.batch.get();
    let chunks_per_batch = batch.div_ceil(CHUNK);
    let mut workspaces: Vec<Workspace> = (0..chunks_per_batch)
        .map(|_| Workspace::new(model, CHUNK))
        .collect();
    let mut total = Gradients::zeros(model);
    let (mut adam_w, mut adam_mu, mut adam_sigma) = (
        Adam::new(model.w.len()),
        Adam::new(model.mu.len()),
        Adam::new(model.sigma.len()),
    );
    let mut order: Vec<usize> = (0..data.len()).collect();
    let lr = spec.learning_rate.get();
    let beta = spec.beta.get();
    let mut t = 0;
    for epoch in 1..=spec.epochs.get() {
        let clock = Instant::now();
        rng.shuffle(&mut order);
        let mut epoch_loss = 0.0;
        for rows in order.chunks(batch) {
            let scale = 1.0 / rows.len() as f32;
            let frozen: &Rbfn = model;
            let losses: Vec<f64> = workspaces
                .par_iter_mut()
                .zip(rows.par_chunks(CHUNK))
                .map(|(ws, chunk)| {
                    ws.grad.clear();
                    chunk_loss_and_grad(frozen, data, chunk, beta, scale, ws)
                })
                .collect();
            total.clear();
            for ws in workspaces.iter().take(rows.len().div_ceil(CHUNK)) {
                total.add(&ws.grad);
            }
            epoch_loss += losses.iter().sum::<f64>();
            t += 1;
            adam_w.step(&mut model.w, &total.w, lr, t);
            adam_mu.step(&mut model.mu, &total.mu, lr, t);
            adam_sigma.step(&mut model.sigma, &total.sigma, lr, t);
        }
        let mean = epoch_loss / data.len() as f64;
        if !mean.is_finite() {
            return Err(TrainError::Diverged { epoch, loss: mean });
        }
        report.epoch_loss.push(mean);
        report.epoch_seconds.push(clock.elapsed().as_secs_f64());
        progress.report(Progress {
            stage: Stage::Training,
            done: epoch as u64,
            total: spec.epochs.get() as u64,
            seconds_per_unit: 0.0,
            loss: Some(mean),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::learn::dataset::DatasetMeta;
    use crate::learn::layout::{GripperKind, Layout};
    use crate::scene::InputRepresentation;

    /// Random rows of `layout` (poses with unit quaternions), prepared as `input` with a
    /// random network on them.
    fn random_problem_of(
        rows: usize,
        layout: &Layout,
        input: InputRepresentation,
        angular_by_length: bool,
    ) -> (Rbfn, TrainData) {
        let q = 5;
        let mut rng = Rng::new(3);
        let mut g = |s: f64| (rng.normal() * s) as f32;
        let mut set = Dataset::empty(DatasetMeta::external(layout, 0.1, "random"));
        for t in 0..rows {
            set.t.push(t as f32 * 0.1);
            set.episode.push(0);
            for kind in &layout.grippers {
                set.r.extend((0..3).map(|_| g(0.2)));
                if *kind == GripperKind::SixDof {
                    let quat: Vec<f32> = (0..4).map(|_| g(1.0)).collect();
                    let norm = quat.iter().map(|v| v * v).sum::<f32>().sqrt();
                    set.r.extend(quat.iter().map(|v| v / norm));
                }
            }
            set.rdot.extend((0..layout.n()).map(|_| g(0.05)));
            set.x.extend((0..3 * layout.m).map(|_| g(0.3)));
            set.xdot.extend((0..3 * layout.m).map(|_| g(0.08)));
        }
        let spec = TrainSpec {
            input,
            angular_by_length,
            ..TrainSpec::default()
        };
        let (nrm, data) =
            TrainData::prepare(&[&set], &spec, &JacobianPrior::None).expect("random data prepare");
        let d = data.d;
        let mu: Vec<f32> = (0..q * d).map(|_| g(1.0)).collect();
        let sigma: Vec<f32> = (0..q).map(|_| 1.5 * (d as f32).sqrt() + g(0.1)).collect();
        let mut model = Rbfn::with_input(layout, input, angular_by_length, nrm, mu, sigma);
        model.w.iter_mut().for_each(|w| *w = g(0.5));
        (model, data)
    }

    fn random_problem(rows: usize) -> (Rbfn, TrainData) {
        random_problem_of(
            rows,
            &Layout::paper(2),
            InputRepresentation::WorldPositions,
            false,
        )
    }

    /// Central differences in f64 of the f32 loss, against the analytic gradient.
    #[test]
    fn gradients_match_finite_differences() {
        let (model, data) = random_problem(40);
        check_gradients(&model, &data);
    }

    /// The same for a 6-DoF gripper and for two (n = 6, 12), on both input representations.
    #[test]
    fn gradients_match_finite_differences_for_rotating_grippers() {
        for grippers in [vec![GripperKind::SixDof], vec![GripperKind::SixDof; 2]] {
            for (input, by_length) in [
                (InputRepresentation::WorldPositions, false),
                (InputRepresentation::Relative, true),
            ] {
                let layout = Layout::new(3, grippers.clone());
                let (model, data) = random_problem_of(40, &layout, input, by_length);
                assert_eq!((data.n, data.d), (layout.n(), 9 + 6 * grippers.len()));
                check_gradients(&model, &data);
            }
        }
    }

    fn check_gradients(model: &Rbfn, data: &TrainData) {
        let rows: Vec<usize> = (0..data.len()).collect();
        // beta = 0.7 exercises both branches of the smooth-L1 loss.
        let beta = 0.7;
        let (_, grad) = loss_and_gradient(model, data, &rows, beta);
        let loss_with = |f: &dyn Fn(&mut Rbfn)| {
            let mut m = model.clone();
            f(&mut m);
            loss_and_gradient(&m, data, &rows, beta).0
        };
        let h = 1e-2f32;
        let mut worst: f64 = 0.0;
        let mut check = |name: &str, analytic: f32, plus: f64, minus: f64| {
            let numeric = (plus - minus) / (2.0 * h as f64);
            let err =
                (numeric - analytic as f64).abs() / (numeric.abs() + analytic.abs() as f64 + 1e-2);
            worst = worst.max(err);
            assert!(
                err < 2e-2,
                "{name}: analytic {analytic} vs numeric {numeric}"
            );
        };
        for i in (0..model.w.len()).step_by(7) {
            let p = loss_with(&|m| m.w[i] += h);
            let n = loss_with(&|m| m.w[i] -= h);
            check(&format!("w[{i}]"), grad.w[i], p, n);
        }
        for i in 0..model.mu.len() {
            let p = loss_with(&|m| m.mu[i] += h);
            let n = loss_with(&|m| m.mu[i] -= h);
            check(&format!("mu[{i}]"), grad.mu[i], p, n);
        }
        for i in 0..model.sigma.len() {
            let p = loss_with(&|m| m.sigma[i] += h);
            let n = loss_with(&|m| m.sigma[i] -= h);
            check(&format!("sigma[{i}]"), grad.sigma[i], p, n);
        }
        assert!(worst < 2e-2);
    }

    #[test]
    fn chunked_gradient_equals_whole_batch_gradient() {
        let (model, data) = random_problem(300);
        let rows: Vec<usize> = (0..300).collect();
        let (_, whole) = loss_and_gradient(&model, &data, &rows, 1.0);
        let mut sum = Gradients::zeros(&model);
        for chunk in rows.chunks(CHUNK) {
            let mut ws = Workspace::new(&model, CHUNK);
            chunk_loss_and_grad(&model, &data, chunk, 1.0, 1.0 / 300.0, &mut ws);
            sum.add(&ws.grad);
        }
        for (a, b) in sum.w.iter().zip(&whole.w) {
            assert!((a - b).abs() <= 1e-4 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }
}
