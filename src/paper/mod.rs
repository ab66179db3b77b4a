//! The paper layer: the computations behind each figure of Lu, Kennedy, Williams & Lin (2008)
//! (Figs 4–9), and every statement of its Section 6 beside the library's result with a
//! verdict. Built on the public core API and the study layer's writers; behind the `study`
//! feature.

pub mod figures;
pub mod summary;
