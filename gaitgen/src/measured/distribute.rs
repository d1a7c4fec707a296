//! The distributed method (`--method distributed`): the external loads are those the motion
//! needs, shared between the force sets as measured. The rule is the reference solver's
//! [`Reference::solve_distributed`](crate::dynamics::Reference::solve_distributed) (the
//! floating phase's inverse dynamics without loads leaves the total at the root, which is
//! shared in the proportion of the measured vertical forces, each set's centre of pressure its
//! measured one moved by one common correction); here are what counts as loaded and what the
//! summary reports. A set whose vertical force is 20 N or less is not loaded and takes
//! nothing; with none loaded (flight, or no foot on a plate) no load is applied and the
//! residuals stay. For a model in OpenSim's frame (Y up, an imported model) "vertical" is the
//! model's Y.

/// The vertical force (N) above which a set counts as loaded.
pub const LOADED: f64 = 20.0;

/// What sharing did at a frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sharing {
    /// The common correction of the centres of pressure (m, in gaitgen's horizontal axes);
    /// `None` when nothing was loaded.
    pub correction: Option<[f64; 2]>,
    /// The largest |shared force − measured force| of a loaded segment (N).
    pub force_change: f64,
}
