//! Many cycles at once, across cores (rayon): population studies and parameter sweeps.

use rayon::prelude::*;

use super::evaluate::{CycleModel, Evaluator};
use super::motion::Motion;

/// Evaluates every motion with `samples` samples on all cores and maps each evaluated cycle
/// through `summary` (which reads the [`Evaluator`]'s per-sample results). Each worker thread
/// gets its own copy of `model` and its own evaluator; results are in the order of `motions`.
pub fn evaluate_all<M, R, F>(model: &M, motions: &[Motion], samples: usize, summary: F) -> Vec<R>
where
    M: CycleModel + Clone + Send + Sync,
    R: Send,
    F: Fn(&Evaluator) -> R + Sync,
{
    let order = motions.iter().map(Motion::max_order).max().unwrap_or(0);
    motions
        .par_iter()
        .map_init(
            || (model.clone(), Evaluator::new(model.model(), samples, order)),
            |(m, ev), motion| {
                ev.run(motion, m);
                summary(ev)
            },
        )
        .collect()
}
