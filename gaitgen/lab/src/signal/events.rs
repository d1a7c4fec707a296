//! Gait events: foot contact from the vertical force of a force plate, events from other
//! sources (C3D files), and gait cycles.

use super::error::{Result, SignalError, check_finite, check_rate};

/// Settings of [`detect_contacts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOptions {
    /// Force (N) whose crossings are the events: foot strike where the vertical force rises
    /// through it, foot off where it falls through it. Default 20 N.
    pub threshold_n: f64,
    /// Half-width (N) of the hysteresis band: contact begins only once the force reaches
    /// `threshold_n + hysteresis_n` and ends only once it falls below
    /// `threshold_n − hysteresis_n`, so noise about the threshold does not chatter. The event
    /// times are still the crossings of `threshold_n` itself (the latest before the change of
    /// state). Default 5 N; 0 disables it.
    pub hysteresis_n: f64,
    /// Contacts shorter than this (s) are rejected as noise (a knock on the plate). Default
    /// 0.05 s; a walking stance lasts 0.5–0.8 s.
    pub min_duration_s: f64,
}

impl Default for ContactOptions {
    fn default() -> Self {
        Self {
            threshold_n: 20.0,
            hysteresis_n: 5.0,
            min_duration_s: 0.05,
        }
    }
}

/// One foot contact found by [`detect_contacts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Foot strike (heel strike): the time (s) at which the force rose through the threshold,
    /// interpolated linearly between the two samples that straddle it. `None` if the
    /// recording starts in contact.
    pub foot_strike: Option<f64>,
    /// Foot off (toe off): the time (s) at which the force fell through the threshold,
    /// interpolated likewise. `None` if the recording ends in contact.
    pub foot_off: Option<f64>,
    /// Start of the contact: `foot_strike`, or the first sample's time.
    pub start_s: f64,
    /// End of the contact: `foot_off`, or the last sample's time.
    pub end_s: f64,
}

impl Contact {
    /// `end_s − start_s`, in seconds.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// Foot contacts on one force plate from its vertical force `fz` (N, **positive upwards**:
/// the force of the plate on the foot; negate a plate's output that reads negative under
/// load), sample `i` at time `start_s + i / rate_hz`.
///
/// A contact begins when the force reaches `threshold_n + hysteresis_n` and ends when it
/// falls below `threshold_n − hysteresis_n`; its foot strike and foot off are the latest
/// crossings of `threshold_n` before those changes, at the linearly interpolated sub-sample
/// time. Contacts shorter than `min_duration_s` are dropped. Contacts are in time order.
///
/// # Errors
/// [`SignalError::InvalidRate`]; [`SignalError::InvalidParameter`] for a non-finite threshold,
/// a negative or non-finite hysteresis or minimum duration, or a non-finite `start_s`;
/// [`SignalError::NonFinite`] with the index of the first NaN or infinite sample;
/// [`SignalError::Overflow`] if an event time is not finite (absurd rate or start time).
/// An empty signal gives no contacts.
pub fn detect_contacts(
    fz: &[f64],
    rate_hz: f64,
    start_s: f64,
    options: &ContactOptions,
) -> Result<Vec<Contact>> {
    check_rate(rate_hz)?;
    let ContactOptions {
        threshold_n: thr,
        hysteresis_n: hys,
        min_duration_s,
    } = *options;
    let bad = |name: &'static str, value: f64, expected: &'static str| {
        Err(SignalError::InvalidParameter {
            name,
            value,
            expected,
        })
    };
    if !thr.is_finite() {
        return bad("threshold_n", thr, "a finite force in N");
    }
    if !(hys.is_finite() && hys >= 0.0) {
        return bad("hysteresis_n", hys, "a finite force of at least 0 N");
    }
    if !(min_duration_s.is_finite() && min_duration_s >= 0.0) {
        return bad(
            "min_duration_s",
            min_duration_s,
            "a finite time of at least 0 s",
        );
    }
    if !start_s.is_finite() {
        return bad("start_s", start_s, "a finite time in seconds");
    }
    check_finite(fz)?;
    let on_level = thr + hys;
    let off_level = thr - hys;
    let time = |i: f64| start_s + i / rate_hz;
    // Sub-sample time of the latest crossing of `thr` in direction `rising` at a sample pair
    // (k−1, k) with from < k ≤ to; None if there is none.
    let crossing = |from: usize, to: usize, rising: bool| -> Option<f64> {
        (from + 1..=to).rev().find_map(|k| {
            let (&f0, &f1) = (fz.get(k - 1)?, fz.get(k)?);
            let crosses = if rising {
                f0 < thr && f1 >= thr
            } else {
                f0 >= thr && f1 < thr
            };
            crosses.then(|| {
                let frac = (thr - f0) / (f1 - f0);
                // NaN only if both differences overflow (samples near ±f64::MAX).
                let frac = if frac.is_nan() {
                    0.5
                } else {
                    frac.clamp(0.0, 1.0)
                };
                time((k - 1) as f64 + frac)
            })
        })
    };
    let last_time = time(fz.len().saturating_sub(1) as f64);
    let mut contacts = Vec::new();
    let mut in_contact = false;
    // Sample where the current state began (the previous change of state).
    let mut since = 0usize;
    let mut strike: Option<f64> = None;
    for (i, &f) in fz.iter().enumerate() {
        if !in_contact && f >= on_level {
            in_contact = true;
            strike = if i == 0 {
                None
            } else {
                crossing(since, i, true)
            };
            since = i;
        } else if in_contact && f < off_level {
            in_contact = false;
            // The force was at least `thr` at `since` and is below it at `i`: a falling
            // crossing lies between (the fallback is never used).
            let end = crossing(since, i, false).unwrap_or(time(i as f64));
            let start = strike.unwrap_or(start_s);
            contacts.push(Contact {
                foot_strike: strike,
                foot_off: Some(end),
                start_s: start,
                end_s: end,
            });
            since = i;
        }
    }
    if in_contact {
        contacts.push(Contact {
            foot_strike: strike,
            foot_off: None,
            start_s: strike.unwrap_or(start_s),
            end_s: last_time,
        });
    }
    contacts.retain(|c| c.duration_s() >= min_duration_s);
    // Times overflow only for absurd rates or start times (e.g. a rate of 1e-300 Hz).
    if contacts
        .iter()
        .any(|c| !(c.start_s.is_finite() && c.end_s.is_finite()))
    {
        return Err(SignalError::Overflow);
    }
    Ok(contacts)
}

/// Side of the body an event belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
}

impl Side {
    /// `"Left"` or `"Right"`, the C3D event context.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Left => "Left",
            Self::Right => "Right",
        }
    }
}

/// A gait event from any source (force plates, a C3D file's events, a user): a label such as
/// `"Foot Strike"`, a context such as `"Left"`, and a time. The strings are kept as given
/// (C3D files may hold other labels, e.g. `"General"` contexts); [`side`](Self::side),
/// [`is_foot_strike`](Self::is_foot_strike) and [`is_foot_off`](Self::is_foot_off) read the
/// usual ones, ignoring ASCII case and surrounding blanks.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitEvent {
    /// What happened: [`GaitEvent::FOOT_STRIKE`], [`GaitEvent::FOOT_OFF`] or another label.
    pub label: String,
    /// Where: `"Left"`, `"Right"`, or another context.
    pub context: String,
    /// When, in seconds.
    pub time_s: f64,
}

impl GaitEvent {
    /// The C3D label of a foot strike (heel strike, initial contact).
    pub const FOOT_STRIKE: &'static str = "Foot Strike";
    /// The C3D label of a foot off (toe off).
    pub const FOOT_OFF: &'static str = "Foot Off";

    /// A `"Foot Strike"` event of `side` at `time_s`.
    pub fn foot_strike(side: Side, time_s: f64) -> Self {
        Self {
            label: Self::FOOT_STRIKE.to_owned(),
            context: side.as_str().to_owned(),
            time_s,
        }
    }

    /// A `"Foot Off"` event of `side` at `time_s`.
    pub fn foot_off(side: Side, time_s: f64) -> Self {
        Self {
            label: Self::FOOT_OFF.to_owned(),
            context: side.as_str().to_owned(),
            time_s,
        }
    }

    /// The side named by the context (`"Left"`/`"Right"`, any case), if any.
    pub fn side(&self) -> Option<Side> {
        let c = self.context.trim();
        if c.eq_ignore_ascii_case("left") {
            Some(Side::Left)
        } else if c.eq_ignore_ascii_case("right") {
            Some(Side::Right)
        } else {
            None
        }
    }

    /// Whether the label is `"Foot Strike"` (any case).
    pub fn is_foot_strike(&self) -> bool {
        self.label.trim().eq_ignore_ascii_case(Self::FOOT_STRIKE)
    }

    /// Whether the label is `"Foot Off"` (any case).
    pub fn is_foot_off(&self) -> bool {
        self.label.trim().eq_ignore_ascii_case(Self::FOOT_OFF)
    }
}

/// The foot-strike and foot-off events of `contacts` (from [`detect_contacts`] on the plate
/// that `side` stepped on), in time order; contacts cut by the recording's ends give only the
/// events that were seen.
pub fn contact_events(contacts: &[Contact], side: Side) -> Vec<GaitEvent> {
    let mut events = Vec::new();
    for c in contacts {
        if let Some(t) = c.foot_strike {
            events.push(GaitEvent::foot_strike(side, t));
        }
        if let Some(t) = c.foot_off {
            events.push(GaitEvent::foot_off(side, t));
        }
    }
    events
}

/// One gait cycle of one side: from a foot strike to the next foot strike of the same foot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitCycle {
    /// Time of the foot strike that opens the cycle (0 %), in seconds.
    pub start_s: f64,
    /// Time of the next foot strike of the same side (100 %), in seconds.
    pub end_s: f64,
}

impl GaitCycle {
    /// `end_s − start_s`, in seconds.
    pub fn duration_s(&self) -> f64 {
        self.end_s - self.start_s
    }
}

/// The gait cycles between consecutive foot strikes of one side, `foot_strikes_s` in any
/// order (they are sorted; repeated times are merged). `n` strikes give `n − 1` cycles.
///
/// # Errors
/// [`SignalError::NonFinite`] with the index of the first NaN or infinite time.
pub fn cycles(foot_strikes_s: &[f64]) -> Result<Vec<GaitCycle>> {
    check_finite(foot_strikes_s)?;
    let mut t = foot_strikes_s.to_vec();
    t.sort_by(f64::total_cmp);
    t.dedup();
    Ok(t.windows(2)
        .filter_map(|w| match *w {
            [start_s, end_s] => Some(GaitCycle { start_s, end_s }),
            _ => None,
        })
        .collect())
}

/// The gait cycles of `side` from a list of events of any source: the foot-strike events of
/// that side ([`GaitEvent::is_foot_strike`], [`GaitEvent::side`]) given to [`cycles`].
///
/// # Errors
/// [`SignalError::NonFinite`] with the index (in `events`) of the first such event whose
/// time is NaN or infinite.
pub fn cycles_of_side(events: &[GaitEvent], side: Side) -> Result<Vec<GaitCycle>> {
    let mut strikes = Vec::new();
    for (index, e) in events.iter().enumerate() {
        if e.is_foot_strike() && e.side() == Some(side) {
            if !e.time_s.is_finite() {
                return Err(SignalError::NonFinite {
                    index,
                    value: e.time_s,
                });
            }
            strikes.push(e.time_s);
        }
    }
    cycles(&strikes)
}
