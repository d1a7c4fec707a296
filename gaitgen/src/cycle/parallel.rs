//! Many cycles at once, across cores (rayon): population studies and parameter sweeps.

use rayon::prelude::*;

use super::evaluate::{CycleModel, Evaluator};
use super::motion::Motion;

/// Evaluates every motion on all cores and maps each evaluated cycle through `summary` (which
/// reads the [`Evaluator`]'s per-sample results). The motions are split into one contiguous
/// chunk per worker thread; each chunk runs on its own copy of `model` and of `evaluator`
/// (which sets the samples and whether residuals are computed). Results are in the order of
/// `motions`.
pub fn evaluate_all<M, R, F>(
    model: &M,
    evaluator: &Evaluator,
    motions: &[Motion],
    summary: F,
) -> Vec<R>
where
    M: CycleModel + Clone + Send + Sync,
    R: Send,
    F: Fn(&Evaluator) -> R + Sync,
{
    let chunk = motions.len().div_ceil(rayon::current_num_threads()).max(1);
    motions
        .par_chunks(chunk)
        .flat_map_iter(|chunk| {
            let (mut m, mut ev) = (model.clone(), evaluator.clone());
            chunk
                .iter()
                .map(|motion| {
                    ev.run(motion, &mut m);
                    summary(&ev)
                })
                .collect::<Vec<R>>()
        })
        .collect()
}
