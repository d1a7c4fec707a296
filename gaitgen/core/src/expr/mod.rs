//! Symbolic expressions for the generator: a hash-consed DAG of scalar operations.
//!
//! * [`graph`]: the nodes and their interning (common subexpressions shared by construction);
//! * [`simplify`]: the rewrite rules applied as each node is built, as small named passes;
//! * [`scalar`]: [`Expr`], a scalar type recording into a graph, so the same generic recursion
//!   that runs in f64 for the reference runs symbolically for the generator;
//! * [`analysis`]: what is live from the outputs, operation counts;
//! * [`reverse`]: reverse-mode differentiation, adjoints as nodes of the same graph;
//! * [`eval`]: numeric evaluation, once or as a reusable [`eval::Tape`].

pub mod analysis;
pub mod eval;
pub mod graph;
pub mod reverse;
pub mod scalar;
pub mod simplify;

pub use analysis::{OpCounts, live_nodes};
pub use eval::Tape;
pub use graph::{Graph, Id, Node};
pub use scalar::{Expr, Recording};
