//! The numerical kernels behind the memories: Hamming distances, equation 2's
//! saliencies, the updates of equations 1, 3 and 4, recall over the locations
//! inside the cut, the k-d tree that finds them, and non-negative least squares.
//! Private to the crate; lib.rs re-exports the few names the layers above use.

pub mod hamming;
pub mod index;
pub mod nnls;
pub mod recall;
pub mod saliency;
pub mod simd;
pub mod update;
