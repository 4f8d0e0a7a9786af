//! The offline learning layer: the RBFN that maps the DLO's shape to the Jacobians of all its
//! features, how it is trained and evaluated, and the data set files it learns from.
//!
//! Pure computation and file formats: it never imports Rapier (nor the simulation or control
//! layers), so models can be trained and evaluated on data from any source.
//!
//! - [`rbfn`]: the network (eqs. 3-7) and its model files.
//! - [`layout`]: the dimensions of a sample (features, grippers) and its CSV columns.
//! - [`input`]: the input representations the network can see the shape in.
//! - [`dataset`]: the CSV + RON-sidecar data set format.
//! - [`kmeans`]: k-means initialisation of the neurons.
//! - [`mod@train`]: Adam on the smooth-L1 loss (eqs. 8-10), deterministic for any thread count.
//! - [`prior`]: the constant and diminishing-rigidity Jacobians, as baselines and as priors.
//! - [`eval`]: offline metrics of any Jacobian model.
//! - [`linalg`]: sgemm, the truncated pseudo-inverse, the Jacobian layout.

pub mod dataset;
pub mod eval;
pub mod input;
pub mod kmeans;
pub mod layout;
pub mod linalg;
pub mod prior;
pub mod rbfn;
pub mod train;

// The whole learning layer on a known Jacobian field: no simulation involved.
#[cfg(test)]
mod known_field_tests;

pub use dataset::{
    DATASET_FORMAT_VERSION, DataSource, Dataset, DatasetError, DatasetMeta, DroppedEpisode,
};
pub use input::InputRepresentation;
pub use layout::{GripperKind, Layout};
pub use prior::{ConstantJacobian, DiminishingRigidity, JacobianPrior};
pub use rbfn::{ModelError, Normalisation, Rbfn};
pub use train::{TrainError, TrainReport, train};
