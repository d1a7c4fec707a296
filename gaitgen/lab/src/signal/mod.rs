//! Signal processing of measured gait data, before inverse dynamics: zero-lag low-pass
//! filtering, derivatives, resampling to a common rate, gait events from force plates, and
//! normalisation to the gait cycle. Everything works on plain slices of uniformly sampled
//! `f64` and returns a [`SignalError`] instead of panicking, whatever the input.
//!
//! # Filtering
//! [`Butterworth`]: a second-order low-pass section designed by the bilinear transform with
//! pre-warping, run forward then backward ([`Butterworth::filtfilt`], as SciPy's
//! `filtfilt(padtype='odd')`: odd-reflection padding of 9 samples and steady-state initial
//! conditions, checked against SciPy to 1e-12). The combined response is 4th order with zero
//! phase. **The cut-off given is that of the single pass** by default
//! ([`CutoffConvention::SinglePass`], Winter's and most of the literature's convention): the
//! pair then has −6 dB at the cut-off and −3 dB at 0.802 times it (in the pre-warped
//! frequency `tan(π f / f_s)`).
//! [`CutoffConvention::DoublePass`] applies Winter's correction (exactly, in the pre-warped
//! frequency: [`DOUBLE_PASS_CORRECTION`]) so that the pair has −3 dB at the cut-off given.
//! In Hz the factor is 0.802 only to first order in `f_c / f_s`: for 6 Hz at 100 Hz the
//! single pass is designed at 7.43 Hz (Winter's `6 / 0.802` = 7.48 Hz), and with the
//! single-pass convention the pair's −3 dB point is at 4.835 Hz (0.806 × 6 Hz).
//!
//! # Derivatives: finite differences, not a quintic spline
//! [`velocity`], [`acceleration`] and [`derivative`] use central differences of order 6 by
//! default ([`Accuracy`]: 2, 4, 6 or 8), with the samples at each end taken by non-centred
//! stencils of the same order (Fornberg weights over the `p + 1` — first derivative — or
//! `p + 2` — second — samples nearest the end).
//!
//! Measured on `sin(2π f t)` sampled at 100 Hz for 2 s, largest error relative to the exact
//! derivative's amplitude (`2πf` for the velocity, `(2πf)²` for the acceleration), over the
//! interior and over the 5 samples at each end:
//!
//! | f (Hz) | velocity, order 6: interior / ends | acceleration, order 6: interior / ends | quintic spline (SciPy `make_interp_spline(k=5)`) velocity / acceleration, ends |
//! |---|---|---|---|
//! | 1 | 4.4e-10 / 8.7e-9 | 1.1e-10 / 7.6e-9 | 1.1e-8 / 8.3e-7 |
//! | 2 | 2.8e-8 / 5.3e-7 | 7.0e-9 / 9.6e-7 | 7.1e-7 / 2.6e-5 |
//! | 3 | 3.2e-7 / 5.6e-6 | 8.0e-8 / 1.6e-5 | 7.9e-6 / 2.0e-4 |
//! | 4 | 1.8e-6 / 2.8e-5 | 4.4e-7 / 1.1e-4 | 4.4e-5 / 8.2e-4 |
//! | 5 | 6.7e-6 / 9.1e-5 | 1.7e-6 / 5.0e-4 | 1.6e-4 / 2.4e-3 |
//! | 6 | 2.0e-5 / 2.2e-4 | 5.0e-6 / 1.6e-3 | 4.8e-4 / 5.9e-3 |
//!
//! Other orders at 6 Hz (velocity interior / ends, acceleration interior / ends): order 4:
//! 6.6e-4 / 3.2e-3, 2.2e-4 / 1.1e-2; order 8: 6.2e-7 / 9.2e-6, 1.3e-7 / 2.2e-4. The
//! formulas of order `p` are exact, to rounding, for polynomials of degree up to `p`, for both
//! derivatives and at every sample (tested for p = 2, 4, 6, 8), and not for degree `p + 2` at
//! the ends. The test `derivatives_of_sines_within_measured_bounds` holds the library to
//! these figures within a factor 1.5 either way; `print_derivative_errors` (ignored) prints
//! them.
//!
//! (The spline's figures were measured with SciPy 1.17; the quintic spline is not
//! implemented here.) The interpolating quintic spline is better than order 6 for the velocity in the interior
//! (2.7e-6 at 6 Hz) but worse at the ends for both derivatives and worse everywhere for the
//! acceleration (3.9e-5 interior at 6 Hz), the quantity inverse dynamics needs most; order 8
//! beats it everywhere. Differences are also local (a bad sample spoils `p + 1` outputs, not
//! the whole curve), need no linear solve, and on data already low-passed at 6 Hz a smoothing
//! spline's own smoothing is redundant. The price of high order is noise gain at the ends:
//! the root sum of squares of the weights (times `hᵈ`), i.e. the amplification of white
//! noise, is for order 6: velocity 1.08 interior, 12.6 at the end sample; acceleration 3.46
//! and 85.8 (order 4: 0.95 / 5.6 and 3.13 / 26.3; order 8: 1.17 / 32.7 and 3.65 / 279).
//! Filter before differentiating, and trust the last few accelerations less (the filter's
//! end error, a few % of the range over the first 5 samples, dominates there anyway).
//!
//! # Resampling and interpolation
//! [`resample`]: integer down-sampling ratios (1000 Hz analog to 100 Hz) by the zero-delay
//! mean over each output sample's interval ([`downsample_mean`]); any other ratio by a
//! not-a-knot cubic spline ([`CubicSpline`], C², exact for cubics). [`interpolate`] evaluates
//! a signal at arbitrary times (to align a `.mot` at one rate with forces at another).
//!
//! # Gait events and cycles
//! [`detect_contacts`]: foot strikes and foot offs from a plate's vertical force, threshold
//! (20 N) with hysteresis (±5 N) and a minimum contact (0.05 s), sub-sample crossing times
//! by linear interpolation between the two samples that straddle the threshold (on a
//! noise-free 60 ms raised-cosine loading ramp: within 0.23 sample at 100 Hz, 0.017 sample
//! at 1000 Hz; with 1–2 N of noise at 1000–2000 Hz, within one sample).
//! [`GaitEvent`] holds events from other sources (C3D: label `"Foot Strike"`, context
//! `"Left"`, time); [`cycles`] and [`cycles_of_side`] give the cycles between consecutive foot
//! strikes of one side.
//!
//! # Normalisation
//! [`normalize_cycle`] / [`normalize_cycles`]: a signal between two event times at `N` points
//! (default [`DEFAULT_POINTS`] = 101, 0–100 %) by cubic interpolation; [`mean_sd`]: mean and
//! standard deviation across cycles.
//!
//! # Example
//! ```
//! use gaitgen_lab::signal::{
//!     Butterworth, ContactOptions, DEFAULT_POINTS, acceleration, cycles, detect_contacts,
//!     normalize_cycles, resample, velocity,
//! };
//! let rate = 100.0;
//! let angle: Vec<f64> = (0..300).map(|i| (2.0 * std::f64::consts::PI * i as f64 / 110.0).sin()).collect();
//! let filtered = Butterworth::low_pass(6.0, rate)?.filtfilt(&angle)?;
//! let omega = velocity(&filtered, rate)?;
//! let alpha = acceleration(&filtered, rate)?;
//! assert_eq!((omega.len(), alpha.len()), (300, 300));
//!
//! // Vertical force at 1000 Hz, down-sampled to the 100 Hz of the markers.
//! let fz: Vec<f64> = (0..3000)
//!     .map(|i| if (i % 1100) > 200 && (i % 1100) < 850 { 700.0 } else { 0.0 })
//!     .collect();
//! let fz_100 = resample(&fz, 1000.0, 100.0)?;
//! assert_eq!(fz_100.len(), 300);
//! let contacts = detect_contacts(&fz, 1000.0, 0.0, &ContactOptions::default())?;
//! let strikes: Vec<f64> = contacts.iter().filter_map(|c| c.foot_strike).collect();
//! let cycles = cycles(&strikes)?;
//! let normalised = normalize_cycles(&filtered, rate, 0.0, &cycles, DEFAULT_POINTS)?;
//! assert_eq!(normalised.len(), 2);
//! assert_eq!(normalised[0].len(), 101);
//! # Ok::<(), gaitgen_lab::signal::SignalError>(())
//! ```

mod cycle;
mod derivative;
mod error;
mod events;
mod filter;
mod resample;

pub use cycle::{CycleStats, DEFAULT_POINTS, mean_sd, normalize_cycle, normalize_cycles};
pub use derivative::{
    Accuracy, Derivative, acceleration, derivative, derivative_into, min_len, velocity,
};
pub use error::{MAX_OUTPUT_LEN, MIN_CUTOFF_FRACTION, Result, SignalError};
pub use events::{
    Contact, ContactOptions, GaitCycle, GaitEvent, Side, contact_events, cycles, cycles_of_side,
    detect_contacts,
};
pub use filter::{
    Butterworth, CutoffConvention, DEFAULT_PAD_LEN, DOUBLE_PASS_CORRECTION, low_pass_filtfilt,
};
pub use resample::{CubicSpline, TIME_TOLERANCE_SAMPLES, downsample_mean, interpolate, resample};
