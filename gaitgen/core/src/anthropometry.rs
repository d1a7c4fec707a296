//! Body-segment inertial parameters and joint geometry of the default gait model.
//!
//! # Source of the inertial parameters
//!
//! de Leva P. (1996). *Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters.*
//! Journal of Biomechanics 29(9):1223-1230, doi:10.1016/0021-9290(95)00178-6, **Table 4**
//! ("adjusted" Zatsiorsky-Seluyanov parameters), both the female and the male column:
//! mean segment lengths of the reference subjects, segment masses as a percentage of body
//! mass, centre-of-mass (CoM) positions as a percentage of segment length measured from the
//! first-named ("origin") endpoint, and the sagittal, transverse and longitudinal radii of
//! gyration about the CoM as a percentage of segment length.
//!
//! Table 4 gives two endpoint definitions for some segments. The rows used here are:
//! head+neck VERT-CERV (the alternative head row), upper trunk CERV-XYPH (the alternative
//! upper-trunk row), middle trunk XYPH-OMPH, lower trunk OMPH-MIDH, whole trunk CERV-MIDH
//! (used only for consistency checks), upper arm SJC-EJC, forearm EJC-WJC, hand WJC-MET3,
//! thigh HJC-KJC, shank KJC-LMAL, foot HEEL-TTIP; plus the length of the trunk row MIDS-MIDH,
//! which places the shoulder joint centres below CERV. Reference subjects: male 1741 mm,
//! 73.0 kg; female 1735 mm, 61.9 kg.
//!
//! # The 13 segments of the gait model
//!
//! pelvis = lower trunk (LPT, OMPH-MIDH); torso = upper + middle trunk (CERV-OMPH) combined;
//! head = head + neck (VERT-CERV); upper arm; forearm = forearm + hand combined; thigh; shank;
//! foot. Segments are combined by summing masses, taking the mass-weighted CoM and shifting
//! each part's inertia tensor to the combined CoM with the parallel-axis theorem before adding.
//! The model's lumbosacral joint (origin of pelvis and torso) is placed at de Leva's OMPH
//! boundary between the lower and middle trunk, and the neck joint at CERV.
//!
//! # Frames and axis mapping
//!
//! Ground: X right, Y forward, Z up. Each segment frame has its origin at the segment's
//! proximal joint and is parallel to the ground frame in the zero pose. Vertical limb segments
//! hang along -Z; torso and head extend along +Z; the pelvis hangs below the lumbosacral joint;
//! the foot extends forward (+Y) and down (-Z) from the ankle. de Leva's radii are about the
//! segment's sagittal (antero-posterior) axis, transverse (medio-lateral) axis and longitudinal
//! axis; so transverse maps to X, sagittal to Y, longitudinal to Z. The foot's long axis is
//! horizontal (heel to toe = Y) and its sagittal axis vertical: foot transverse -> X,
//! longitudinal -> Y, sagittal -> Z. (Check: the head is deeper than wide, so its moment about
//! the medio-lateral axis is the larger, and de Leva's transverse radius is the larger; the
//! trunk is wider than deep, and its sagittal radius is the larger.)
//!
//! # Scaling
//!
//! Masses scale with body mass; every length (segment lengths, CoM positions, joint offsets,
//! rocker) scales with `height / reference stature`; inertias scale with mass x length^2.
//! Joint geometry that Table 4 lacks is evaluated once for the de Leva reference subject
//! (sources next to each number in the private `body_geometry` function) and scaled the same way.
//!
//! Mass percentages: the male column sums to 100.00 %, the female column to 99.99 %
//! (rounding in the paper). The percentages are normalised by their sum so that the segment
//! masses always add up to the body mass.

use std::error::Error;
use std::fmt;
use std::fmt::Write as _;

mod seed;
pub use seed::{SEED_3D_BODY, SEED_PLANAR_BODY, seed_3d_toml, seed_planar_toml};

/// Sex of the subject: selects the de Leva (1996) column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Sex {
    Male,
    Female,
}

impl Sex {
    fn label(self) -> &'static str {
        match self {
            Sex::Male => "male",
            Sex::Female => "female",
        }
    }
}

/// Body side. Right is +X.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    Right,
    Left,
}

impl Side {
    /// +1 for the right side, -1 for the left.
    pub fn sign(self) -> f64 {
        match self {
            Side::Right => 1.0,
            Side::Left => -1.0,
        }
    }

    fn prefix(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
}

/// One row of de Leva (1996) Table 4 for one sex, in the units of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLevaSegment {
    /// Segment name as in the paper.
    pub name: &'static str,
    /// Endpoint from which the CoM position is measured (de Leva's "origin").
    pub origin: &'static str,
    /// The other endpoint.
    pub other: &'static str,
    /// Mean segment length of the reference subjects, mm.
    pub length_mm: f64,
    /// Segment mass, % of body mass.
    pub mass_percent: f64,
    /// CoM distance from `origin`, % of segment length.
    pub com_percent: f64,
    /// Sagittal radius of gyration about the CoM, % of segment length.
    pub r_sagittal_percent: f64,
    /// Transverse radius of gyration about the CoM, % of segment length.
    pub r_transverse_percent: f64,
    /// Longitudinal radius of gyration about the CoM, % of segment length.
    pub r_longitudinal_percent: f64,
}

/// The rows of de Leva (1996) Table 4 used by the gait model, for one sex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeLevaTable {
    /// Stature of the reference subjects, mm.
    pub stature_mm: f64,
    /// Body mass of the reference subjects, kg (informative only).
    pub body_mass_kg: f64,
    pub head: DeLevaSegment,
    pub trunk: DeLevaSegment,
    pub upper_trunk: DeLevaSegment,
    pub middle_trunk: DeLevaSegment,
    pub lower_trunk: DeLevaSegment,
    pub upper_arm: DeLevaSegment,
    pub forearm: DeLevaSegment,
    pub hand: DeLevaSegment,
    pub thigh: DeLevaSegment,
    pub shank: DeLevaSegment,
    pub foot: DeLevaSegment,
    /// Length of the trunk row MIDS-MIDH (mid-shoulder joint centres to mid-hip), mm.
    pub trunk_mids_midh_length_mm: f64,
}

const fn row(
    name: &'static str,
    origin: &'static str,
    other: &'static str,
    v: [f64; 6],
) -> DeLevaSegment {
    DeLevaSegment {
        name,
        origin,
        other,
        length_mm: v[0],
        mass_percent: v[1],
        com_percent: v[2],
        r_sagittal_percent: v[3],
        r_transverse_percent: v[4],
        r_longitudinal_percent: v[5],
    }
}

// Columns of every row: [length mm, mass %, CoM % of length from `origin`, r_sag %, r_trans %,
// r_long %], transcribed from de Leva (1996) Table 4. The head (VERT-CERV) and upper trunk
// (CERV-XYPH) rows are the table's alternative definitions; they were cross-checked against
// the primary rows (head VERT-MIDG 203.3/200.2 mm, upper trunk SUPR-XYPH 170.7/142.5 mm): the
// CoM distances from the common endpoint and the radii of gyration in mm agree to within the
// table's rounding. The trunk rows satisfy UPT + MPT + LPT = trunk in length and mass (tested).

/// de Leva (1996) Table 4, male column.
#[rustfmt::skip]
pub const DE_LEVA_MALE: DeLevaTable = DeLevaTable {
    stature_mm: 1741.0,
    body_mass_kg: 73.0,
    head:         row("head",         "VERT", "CERV", [242.9,  6.94, 50.02, 30.3, 31.5, 26.1]),
    trunk:        row("trunk",        "CERV", "MIDH", [603.3, 43.46, 51.38, 32.8, 30.6, 16.9]),
    upper_trunk:  row("upper trunk",  "CERV", "XYPH", [242.1, 15.96, 50.66, 50.5, 32.0, 46.5]),
    middle_trunk: row("middle trunk", "XYPH", "OMPH", [215.5, 16.33, 45.02, 48.2, 38.3, 46.8]),
    lower_trunk:  row("lower trunk",  "OMPH", "MIDH", [145.7, 11.17, 61.15, 61.5, 55.1, 58.7]),
    upper_arm:    row("upper arm",    "SJC",  "EJC",  [281.7,  2.71, 57.72, 28.5, 26.9, 15.8]),
    forearm:      row("forearm",      "EJC",  "WJC",  [268.9,  1.62, 45.74, 27.6, 26.5, 12.1]),
    hand:         row("hand",         "WJC",  "MET3", [ 86.2,  0.61, 79.00, 62.8, 51.3, 40.1]),
    thigh:        row("thigh",        "HJC",  "KJC",  [422.2, 14.16, 40.95, 32.9, 32.9, 14.9]),
    shank:        row("shank",        "KJC",  "LMAL", [434.0,  4.33, 44.59, 25.5, 24.9, 10.3]),
    foot:         row("foot",         "HEEL", "TTIP", [258.1,  1.37, 44.15, 25.7, 24.5, 12.4]),
    trunk_mids_midh_length_mm: 515.5,
};

/// de Leva (1996) Table 4, female column.
#[rustfmt::skip]
pub const DE_LEVA_FEMALE: DeLevaTable = DeLevaTable {
    stature_mm: 1735.0,
    body_mass_kg: 61.9,
    head:         row("head",         "VERT", "CERV", [243.7,  6.68, 48.41, 27.1, 29.5, 26.1]),
    trunk:        row("trunk",        "CERV", "MIDH", [614.8, 42.57, 49.64, 30.7, 29.2, 14.7]),
    upper_trunk:  row("upper trunk",  "CERV", "XYPH", [228.0, 15.45, 50.50, 46.6, 31.4, 44.9]),
    middle_trunk: row("middle trunk", "XYPH", "OMPH", [205.3, 14.65, 45.12, 43.3, 35.4, 41.5]),
    lower_trunk:  row("lower trunk",  "OMPH", "MIDH", [181.5, 12.47, 49.20, 43.3, 40.2, 44.4]),
    upper_arm:    row("upper arm",    "SJC",  "EJC",  [275.1,  2.55, 57.54, 27.8, 26.0, 14.8]),
    forearm:      row("forearm",      "EJC",  "WJC",  [264.3,  1.38, 45.59, 26.1, 25.7,  9.4]),
    hand:         row("hand",         "WJC",  "MET3", [ 78.0,  0.56, 74.74, 53.1, 45.4, 33.5]),
    thigh:        row("thigh",        "HJC",  "KJC",  [368.5, 14.78, 36.12, 36.9, 36.4, 16.2]),
    shank:        row("shank",        "KJC",  "LMAL", [432.3,  4.81, 44.16, 27.1, 26.7,  9.3]),
    foot:         row("foot",         "HEEL", "TTIP", [228.3,  1.29, 40.14, 29.9, 27.9, 13.9]),
    trunk_mids_midh_length_mm: 497.9,
};

/// The de Leva (1996) Table 4 column for `sex`.
pub fn de_leva_table(sex: Sex) -> &'static DeLevaTable {
    match sex {
        Sex::Male => &DE_LEVA_MALE,
        Sex::Female => &DE_LEVA_FEMALE,
    }
}

impl DeLevaTable {
    /// Mass percentages of the 13 gait-model segments (limbs counted twice), in % of body
    /// mass, as printed in the paper (before normalisation).
    pub fn model_mass_percent_sum(&self) -> f64 {
        self.lower_trunk.mass_percent
            + self.upper_trunk.mass_percent
            + self.middle_trunk.mass_percent
            + self.head.mass_percent
            + 2.0
                * (self.upper_arm.mass_percent
                    + self.forearm.mass_percent
                    + self.hand.mass_percent
                    + self.thigh.mass_percent
                    + self.shank.mass_percent
                    + self.foot.mass_percent)
    }
}

/// Inertial parameters of one rigid segment of the gait model.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentParameters {
    /// Segment name as used in the skeleton file (e.g. "right_thigh").
    pub name: &'static str,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in the segment frame, m.
    pub com: [f64; 3],
    /// Principal moments of inertia about the CoM along the segment X, Y, Z axes, kg m^2.
    pub inertia: [f64; 3],
    /// Segment length, m: distance from the proximal joint to the distal joint (pelvis:
    /// lumbosacral to mid-hip; torso: lumbosacral to neck; head: neck to vertex; forearm:
    /// elbow to wrist; foot: heel to toe tip).
    pub length: f64,
}

/// Joint positions and foot geometry of the default skeleton, in metres, for the scaled body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyGeometry {
    /// Lumbosacral joint (OMPH) to the mid-point between the hip joint centres (MIDH), along -Z.
    pub pelvis_height: f64,
    /// Distance between the two hip joint centres (along X).
    pub hip_width: f64,
    /// Lumbosacral joint (OMPH) to the neck joint (CERV), along +Z.
    pub torso_length: f64,
    /// Neck joint (CERV) to the mid-point of the shoulder joint centres (MIDS), along -Z.
    pub shoulder_drop: f64,
    /// Distance between the two shoulder joint centres (along X).
    pub shoulder_width: f64,
    /// Neck joint (CERV) to the vertex.
    pub head_length: f64,
    pub upper_arm_length: f64,
    pub forearm_length: f64,
    pub hand_length: f64,
    pub thigh_length: f64,
    pub shank_length: f64,
    /// Heel to toe tip.
    pub foot_length: f64,
    /// Height of the ankle joint centre above the floor when standing.
    pub ankle_height: f64,
    /// Horizontal distance from the back of the heel forward to the ankle joint centre.
    pub heel_to_ankle: f64,
    /// Hip joint centre height in the zero pose: thigh + shank + ankle height.
    pub leg_length: f64,
    /// Radius of the circular rollover rocker.
    pub rocker_radius: f64,
    /// Rocker centre in the foot frame.
    pub rocker_centre: [f64; 3],
}

impl BodyGeometry {
    /// Hip joint centre in the pelvis frame.
    pub fn hip_origin(&self, side: Side) -> [f64; 3] {
        [side.sign() * 0.5 * self.hip_width, 0.0, -self.pelvis_height]
    }

    /// Shoulder joint centre in the torso frame.
    pub fn shoulder_origin(&self, side: Side) -> [f64; 3] {
        [
            side.sign() * 0.5 * self.shoulder_width,
            0.0,
            self.torso_length - self.shoulder_drop,
        ]
    }

    /// Neck joint in the torso frame.
    pub fn neck_origin(&self) -> [f64; 3] {
        [0.0, 0.0, self.torso_length]
    }

    /// Elbow joint in the upper-arm frame.
    pub fn elbow_origin(&self) -> [f64; 3] {
        [0.0, 0.0, -self.upper_arm_length]
    }

    /// Knee joint in the thigh frame.
    pub fn knee_origin(&self) -> [f64; 3] {
        [0.0, 0.0, -self.thigh_length]
    }

    /// Ankle joint in the shank frame.
    pub fn ankle_origin(&self) -> [f64; 3] {
        [0.0, 0.0, -self.shank_length]
    }

    /// Ankle (foot origin) in the ground frame for rollover angle `t` (rad), with the
    /// rocker rolling without slipping on z = 0 from the ground origin:
    /// `(0, -r t, r) - R_X(t) c`.
    pub fn ankle_in_ground(&self, t: f64) -> [f64; 3] {
        let r = self.rocker_radius;
        let c = self.rocker_centre;
        let (s, co) = t.sin_cos();
        let rc = [c[0], co * c[1] - s * c[2], s * c[1] + co * c[2]];
        [-rc[0], -r * t - rc[1], r - rc[2]]
    }
}

/// Segment parameters and joint geometry of the whole gait model for one subject.
#[derive(Debug, Clone, PartialEq)]
pub struct Anthropometry {
    pub sex: Sex,
    /// The 13 segments, in skeleton-file order: pelvis, torso, head, right_upper_arm,
    /// right_forearm, left_upper_arm, left_forearm, right_thigh, right_shank, right_foot,
    /// left_thigh, left_shank, left_foot.
    pub segments: Vec<SegmentParameters>,
    pub geometry: BodyGeometry,
    /// Body mass, kg.
    pub body_mass: f64,
    /// Stature, m.
    pub height: f64,
}

impl Anthropometry {
    /// The segment called `name`, if any.
    pub fn segment(&self, name: &str) -> Option<&SegmentParameters> {
        self.segments.iter().find(|s| s.name == name)
    }

    /// Sum of the segment masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.mass).sum()
    }
}

/// Invalid input to the anthropometric model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AnthropometryError {
    /// Body mass not finite or not positive (kg).
    InvalidBodyMass(f64),
    /// Height not finite or not positive (m).
    InvalidHeight(f64),
    /// The inputs are valid numbers but so extreme that a derived value overflowed.
    NonFiniteResult,
}

impl fmt::Display for AnthropometryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnthropometryError::InvalidBodyMass(m) => {
                write!(f, "body mass must be finite and positive (kg), got {m}")
            }
            AnthropometryError::InvalidHeight(h) => {
                write!(f, "height must be finite and positive (m), got {h}")
            }
            AnthropometryError::NonFiniteResult => {
                write!(
                    f,
                    "body mass and height are too extreme: a derived value is not finite"
                )
            }
        }
    }
}

impl Error for AnthropometryError {}

/// A rigid part: mass, CoM and inertia tensor about its own CoM, all in one frame.
#[derive(Debug, Clone, Copy)]
struct Part {
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
}

impl Part {
    fn principal(mass: f64, com: [f64; 3], moments: [f64; 3]) -> Part {
        let mut inertia = [[0.0; 3]; 3];
        for (i, m) in moments.iter().enumerate() {
            inertia[i][i] = *m;
        }
        Part { mass, com, inertia }
    }

    fn diagonal(&self) -> [f64; 3] {
        [self.inertia[0][0], self.inertia[1][1], self.inertia[2][2]]
    }
}

/// Combine rigid parts into one: total mass, mass-weighted CoM, and the sum of the parts'
/// inertia tensors each shifted to the combined CoM (parallel-axis theorem,
/// `I + m (|d|^2 E - d d^T)` with `d` the part's CoM relative to the combined CoM).
fn combine(parts: &[Part]) -> Part {
    let mass: f64 = parts.iter().map(|p| p.mass).sum();
    let mut com = [0.0; 3];
    for p in parts {
        for (c, x) in com.iter_mut().zip(p.com) {
            *c += p.mass * x;
        }
    }
    for c in &mut com {
        *c /= mass;
    }
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [p.com[0] - com[0], p.com[1] - com[1], p.com[2] - com[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for i in 0..3 {
            for j in 0..3 {
                let delta = if i == j { d2 } else { 0.0 };
                inertia[i][j] += p.inertia[i][j] + p.mass * (delta - d[i] * d[j]);
            }
        }
    }
    Part { mass, com, inertia }
}

/// Scaled quantities of one de Leva row.
struct Scaled {
    mass: f64,
    length: f64,
    com_fraction: f64,
    /// Moments about the CoM for the sagittal, transverse and longitudinal axes.
    moments_stl: [f64; 3],
}

fn scale_row(row: &DeLevaSegment, body_mass: f64, length_scale: f64, percent_sum: f64) -> Scaled {
    let mass = body_mass * row.mass_percent / percent_sum;
    let length = row.length_mm * 1e-3 * length_scale;
    let moment = |r_percent: f64| {
        let r = r_percent * 1e-2 * length;
        mass * r * r
    };
    Scaled {
        mass,
        length,
        com_fraction: row.com_percent * 1e-2,
        moments_stl: [
            moment(row.r_sagittal_percent),
            moment(row.r_transverse_percent),
            moment(row.r_longitudinal_percent),
        ],
    }
}

/// Joint geometry for the table's reference subject, in metres, before scaling.
/// Every number that de Leva's Table 4 does not give is sourced here.
fn body_geometry(t: &DeLevaTable, sex: Sex) -> BodyGeometry {
    let mm = 1e-3;
    let stature = t.stature_mm * mm;
    let thigh = t.thigh.length_mm * mm;
    let shank = t.shank.length_mm * mm;
    let foot_length = t.foot.length_mm * mm;

    // Hip joint centres: Hara R, McGinley J, Briggs C, Baker R, Sangeux M (2016) Predicting the
    // location of the hip joint centres, impact of age group and sex. Sci Rep 6:37707.
    // Leg-length regression: medio-lateral offset of each HJC from the mid-ASIS point
    // = 8 mm + 0.086 LL, inferior offset = 9 mm + 0.078 LL, LL = ASIS to medial malleolus.
    // LL is estimated from de Leva's HJC-KJC + KJC-LMAL lengths plus that inferior offset
    // (solved for LL), for the reference subject.
    let leg_length_asis = (thigh + shank + 0.009) / (1.0 - 0.078);
    let hip_width = 2.0 * (0.008 + 0.086 * leg_length_asis);

    // Shoulder joint centre separation: biacromial breadth, 50th percentile British adults
    // 19-65 y, in proportion to the 50th percentile stature of the same sample: men 400 mm /
    // 1740 mm, women 355 mm / 1610 mm (Pheasant S, Haslegrave CM (2006) Bodyspace, 3rd ed.,
    // Table 10.1; the book gives biacromial breadth as the lateral separation of the centres
    // of rotation of the upper limbs).
    let shoulder_ratio = match sex {
        Sex::Male => 400.0 / 1740.0,
        Sex::Female => 355.0 / 1610.0,
    };
    let shoulder_width = shoulder_ratio * stature;
    // Shoulder joint height: de Leva's own trunk rows, CERV-MIDH minus MIDS-MIDH (MIDS = mid
    // point of the shoulder joint centres): 87.8 mm (male), 116.9 mm (female) below CERV.
    let shoulder_drop = (t.trunk.length_mm - t.trunk_mids_midh_length_mm) * mm;

    // Ankle height above the floor 0.039 H: Winter DA (2009) Biomechanics and Motor Control of
    // Human Movement, 4th ed., Fig 4.1 (segment lengths as fractions of height, after
    // Drillis & Contini 1966).
    let ankle_height = 0.039 * stature;
    // Heel to ankle joint centre, horizontal: 48.77 mm in the lower-limb model of Delp SL et al.
    // (1990) IEEE Trans Biomed Eng 37(8):757-767 as distributed with OpenSim (gait2392: the
    // calcaneus frame sits at (-0.04877, -0.04195, 0.00792) m from the talus/ankle frame; model
    // stature about 1.80 m), taken as a fraction of stature.
    let heel_to_ankle = 0.04877 / 1.80 * stature;

    // Rocker: the centre of pressure under the foot progresses like a wheel of radius 0.3 L,
    // L = leg length (Hansen AH, Childress DS, Knox EH (2004) Roll-over shapes of human
    // locomotor systems: effects of walking speed, Clin Biomech 19(4):407-414; as summarised by
    // Adamczyk PG, Collins SH, Kuo AD (2006) The advantages of a rolling foot in human walking,
    // J Exp Biol 209:3953-3963). L = hip joint centre height in the zero pose.
    let leg_length = thigh + shank + ankle_height;
    let rocker_radius = 0.3 * leg_length;
    // Rocker centre c in the foot frame. At foot angle 0 (foot flat, shank vertical, i.e.
    // mid-stance) the ankle must stand at its anatomical height, so c_z = r - ankle_height. The
    // contact point at t = 0 is (0, c_y, -ankle_height) in the foot frame: it is put under the
    // foot's CoM (de Leva: 44.15 % / 40.14 % of heel-to-toe length from the heel), i.e. at
    // mid-foot, slightly in front of the ankle, where the centre of pressure lies in
    // mid-stance. A positive angle (rotation about +X) lifts the toes and moves the contact
    // towards the heel: contact at the heel at t = asin((c_y + heel_to_ankle) / r), about
    // +0.4 rad; stance progresses towards negative angles (heel rising).
    let contact_forward = t.foot.com_percent * 1e-2 * foot_length - heel_to_ankle;
    let rocker_centre = [0.0, contact_forward, rocker_radius - ankle_height];

    BodyGeometry {
        pelvis_height: t.lower_trunk.length_mm * mm,
        hip_width,
        torso_length: (t.upper_trunk.length_mm + t.middle_trunk.length_mm) * mm,
        shoulder_drop,
        shoulder_width,
        head_length: t.head.length_mm * mm,
        upper_arm_length: t.upper_arm.length_mm * mm,
        forearm_length: t.forearm.length_mm * mm,
        hand_length: t.hand.length_mm * mm,
        thigh_length: thigh,
        shank_length: shank,
        foot_length,
        ankle_height,
        heel_to_ankle,
        leg_length,
        rocker_radius,
        rocker_centre,
    }
}

impl BodyGeometry {
    fn scaled(&self, s: f64) -> BodyGeometry {
        BodyGeometry {
            pelvis_height: self.pelvis_height * s,
            hip_width: self.hip_width * s,
            torso_length: self.torso_length * s,
            shoulder_drop: self.shoulder_drop * s,
            shoulder_width: self.shoulder_width * s,
            head_length: self.head_length * s,
            upper_arm_length: self.upper_arm_length * s,
            forearm_length: self.forearm_length * s,
            hand_length: self.hand_length * s,
            thigh_length: self.thigh_length * s,
            shank_length: self.shank_length * s,
            foot_length: self.foot_length * s,
            ankle_height: self.ankle_height * s,
            heel_to_ankle: self.heel_to_ankle * s,
            leg_length: self.leg_length * s,
            rocker_radius: self.rocker_radius * s,
            rocker_centre: [
                self.rocker_centre[0] * s,
                self.rocker_centre[1] * s,
                self.rocker_centre[2] * s,
            ],
        }
    }

    fn values(&self) -> Vec<f64> {
        let mut v = vec![
            self.pelvis_height,
            self.hip_width,
            self.torso_length,
            self.shoulder_drop,
            self.shoulder_width,
            self.head_length,
            self.upper_arm_length,
            self.forearm_length,
            self.hand_length,
            self.thigh_length,
            self.shank_length,
            self.foot_length,
            self.ankle_height,
            self.heel_to_ankle,
            self.leg_length,
            self.rocker_radius,
        ];
        v.extend_from_slice(&self.rocker_centre);
        v
    }
}

/// Segment parameters of the 13-segment gait model from de Leva (1996) Table 4, scaled to a
/// subject of `body_mass` (kg) and `height` (m).
pub fn de_leva_1996(
    sex: Sex,
    body_mass: f64,
    height: f64,
) -> Result<Anthropometry, AnthropometryError> {
    if !(body_mass.is_finite() && body_mass > 0.0) {
        return Err(AnthropometryError::InvalidBodyMass(body_mass));
    }
    if !(height.is_finite() && height > 0.0) {
        return Err(AnthropometryError::InvalidHeight(height));
    }
    let t = de_leva_table(sex);
    let ls = height / (t.stature_mm * 1e-3);
    let sum = t.model_mass_percent_sum();
    let sc = |r: &DeLevaSegment| scale_row(r, body_mass, ls, sum);
    let mut geometry = body_geometry(t, sex).scaled(ls);

    // Moments in segment axes for a segment whose long axis is Z: trans -> X, sag -> Y, long -> Z.
    let vertical = |s: &Scaled| [s.moments_stl[1], s.moments_stl[0], s.moments_stl[2]];

    // Pelvis: lower trunk hanging below the lumbosacral joint (OMPH), CoM from OMPH.
    let lpt = sc(&t.lower_trunk);
    let pelvis = Part::principal(
        lpt.mass,
        [0.0, 0.0, -lpt.com_fraction * lpt.length],
        vertical(&lpt),
    );

    // Torso: upper trunk (CERV-XYPH, CoM measured from CERV) on top of the middle trunk
    // (XYPH-OMPH, CoM measured from XYPH); origin at OMPH, +Z up.
    let upt = sc(&t.upper_trunk);
    let mpt = sc(&t.middle_trunk);
    let upper = Part::principal(
        upt.mass,
        [0.0, 0.0, mpt.length + upt.length * (1.0 - upt.com_fraction)],
        vertical(&upt),
    );
    let middle = Part::principal(
        mpt.mass,
        [0.0, 0.0, mpt.length * (1.0 - mpt.com_fraction)],
        vertical(&mpt),
    );
    let torso = combine(&[upper, middle]);

    // Head + neck: VERT-CERV, CoM measured from VERT; origin at CERV, +Z up.
    let hd = sc(&t.head);
    let head = Part::principal(
        hd.mass,
        [0.0, 0.0, hd.length * (1.0 - hd.com_fraction)],
        vertical(&hd),
    );

    let ua = sc(&t.upper_arm);
    let upper_arm = Part::principal(
        ua.mass,
        [0.0, 0.0, -ua.com_fraction * ua.length],
        vertical(&ua),
    );

    // Forearm + hand: the hand hangs below the wrist (WJC at -forearm length).
    let fa = sc(&t.forearm);
    let hn = sc(&t.hand);
    let forearm_part = Part::principal(
        fa.mass,
        [0.0, 0.0, -fa.com_fraction * fa.length],
        vertical(&fa),
    );
    let hand_part = Part::principal(
        hn.mass,
        [0.0, 0.0, -(fa.length + hn.com_fraction * hn.length)],
        vertical(&hn),
    );
    let forearm = combine(&[forearm_part, hand_part]);

    let th = sc(&t.thigh);
    let thigh = Part::principal(
        th.mass,
        [0.0, 0.0, -th.com_fraction * th.length],
        vertical(&th),
    );
    let sh = sc(&t.shank);
    let shank = Part::principal(
        sh.mass,
        [0.0, 0.0, -sh.com_fraction * sh.length],
        vertical(&sh),
    );

    // Foot: long axis = Y. CoM along heel-toe at de Leva's fraction from the heel, expressed
    // from the ankle; vertically half-way between the ankle and the sole (Winter 2009 Table 4.1:
    // foot CoM at 0.5 of the lateral malleolus - 2nd metatarsal head line, the metatarsal head
    // being at floor level). Moments: sag -> X, long -> Y, trans -> Z.
    let ft = sc(&t.foot);
    let foot = Part::principal(
        ft.mass,
        [
            0.0,
            ft.com_fraction * ft.length - geometry.heel_to_ankle,
            -0.5 * geometry.ankle_height,
        ],
        // trans -> X, long -> Y, sag -> Z.
        [ft.moments_stl[1], ft.moments_stl[2], ft.moments_stl[0]],
    );
    // The rocker contact at t = 0 is under the foot CoM by construction (see body_geometry);
    // make the two bit-identical rather than equal up to the rounding of the scaling order.
    geometry.rocker_centre[1] = foot.com[1];

    let seg = |name: &'static str, p: &Part, length: f64| SegmentParameters {
        name,
        mass: p.mass,
        com: p.com,
        inertia: p.diagonal(),
        length,
    };
    let mut segments = vec![
        seg("pelvis", &pelvis, lpt.length),
        seg("torso", &torso, geometry.torso_length),
        seg("head", &head, hd.length),
    ];
    for side in [Side::Right, Side::Left] {
        let (ua_name, fa_name) = match side {
            Side::Right => ("right_upper_arm", "right_forearm"),
            Side::Left => ("left_upper_arm", "left_forearm"),
        };
        segments.push(seg(ua_name, &upper_arm, ua.length));
        segments.push(seg(fa_name, &forearm, fa.length));
    }
    for side in [Side::Right, Side::Left] {
        let (th_name, sh_name, ft_name) = match side {
            Side::Right => ("right_thigh", "right_shank", "right_foot"),
            Side::Left => ("left_thigh", "left_shank", "left_foot"),
        };
        segments.push(seg(th_name, &thigh, th.length));
        segments.push(seg(sh_name, &shank, sh.length));
        segments.push(seg(ft_name, &foot, ft.length));
    }

    let all_finite = segments.iter().all(|s| {
        s.mass.is_finite()
            && s.length.is_finite()
            && s.com.iter().all(|v| v.is_finite())
            && s.inertia.iter().all(|v| v.is_finite())
    }) && geometry.values().iter().all(|v| v.is_finite());
    let all_positive = segments
        .iter()
        .all(|s| s.mass > 0.0 && s.length > 0.0 && s.inertia.iter().all(|v| *v > 0.0));
    if !all_finite || !all_positive {
        return Err(AnthropometryError::NonFiniteResult);
    }

    Ok(Anthropometry {
        sex,
        segments,
        geometry,
        body_mass,
        height,
    })
}

/// Shortest round-trip formatting of a float (always with a decimal point or exponent, valid
/// TOML); zero is printed as `0.0` (never `-0.0`).
fn num(x: f64) -> String {
    if x == 0.0 {
        "0.0".to_string()
    } else {
        format!("{x:?}")
    }
}

fn vec3(v: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

/// The joint connecting a segment to its parent, as written in the skeleton file.
struct JointSpec<'a> {
    parent: &'a str,
    name: &'a str,
    axes: &'a str,
    origin: [f64; 3],
    dofs: &'a [&'a str],
}

fn write_segment(out: &mut String, s: &SegmentParameters, joint: Option<JointSpec<'_>>) {
    out.push_str("\n[[segment]]\n");
    let _ = writeln!(out, "name = \"{}\"", s.name);
    if let Some(JointSpec {
        parent,
        name: joint,
        axes,
        origin,
        dofs,
    }) = joint
    {
        let _ = writeln!(out, "parent = \"{parent}\"");
        let _ = writeln!(out, "mass = {}", num(s.mass));
        let _ = writeln!(out, "com = {}", vec3(s.com));
        let _ = writeln!(out, "inertia = {}", vec3(s.inertia));
        let dofs: Vec<String> = dofs.iter().map(|d| format!("\"{d}\"")).collect();
        let _ = writeln!(
            out,
            "joint = {{ name = \"{joint}\", axes = \"{axes}\", origin = {}, dofs = [{}] }}",
            vec3(origin),
            dofs.join(", ")
        );
    } else {
        let _ = writeln!(out, "mass = {}", num(s.mass));
        let _ = writeln!(out, "com = {}", vec3(s.com));
        let _ = writeln!(out, "inertia = {}", vec3(s.inertia));
    }
}

/// The end of the default skeleton: a floating pelvis and a floating phase beside the stance
/// phases. Last in the file, so that the base's DOFs come after the others (DOF order is the
/// order of the file). Its floating phase generates its phase function only (the measured-gait
/// inverse dynamics with its loads): with its VJP the rebuild of `generated-model` took 4-5 s
/// more than without the phase, without it 0-2 s (docs/build-times.md).
const FLOATING_PART: &str = "
# The floating pelvis: the anatomical root's free joint to the ground (stance phases leave its
# DOFs idle), and a floating phase whose measured loads act on the feet (`gaitgen id`,
# `gaitgen track`). None of its optional functions is generated, which keeps the rebuild of
# generated-model short; list those you need in `generate` (`vjp`, `frames`, `frames_vjp`,
# `forward_dynamics`, `distributed`, `distributed_vjp`).
[floating_base]
name = \"ground_pelvis\"
translations = [\"pelvis_tx\", \"pelvis_ty\", \"pelvis_tz\"]
axes = \"XYZ\"
rotations = [\"pelvis_tilt\", \"pelvis_list\", \"pelvis_rotation\"]

[[phase]]
name = \"floating\"
kind = \"floating\"
loads = [\"right_foot\", \"left_foot\"]
generate = []
";

/// The default skeleton (13 segments, 24 joint DOFs + the rollover DOF, four gait phases; a
/// floating pelvis, six DOFs more, and a floating phase) as TOML text in the gaitgen spec format, with the segment parameters of [`de_leva_1996`].
/// Floats are printed with Rust's shortest round-trip formatting, so parsing the text gives
/// back exactly the values of [`de_leva_1996`].
pub fn default_skeleton_toml(
    sex: Sex,
    body_mass: f64,
    height: f64,
) -> Result<String, AnthropometryError> {
    let a = de_leva_1996(sex, body_mass, height)?;
    let g = &a.geometry;
    let mut out = String::new();
    out.push_str(
        "# Default gaitgen skeleton: the 14-segment (ground included), 25-DOF walking model of\n\
         # Salehi, Ren & Howard, \"A fast inverse dynamics model of walking for use in\n\
         # optimisation studies\" (13 body segments, 24 joint DOFs + 1 rollover DOF), with a\n\
         # floating pelvis (6 DOFs, idle in the stance phases) for a floating phase.\n",
    );
    let _ = writeln!(
        out,
        "# Body: {}, {} kg, {} m. Produced by gaitgen::anthropometry::default_skeleton_toml;\n\
         # regenerate rather than edit.",
        sex.label(),
        num(body_mass),
        num(height)
    );
    out.push_str(
        "# Units: m, kg, kg m^2. Frames: X right, Y forward, Z up; each segment's origin at its\n\
         # proximal joint centre; all frames parallel to the ground frame in the zero pose.\n\
         # Sources:\n\
         #  masses, CoMs, radii of gyration, segment lengths: de Leva P (1996) Adjustments to\n\
         #   Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech 29(9):1223-1230,\n\
         #   Table 4; torso = upper + middle trunk, forearm = forearm + hand (parallel axes).\n\
         #  hip joint centres: Hara R et al. (2016) Sci Rep 6:37707 (leg-length regression).\n\
         #  shoulder joint centres: width = biacromial breadth / stature, Pheasant & Haslegrave\n\
         #   (2006) Bodyspace 3rd ed.; height = de Leva mid-shoulder point (MIDS).\n\
         #  ankle height 0.039 H: Winter DA (2009) Biomechanics and Motor Control of Human\n\
         #   Movement 4th ed., Fig 4.1. Heel to ankle: Delp SL et al. (1990) model (OpenSim gait2392).\n\
         #  rocker radius 0.3 x leg length: Hansen AH et al. (2004) Clin Biomech 19:407-414;\n\
         #   Adamczyk PG et al. (2006) J Exp Biol 209:3953-3963.\n",
    );
    out.push_str("name = \"salehi2017\"\ngravity = [0.0, 0.0, -9.81]\n\n");
    out.push_str("[body]\n");
    let _ = writeln!(out, "mass = {}", num(a.body_mass));
    let _ = writeln!(out, "height = {}", num(a.height));
    out.push_str(
        "\n# mass kg; com m in the segment frame; inertia kg m^2, principal moments about the CoM\n\
         # along the segment X, Y, Z axes; joint origin = this segment's origin in the parent frame, m.\n",
    );

    let s = |name: &str| a.segment(name).expect("segment exists");
    write_segment(&mut out, s("pelvis"), None);
    write_segment(
        &mut out,
        s("torso"),
        Some(JointSpec {
            parent: "pelvis",
            name: "lumbosacral",
            axes: "XYZ",
            origin: [0.0, 0.0, 0.0],
            dofs: &["lumbosacral_x", "lumbosacral_y", "lumbosacral_z"],
        }),
    );
    write_segment(
        &mut out,
        s("head"),
        Some(JointSpec {
            parent: "torso",
            name: "neck",
            axes: "XYZ",
            origin: g.neck_origin(),
            dofs: &["neck_x", "neck_y", "neck_z"],
        }),
    );
    for side in [Side::Right, Side::Left] {
        let p = side.prefix();
        let ua = format!("{p}_upper_arm");
        let fa = format!("{p}_forearm");
        let sj = format!("{p}_shoulder");
        let ej = format!("{p}_elbow");
        let sdofs = [format!("{sj}_x"), format!("{sj}_y")];
        let edofs = [format!("{ej}_x")];
        write_segment(
            &mut out,
            s(&ua),
            Some(JointSpec {
                parent: "torso",
                name: &sj,
                axes: "XY",
                origin: g.shoulder_origin(side),
                dofs: &[sdofs[0].as_str(), sdofs[1].as_str()],
            }),
        );
        write_segment(
            &mut out,
            s(&fa),
            Some(JointSpec {
                parent: &ua,
                name: &ej,
                axes: "X",
                origin: g.elbow_origin(),
                dofs: &[edofs[0].as_str()],
            }),
        );
    }
    for side in [Side::Right, Side::Left] {
        let p = side.prefix();
        let th = format!("{p}_thigh");
        let sh = format!("{p}_shank");
        let ft = format!("{p}_foot");
        let hj = format!("{p}_hip");
        let kj = format!("{p}_knee");
        let aj = format!("{p}_ankle");
        let hdofs = [format!("{hj}_x"), format!("{hj}_y"), format!("{hj}_z")];
        let kdofs = [format!("{kj}_x")];
        let adofs = [format!("{aj}_x"), format!("{aj}_z")];
        write_segment(
            &mut out,
            s(&th),
            Some(JointSpec {
                parent: "pelvis",
                name: &hj,
                axes: "XYZ",
                origin: g.hip_origin(side),
                dofs: &[hdofs[0].as_str(), hdofs[1].as_str(), hdofs[2].as_str()],
            }),
        );
        write_segment(
            &mut out,
            s(&sh),
            Some(JointSpec {
                parent: &th,
                name: &kj,
                axes: "X",
                origin: g.knee_origin(),
                dofs: &[kdofs[0].as_str()],
            }),
        );
        write_segment(
            &mut out,
            s(&ft),
            Some(JointSpec {
                parent: &sh,
                name: &aj,
                axes: "XZ",
                origin: g.ankle_origin(),
                dofs: &[adofs[0].as_str(), adofs[1].as_str()],
            }),
        );
    }

    out.push_str(
        "\n# Rollover: the stance foot's circular rocker (radius m, centre m in the foot frame)\n\
         # rolls without slipping on z = 0; at foot angle 0 the ankle is at the anatomical ankle\n\
         # height and the contact point is under the foot's CoM (mid-foot).\n",
    );
    out.push_str("[rollover]\ndof = \"rollover\"\n");
    for foot in ["right_foot", "left_foot"] {
        out.push_str("\n[[rollover.foot]]\n");
        let _ = writeln!(out, "segment = \"{foot}\"");
        let _ = writeln!(
            out,
            "rocker = {{ radius = {}, centre = {} }}",
            num(g.rocker_radius),
            vec3(g.rocker_centre)
        );
    }

    // (name, kind, stance, support, heel_strike)
    type PhaseRow<'a> = (&'a str, &'a str, &'a str, &'a [&'a str], Option<&'a str>);
    let phases: [PhaseRow<'_>; 4] = [
        (
            "right_double_stance",
            "double_stance",
            "right_foot",
            &["right_foot", "left_foot"],
            Some("right_foot"),
        ),
        (
            "right_single_stance",
            "single_stance",
            "right_foot",
            &["right_foot"],
            None,
        ),
        (
            "left_double_stance",
            "double_stance",
            "left_foot",
            &["left_foot", "right_foot"],
            Some("left_foot"),
        ),
        (
            "left_single_stance",
            "single_stance",
            "left_foot",
            &["left_foot"],
            None,
        ),
    ];
    for (name, kind, stance, support, heel_strike) in phases {
        out.push_str("\n[[phase]]\n");
        let _ = writeln!(out, "name = \"{name}\"");
        let _ = writeln!(out, "kind = \"{kind}\"");
        let _ = writeln!(out, "stance = \"{stance}\"");
        let support: Vec<String> = support.iter().map(|f| format!("\"{f}\"")).collect();
        let _ = writeln!(out, "support = [{}]", support.join(", "));
        if let Some(h) = heel_strike {
            let _ = writeln!(out, "heel_strike = \"{h}\"");
        }
    }
    out.push_str(FLOATING_PART);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: [&str; 13] = [
        "pelvis",
        "torso",
        "head",
        "right_upper_arm",
        "right_forearm",
        "left_upper_arm",
        "left_forearm",
        "right_thigh",
        "right_shank",
        "right_foot",
        "left_thigh",
        "left_shank",
        "left_foot",
    ];

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }

    fn model(sex: Sex) -> Anthropometry {
        de_leva_1996(sex, 75.0, 1.75).unwrap()
    }

    #[test]
    fn table_mass_percentages_sum_to_100() {
        // Male column sums to 100.00 %, female column to 99.99 % (rounding in the paper).
        assert!((DE_LEVA_MALE.model_mass_percent_sum() - 100.0).abs() < 1e-9);
        assert!((DE_LEVA_FEMALE.model_mass_percent_sum() - 100.0).abs() < 0.0101);
    }

    #[test]
    fn segment_masses_sum_to_body_mass() {
        for sex in [Sex::Male, Sex::Female] {
            for mass in [40.0, 61.9, 75.0, 123.4] {
                let a = de_leva_1996(sex, mass, 1.7).unwrap();
                assert_eq!(a.segments.len(), 13);
                assert!(rel(a.total_mass(), mass) < 1e-12, "{sex:?} {mass}");
            }
        }
    }

    #[test]
    fn segment_names_and_order() {
        let a = model(Sex::Male);
        let names: Vec<&str> = a.segments.iter().map(|s| s.name).collect();
        assert_eq!(names, NAMES);
    }

    #[test]
    fn trunk_rows_are_consistent() {
        for t in [&DE_LEVA_MALE, &DE_LEVA_FEMALE] {
            let parts = [&t.upper_trunk, &t.middle_trunk, &t.lower_trunk];
            let len: f64 = parts.iter().map(|p| p.length_mm).sum();
            let mass: f64 = parts.iter().map(|p| p.mass_percent).sum();
            assert!((len - t.trunk.length_mm).abs() < 0.05);
            assert!((mass - t.trunk.mass_percent).abs() < 1e-9);
            // CoM of the three parts, from CERV, against the whole-trunk row.
            let mut start = 0.0;
            let mut moment = 0.0;
            for p in parts {
                moment += p.mass_percent * (start + p.com_percent * 1e-2 * p.length_mm);
                start += p.length_mm;
            }
            let com = moment / mass;
            let expected = t.trunk.com_percent * 1e-2 * t.trunk.length_mm;
            assert!(
                (com - expected).abs() < 0.01 * t.trunk.length_mm,
                "{com} vs {expected}"
            );
            // The mid-shoulder point lies between CERV and XYPH.
            let drop = t.trunk.length_mm - t.trunk_mids_midh_length_mm;
            assert!(drop > 0.0 && drop < t.upper_trunk.length_mm);
        }
    }

    #[test]
    fn mass_scaling() {
        for sex in [Sex::Male, Sex::Female] {
            let a = de_leva_1996(sex, 70.0, 1.8).unwrap();
            let b = de_leva_1996(sex, 140.0, 1.8).unwrap();
            for (s, t) in a.segments.iter().zip(&b.segments) {
                assert!(rel(t.mass, 2.0 * s.mass) < 1e-12);
                for k in 0..3 {
                    assert!(rel(t.inertia[k], 2.0 * s.inertia[k]) < 1e-12);
                    assert!((t.com[k] - s.com[k]).abs() < 1e-15);
                }
                assert_eq!(t.length, s.length);
            }
            assert_eq!(a.geometry, b.geometry);
        }
    }

    #[test]
    fn height_scaling() {
        for sex in [Sex::Male, Sex::Female] {
            let a = de_leva_1996(sex, 70.0, 1.6).unwrap();
            let b = de_leva_1996(sex, 70.0, 1.6 * 1.1).unwrap();
            for (s, t) in a.segments.iter().zip(&b.segments) {
                assert!(rel(t.mass, s.mass) < 1e-12);
                assert!(rel(t.length, 1.1 * s.length) < 1e-12);
                for k in 0..3 {
                    assert!(rel(t.inertia[k], 1.21 * s.inertia[k]) < 1e-12);
                    if s.com[k] != 0.0 {
                        assert!(rel(t.com[k], 1.1 * s.com[k]) < 1e-12);
                    } else {
                        assert_eq!(t.com[k], 0.0);
                    }
                }
            }
            for (x, y) in a.geometry.values().iter().zip(b.geometry.values()) {
                if *x != 0.0 {
                    assert!(rel(y, 1.1 * x) < 1e-12);
                }
            }
        }
    }

    #[test]
    fn reference_subject_reproduces_table() {
        // At the reference stature the lengths are the table's, and e.g. the thigh's moment
        // about X is m (r L)^2.
        let t = &DE_LEVA_MALE;
        let a = de_leva_1996(Sex::Male, 73.0, 1.741).unwrap();
        let th = a.segment("right_thigh").unwrap();
        assert!(rel(th.length, 0.4222) < 1e-12);
        assert!(rel(th.mass, 73.0 * 0.1416) < 1e-12);
        assert!(rel(th.com[2], -0.4095 * 0.4222) < 1e-12);
        let r = 0.329 * 0.4222;
        assert!(rel(th.inertia[0], th.mass * r * r) < 1e-12);
        assert!(rel(a.geometry.pelvis_height, t.lower_trunk.length_mm * 1e-3) < 1e-12);
        assert!(rel(a.geometry.torso_length, 0.2421 + 0.2155) < 1e-12);
        assert!(rel(a.geometry.shoulder_drop, 0.0878) < 1e-9);
    }

    #[test]
    fn forearm_hand_combination() {
        for sex in [Sex::Male, Sex::Female] {
            let t = de_leva_table(sex);
            let a = de_leva_1996(sex, 80.0, 1.8).unwrap();
            let ls = 1.8 / (t.stature_mm * 1e-3);
            let sum = t.model_mass_percent_sum();
            let fa = scale_row(&t.forearm, 80.0, ls, sum);
            let hn = scale_row(&t.hand, 80.0, ls, sum);
            let z_fa = -fa.com_fraction * fa.length;
            let z_hn = -(fa.length + hn.com_fraction * hn.length);
            let c = a.segment("right_forearm").unwrap();
            assert!(rel(c.mass, fa.mass + hn.mass) < 1e-12);
            assert!(
                c.com[2] < z_fa && c.com[2] > z_hn,
                "{} {} {}",
                c.com[2],
                z_fa,
                z_hn
            );
            // About the two transverse axes the combined moment exceeds the sum of the parts'
            // own moments by the parallel-axis terms; about the long axis it equals the sum.
            for k in 0..2 {
                // Segment X is de Leva's transverse axis, Y the sagittal one.
                let stl = [1, 0][k];
                let own = fa.moments_stl[stl] + hn.moments_stl[stl];
                assert!(c.inertia[k] > own * 1.5, "{k}: {} vs {own}", c.inertia[k]);
                let shift =
                    fa.mass * (z_fa - c.com[2]).powi(2) + hn.mass * (z_hn - c.com[2]).powi(2);
                assert!(rel(c.inertia[k], own + shift) < 1e-12);
            }
            assert!(rel(c.inertia[2], fa.moments_stl[2] + hn.moments_stl[2]) < 1e-12);
        }
    }

    #[test]
    fn combine_is_the_parallel_axis_theorem() {
        // Two point masses 1 kg at +-1 m along X: I about Y and Z = 2, about X = 0.
        let p = |x: f64| Part::principal(1.0, [x, 0.0, 0.0], [0.0; 3]);
        let c = combine(&[p(1.0), p(-1.0)]);
        assert_eq!(c.com, [0.0; 3]);
        assert_eq!(c.diagonal(), [0.0, 2.0, 2.0]);
        // Off-axis offsets produce products of inertia.
        let q = combine(&[
            Part::principal(1.0, [1.0, 1.0, 0.0], [0.0; 3]),
            Part::principal(1.0, [-1.0, -1.0, 0.0], [0.0; 3]),
        ]);
        assert_eq!(q.inertia[0][1], -2.0);
    }

    #[test]
    fn inertias_positive_and_satisfy_triangle_inequality() {
        for sex in [Sex::Male, Sex::Female] {
            for (m, h) in [(75.0, 1.75), (50.0, 1.5), (110.0, 1.95)] {
                let a = de_leva_1996(sex, m, h).unwrap();
                for s in &a.segments {
                    let [x, y, z] = s.inertia;
                    assert!(x > 0.0 && y > 0.0 && z > 0.0, "{}", s.name);
                    assert!(
                        x + y >= z && y + z >= x && z + x >= y,
                        "{}: {:?}",
                        s.name,
                        s.inertia
                    );
                }
            }
        }
    }

    #[test]
    fn frame_conventions() {
        for sex in [Sex::Male, Sex::Female] {
            let a = model(sex);
            let s = |n: &str| a.segment(n).unwrap().clone();
            let pelvis = s("pelvis");
            assert!(pelvis.com[2] < 0.0 && pelvis.com[2] > -a.geometry.pelvis_height);
            for n in ["torso", "head"] {
                assert!(s(n).com[2] > 0.0 && s(n).com[2] < s(n).length, "{n}");
            }
            for n in [
                "right_upper_arm",
                "right_forearm",
                "right_thigh",
                "right_shank",
            ] {
                assert!(s(n).com[2] < 0.0, "{n}");
            }
            // The forearm+hand CoM lies above the wrist.
            assert!(s("right_forearm").com[2] > -s("right_forearm").length);
            let foot = s("right_foot");
            assert!(foot.com[1] > 0.0 && foot.com[2] < 0.0);
            assert!(foot.com[1] < foot.length - a.geometry.heel_to_ankle);
            // Foot: smallest moment about the long (Y) axis.
            assert!(foot.inertia[1] < foot.inertia[0] && foot.inertia[1] < foot.inertia[2]);
            // Thigh, shank: smallest moment about Z.
            let th = s("right_thigh");
            assert!(th.inertia[2] < th.inertia[0] && th.inertia[2] < th.inertia[1]);
            for seg in &a.segments {
                assert_eq!(seg.com[0], 0.0, "{}", seg.name);
            }
            // Left and right are identical.
            for (r, l) in [
                ("right_thigh", "left_thigh"),
                ("right_foot", "left_foot"),
                ("right_forearm", "left_forearm"),
            ] {
                assert_eq!(s(r).mass, s(l).mass);
                assert_eq!(s(r).com, s(l).com);
                assert_eq!(s(r).inertia, s(l).inertia);
            }
        }
    }

    #[test]
    fn geometry_is_plausible() {
        for sex in [Sex::Male, Sex::Female] {
            let a = model(sex);
            let g = &a.geometry;
            let h = a.height;
            // Hip joint centres 15-20 cm apart in adults; shoulders 35-42 cm.
            assert!(
                g.hip_width > 0.085 * h && g.hip_width < 0.115 * h,
                "{}",
                g.hip_width
            );
            assert!(g.shoulder_width > 0.2 * h && g.shoulder_width < 0.24 * h);
            assert!(g.shoulder_width > g.hip_width);
            assert!(g.shoulder_drop > 0.0 && g.shoulder_drop < 0.1 * h);
            assert!(g.hip_origin(Side::Right)[0] > 0.0 && g.hip_origin(Side::Left)[0] < 0.0);
            assert!(g.shoulder_origin(Side::Left)[0] < 0.0);
            // Zero-pose stature from the stacked segments within 4 % of the height.
            let stack = g.ankle_height
                + g.shank_length
                + g.thigh_length
                + g.pelvis_height
                + g.torso_length
                + g.head_length;
            assert!(rel(stack, h) < 0.04, "{stack} vs {h}");
            assert!(g.rocker_radius > 0.25 && g.rocker_radius < 0.32);
        }
    }

    #[test]
    fn rocker_places_the_ankle() {
        for sex in [Sex::Male, Sex::Female] {
            let g = model(sex).geometry;
            let p = g.ankle_in_ground(0.0);
            assert!(p[0].abs() < 1e-15);
            assert!((p[2] - g.ankle_height).abs() < 1e-12);
            // Contact point slightly in front of the ankle: ankle behind the ground origin.
            assert!(p[1] < 0.0 && -p[1] < 0.5 * g.foot_length);
            // The contact point at t = 0 lies under the foot's CoM.
            let foot = model(sex).segment("right_foot").unwrap().clone();
            assert_eq!(g.rocker_centre[1], foot.com[1]);
            // Rolling about the contact point: a positive angle (toes up) rolls the foot back
            // towards the heel; the ankle, h_a above the contact point, moves at -h_a per rad.
            let dt = 1e-6;
            let q = g.ankle_in_ground(dt);
            assert!(((q[1] - p[1]) / dt + g.ankle_height).abs() < 1e-6);
            // ... and, the contact point being c_y ahead of it, at -c_y per rad vertically.
            assert!(((q[2] - p[2]) / dt + g.rocker_centre[1]).abs() < 1e-6);
        }
    }

    #[test]
    fn whole_body_com_height_is_plausible() {
        for sex in [Sex::Male, Sex::Female] {
            let a = model(sex);
            let g = &a.geometry;
            let hip = g.ankle_height + g.shank_length + g.thigh_length;
            let ls = hip + g.pelvis_height;
            let sh = ls + g.torso_length - g.shoulder_drop;
            let s = |n: &str| a.segment(n).unwrap().clone();
            let z0 = [
                ("pelvis", ls),
                ("torso", ls),
                ("head", ls + g.torso_length),
                ("right_upper_arm", sh),
                ("left_upper_arm", sh),
                ("right_forearm", sh - g.upper_arm_length),
                ("left_forearm", sh - g.upper_arm_length),
                ("right_thigh", hip),
                ("left_thigh", hip),
                ("right_shank", hip - g.thigh_length),
                ("left_shank", hip - g.thigh_length),
                ("right_foot", g.ankle_height),
                ("left_foot", g.ankle_height),
            ];
            let m: f64 = a.total_mass();
            let zc: f64 = z0
                .iter()
                .map(|(n, z)| s(n).mass * (z + s(n).com[2]))
                .sum::<f64>()
                / m;
            // Standing whole-body CoM is commonly about 0.55-0.57 of stature.
            assert!(
                zc > 0.53 * a.height && zc < 0.60 * a.height,
                "{sex:?}: {}",
                zc / a.height
            );
        }
    }

    #[test]
    fn bad_inputs_are_errors() {
        for m in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0] {
            assert!(matches!(
                de_leva_1996(Sex::Female, m, 1.75),
                Err(AnthropometryError::InvalidBodyMass(_))
            ));
            assert!(matches!(
                de_leva_1996(Sex::Male, 75.0, m),
                Err(AnthropometryError::InvalidHeight(_))
            ));
            assert!(default_skeleton_toml(Sex::Male, m, 1.75).is_err());
            assert!(default_skeleton_toml(Sex::Male, 75.0, m).is_err());
        }
        assert_eq!(
            de_leva_1996(Sex::Male, 1e300, 1e300).unwrap_err(),
            AnthropometryError::NonFiniteResult
        );
        let e = de_leva_1996(Sex::Male, -3.0, 1.75).unwrap_err();
        assert!(e.to_string().contains("body mass"));
        let _: &dyn Error = &e;
    }

    #[test]
    fn toml_is_deterministic_and_complete() {
        let a = default_skeleton_toml(Sex::Male, 75.0, 1.75).unwrap();
        let b = default_skeleton_toml(Sex::Male, 75.0, 1.75).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, default_skeleton_toml(Sex::Female, 75.0, 1.75).unwrap());
        assert_ne!(a, default_skeleton_toml(Sex::Male, 75.0, 1.8).unwrap());
        assert_eq!(a.matches("[[segment]]").count(), 13);
        assert_eq!(a.matches("[[phase]]").count(), 5);
        assert_eq!(a.matches("kind = \"floating\"").count(), 1);
        assert_eq!(a.matches("[floating_base]").count(), 1);
        assert_eq!(a.matches("[[rollover.foot]]").count(), 2);
        assert_eq!(a.matches("heel_strike = ").count(), 2);
        for n in NAMES {
            assert!(a.contains(&format!("name = \"{n}\"\n")), "{n}");
        }
        // 24 joint DOFs, each named exactly once in the dofs lists.
        let dofs: Vec<&str> = a
            .lines()
            .filter_map(|l| l.split("dofs = [").nth(1))
            .flat_map(|l| l.trim_end_matches(" }").trim_end_matches(']').split(", "))
            .collect();
        assert_eq!(dofs.len(), 24, "{dofs:?}");
        let mut unique = dofs.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 24);
        assert!(!a.contains("NaN") && !a.contains("inf") && !a.contains("-0.0,"));
        // Every line is blank, a comment, a table header or `key = value`.
        for line in a.lines() {
            let l = line.trim();
            assert!(
                l.is_empty() || l.starts_with('#') || l.starts_with('[') || l.contains(" = "),
                "{line}"
            );
        }
    }

    #[test]
    fn toml_numbers_round_trip() {
        let a = model(Sex::Male);
        let text = default_skeleton_toml(Sex::Male, 75.0, 1.75).unwrap();
        let thigh = a.segment("right_thigh").unwrap();
        assert!(text.contains(&format!("mass = {:?}\n", thigh.mass)));
        let idx = text.find("name = \"right_thigh\"").unwrap();
        let block = &text[idx..];
        let line = block.lines().find(|l| l.starts_with("inertia = ")).unwrap();
        let nums: Vec<f64> = line
            .trim_start_matches("inertia = [")
            .trim_end_matches(']')
            .split(", ")
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(nums, thigh.inertia.to_vec());
    }
}
