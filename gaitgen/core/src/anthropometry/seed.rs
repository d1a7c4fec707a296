//! The two models of seed 001 (its section 2) as specs: the planar 12-segment, 14-DOF model of
//! section 2.2 (Gait 2D style) and the 18-segment, 57-DOF three-dimensional model of section
//! 2.1, with the segment parameters of de Leva (1996) Table 4 (male column) scaled to the
//! seed's subjects, written by [`seed_planar_toml`] and [`seed_3d_toml`] (shipped as
//! `gaitgen/data/seed_planar.toml` and `gaitgen/data/seed_3d.toml`).
//!
//! The seed's own parameters are not published with it (the planar model's are in the
//! IFToMM benchmark "Gait 2D", the 3D model's came from measurements of the subject), so these
//! are the de Leva body of the same mass and stature. What de Leva does not split, and how it
//! is split here:
//!
//! * **Neck and head** (3D only): de Leva's head segment (VERT-CERV) is head and neck. It is
//!   cut at the level of MIDG (mid-gonion, the lower endpoint of de Leva's other head row, 203.3
//!   of the 242.9 mm of the male row from the vertex): the neck is CERV-MIDG (39.6 mm for the
//!   reference subject), the head MIDG-VERT. The neck's mass is its share of the length (16.3 %
//!   of the head+neck mass, a uniform density along the segment's axis: an assumption, no
//!   table here gives a neck), its centre of mass at its mid-length, its radii of gyration de
//!   Leva's head percentages of its own length. The head takes the rest, with the centre of
//!   mass and inertia that keep the pair's sum exactly de Leva's head+neck.
//! * **Hindfoot and forefoot** (3D only): de Leva's foot (HEEL-TTIP) is cut at the
//!   metatarsophalangeal joint, placed as in the lower-limb model of Delp SL et al. (1990) IEEE
//!   Trans Biomed Eng 37(8):757-767 as distributed with OpenSim (gait2392, also
//!   `tests/opensim/specs/gait23.toml`): the `mtp` joint at (0.1788, -0.002) m from the
//!   calcaneus frame, itself at (-0.04877, -0.04195) m from the ankle, for a model of about
//!   1.80 m, scaled by stature. The forefoot (gait2392's `toes`) takes that model's share of
//!   the foot mass, 0.2166 / (1.25 + 0.1 + 0.2166) = 13.8 % (calcaneus and talus are the
//!   hindfoot), its centre of mass where gait2392's `toes` has it ((0.0346, 0.006) m from the
//!   joint, scaled), its radii of gyration de Leva's foot percentages of its own length (joint
//!   to toe tip). The hindfoot takes the rest, keeping the pair's sum de Leva's foot.
//! * **Trunk** (planar): the whole trunk (lower + middle + upper trunk, MIDH-CERV) is one
//!   segment with its origin at the hip (MIDH), as the seed's base body: both hips at its
//!   origin, the neck (head) at CERV and both shoulders at de Leva's MIDS below it. The other
//!   geometry (ankle height, heel, rocker) is that of the default skeleton
//!   ([`super::de_leva_1996`]), projected onto the sagittal plane.
//!
//! Frames. The planar model uses the seed's axes, which are OpenSim's (`ground_frame =
//! "opensim"`): X forward, Y up, Z to the right; every joint turns about Z. The 3D model uses
//! gaitgen's frame (X right, Y forward, Z up): the seed's x (forward), y (lateral), z (up) are
//! our Y, X, Z. Every segment frame has its origin at the segment's proximal joint and is
//! parallel to the ground frame in the zero pose.

use std::fmt::Write as _;

use super::{
    AnthropometryError, Part, SegmentParameters, Sex, Side, combine, de_leva_1996, de_leva_table,
    num, vec3,
};

/// The seed's planar subject (section 2.2): 84 kg, 1.75 m, male.
pub const SEED_PLANAR_BODY: (f64, f64) = (84.0, 1.75);
/// The seed's 3D subject (section 2.1): 85 kg, 1.82 m, male.
pub const SEED_3D_BODY: (f64, f64) = (85.0, 1.82);

/// gait2392's (Delp et al. 1990, OpenSim) foot, m and kg, for its stature of about 1.80 m.
const GAIT2392_STATURE: f64 = 1.80;
/// The metatarsophalangeal joint from the heel (calcaneus origin) forward, and its height
/// below the ankle (the calcaneus origin's 0.04195 m plus the joint's 0.002 m).
const GAIT2392_MTP_FROM_HEEL: f64 = 0.1788;
const GAIT2392_MTP_BELOW_ANKLE: f64 = 0.04195 + 0.002;
/// The toes' centre of mass from the joint (forward, up).
const GAIT2392_TOES_COM: [f64; 2] = [0.0346, 0.006];
/// The toes' share of the foot mass (talus 0.1, calcaneus 1.25, toes 0.2166 kg).
const GAIT2392_TOES_FRACTION: f64 = 0.2166 / (1.25 + 0.1 + 0.2166);

fn part(s: &SegmentParameters) -> Part {
    Part::principal(s.mass, s.com, s.inertia)
}

fn shifted(p: &Part, by: [f64; 3]) -> Part {
    Part {
        com: [p.com[0] + by[0], p.com[1] + by[1], p.com[2] + by[2]],
        ..*p
    }
}

/// What is left of `whole` without `piece` (both in one frame): the mass, the centre of mass
/// and the inertia about it that make `combine(&[piece, rest]) == whole`. `None` when the rest
/// would not be a rigid body (a mass or an inertia not positive definite).
fn rest(whole: &Part, piece: &Part) -> Option<Part> {
    let mass = whole.mass - piece.mass;
    if mass.is_nan() || mass <= 0.0 {
        return None;
    }
    let com: [f64; 3] =
        std::array::from_fn(|i| (whole.mass * whole.com[i] - piece.mass * piece.com[i]) / mass);
    let shift = |m: f64, c: [f64; 3]| -> [[f64; 3]; 3] {
        let d = [
            c[0] - whole.com[0],
            c[1] - whole.com[1],
            c[2] - whole.com[2],
        ];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        std::array::from_fn(|i| {
            std::array::from_fn(|j| m * (if i == j { d2 } else { 0.0 } - d[i] * d[j]))
        })
    };
    let sp = shift(piece.mass, piece.com);
    let sr = shift(mass, com);
    let inertia: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| whole.inertia[i][j] - piece.inertia[i][j] - sp[i][j] - sr[i][j])
    });
    // Symmetric by construction; positive definite by its leading minors.
    let i = &inertia;
    let m1 = i[0][0];
    let m2 = i[0][0] * i[1][1] - i[0][1] * i[1][0];
    let m3 = i[0][0] * (i[1][1] * i[2][2] - i[1][2] * i[2][1])
        - i[0][1] * (i[1][0] * i[2][2] - i[1][2] * i[2][0])
        + i[0][2] * (i[1][0] * i[2][1] - i[1][1] * i[2][0]);
    (m1 > 0.0 && m2 > 0.0 && m3 > 0.0).then_some(Part { mass, com, inertia })
}

fn tensor(i: &[[f64; 3]; 3]) -> String {
    if (0..3).all(|r| (0..3).all(|c| r == c || i[r][c] == 0.0)) {
        vec3([i[0][0], i[1][1], i[2][2]])
    } else {
        // The tensor is symmetric; write it so to the bit.
        let s = |r: usize, c: usize| if r <= c { i[r][c] } else { i[c][r] };
        format!(
            "[{}, {}, {}]",
            vec3([s(0, 0), s(0, 1), s(0, 2)]),
            vec3([s(1, 0), s(1, 1), s(1, 2)]),
            vec3([s(2, 0), s(2, 1), s(2, 2)])
        )
    }
}

/// A segment with a letter-axis joint (or none).
fn write_body(out: &mut String, name: &str, p: &Part, joint: Option<(&str, &str, &str, [f64; 3])>) {
    out.push_str("\n[[segment]]\n");
    let _ = writeln!(out, "name = \"{name}\"");
    if let Some((parent, ..)) = joint {
        let _ = writeln!(out, "parent = \"{parent}\"");
    }
    let _ = writeln!(out, "mass = {}", num(p.mass));
    let _ = writeln!(out, "com = {}", vec3(p.com));
    let _ = writeln!(out, "inertia = {}", tensor(&p.inertia));
    if let Some((_, joint, axes, origin)) = joint {
        let dofs: Vec<String> = axes
            .chars()
            .map(|a| format!("\"{joint}_{}\"", a.to_ascii_lowercase()))
            .collect();
        let _ = writeln!(
            out,
            "joint = {{ name = \"{joint}\", axes = \"{axes}\", origin = {}, dofs = [{}] }}",
            vec3(origin),
            dofs.join(", ")
        );
    }
}

fn write_rollover(out: &mut String, feet: [&str; 2], radius: f64, centres: [[f64; 3]; 2]) {
    out.push_str("[rollover]\ndof = \"rollover\"\n");
    for (foot, centre) in feet.iter().zip(centres) {
        out.push_str("\n[[rollover.foot]]\n");
        let _ = writeln!(out, "segment = \"{foot}\"");
        let _ = writeln!(
            out,
            "rocker = {{ radius = {}, centre = {} }}",
            num(radius),
            vec3(centre)
        );
    }
}

/// The floating phase (loads on `loads`) and the four stance phases on `feet` (right, left).
fn write_phases(out: &mut String, loads: [&str; 2], feet: [&str; 2]) {
    out.push_str(
        "\n# The floating phase (forward dynamics, `gaitgen track`): the measured loads act on\n\
         # these segments, in this order.\n",
    );
    let _ = writeln!(
        out,
        "[[phase]]\nname = \"floating\"\nkind = \"floating\"\nloads = [\"{}\", \"{}\"]",
        loads[0], loads[1]
    );
    let [r, l] = feet;
    for (name, stance, other, double) in [
        ("right_double_stance", r, l, true),
        ("right_single_stance", r, l, false),
        ("left_double_stance", l, r, true),
        ("left_single_stance", l, r, false),
    ] {
        out.push_str("\n[[phase]]\n");
        let _ = writeln!(out, "name = \"{name}\"");
        if double {
            let _ = writeln!(
                out,
                "kind = \"double_stance\"\nstance = \"{stance}\"\nsupport = [\"{stance}\", \"{other}\"]\nheel_strike = \"{stance}\""
            );
        } else {
            let _ = writeln!(
                out,
                "kind = \"single_stance\"\nstance = \"{stance}\"\nsupport = [\"{stance}\"]"
            );
        }
    }
}

fn check(parts: &[&Part]) -> Result<(), AnthropometryError> {
    let ok = parts.iter().all(|p| {
        p.mass.is_finite()
            && p.mass > 0.0
            && p.com.iter().all(|x| x.is_finite())
            && p.inertia.iter().flatten().all(|x| x.is_finite())
    });
    if ok {
        Ok(())
    } else {
        Err(AnthropometryError::NonFiniteResult)
    }
}

const SOURCES: &str = "\
# Sources: masses, centres of mass, radii of gyration and segment lengths from de Leva P (1996)
#  Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters. J Biomech 29(9):1223-1230,
#  Table 4, male column, scaled to the body (masses by mass, lengths by stature / 1.741 m);
#  joint geometry de Leva lacks as in the default skeleton (gaitgen::anthropometry: ankle height
#  0.039 H, Winter 2009; heel to ankle, Delp et al. 1990; rocker radius 0.3 leg length, Hansen
#  et al. 2004).
";

/// The planar model of seed 001, section 2.2, for a male of `body_mass` (kg) and `height` (m)
/// (the seed's: [`SEED_PLANAR_BODY`]): 12 segments (trunk, head, two upper arms, two forearms
/// with the hands, two thighs, two shanks, two feet) and 14 DOFs: the hip's two Cartesian
/// coordinates and the trunk's angle to the vertical (the base, a general joint of the trunk to
/// the ground: two translations along ground X and Y, one rotation about Z) and the 11 relative
/// angles, each a one-axis joint about Z (the lateral axis). Seed axes: X forward, Y up
/// (`ground_frame = "opensim"`). With a floating phase (loads on both feet) and the four
/// stance phases on rocker feet.
pub fn seed_planar_toml(body_mass: f64, height: f64) -> Result<String, AnthropometryError> {
    let a = de_leva_1996(Sex::Male, body_mass, height)?;
    let g = &a.geometry;
    let s = |name: &str| part(a.segment(name).expect("a de Leva segment"));
    // gaitgen's frame (X right, Y forward, Z up) to the seed's (X forward, Y up, Z right),
    // dropping the lateral offsets: the sagittal projection.
    let planar = |p: &Part| -> Part {
        let i = &p.inertia;
        Part {
            mass: p.mass,
            com: [p.com[1], p.com[2], 0.0],
            inertia: [
                [i[1][1], i[1][2], 0.0],
                [i[2][1], i[2][2], 0.0],
                [0.0, 0.0, i[0][0]],
            ],
        }
    };
    // The trunk from the hip (MIDH) up: the lower trunk (pelvis) hangs below OMPH, which is
    // the pelvis's height above MIDH, and the middle and upper trunk (torso) stand on it.
    let up = [0.0, 0.0, g.pelvis_height];
    let trunk = combine(&[shifted(&s("pelvis"), up), shifted(&s("torso"), up)]);
    let neck = g.pelvis_height + g.torso_length;
    let shoulder = neck - g.shoulder_drop;
    let bodies = [
        (
            "head",
            planar(&s("head")),
            "trunk",
            "neck",
            [0.0, neck, 0.0],
        ),
        (
            "right_upper_arm",
            planar(&s("right_upper_arm")),
            "trunk",
            "right_shoulder",
            [0.0, shoulder, 0.0],
        ),
        (
            "right_forearm",
            planar(&s("right_forearm")),
            "right_upper_arm",
            "right_elbow",
            [0.0, -g.upper_arm_length, 0.0],
        ),
        (
            "left_upper_arm",
            planar(&s("left_upper_arm")),
            "trunk",
            "left_shoulder",
            [0.0, shoulder, 0.0],
        ),
        (
            "left_forearm",
            planar(&s("left_forearm")),
            "left_upper_arm",
            "left_elbow",
            [0.0, -g.upper_arm_length, 0.0],
        ),
        (
            "right_thigh",
            planar(&s("right_thigh")),
            "trunk",
            "right_hip",
            [0.0; 3],
        ),
        (
            "right_shank",
            planar(&s("right_shank")),
            "right_thigh",
            "right_knee",
            [0.0, -g.thigh_length, 0.0],
        ),
        (
            "right_foot",
            planar(&s("right_foot")),
            "right_shank",
            "right_ankle",
            [0.0, -g.shank_length, 0.0],
        ),
        (
            "left_thigh",
            planar(&s("left_thigh")),
            "trunk",
            "left_hip",
            [0.0; 3],
        ),
        (
            "left_shank",
            planar(&s("left_shank")),
            "left_thigh",
            "left_knee",
            [0.0, -g.thigh_length, 0.0],
        ),
        (
            "left_foot",
            planar(&s("left_foot")),
            "left_shank",
            "left_ankle",
            [0.0, -g.shank_length, 0.0],
        ),
    ];
    let trunk = planar(&trunk);
    let mut all: Vec<&Part> = bodies.iter().map(|b| &b.1).collect();
    all.push(&trunk);
    check(&all)?;

    let mut out = String::new();
    out.push_str(
        "# The planar model of seed 001 (section 2.2; the IFToMM benchmark \"Gait 2D\"): 12 segments,\n\
         # 14 DOFs: the hip's two Cartesian coordinates and the trunk's angle to the vertical (the\n\
         # base: the trunk's general joint to the ground), then 11 relative angles about the\n\
         # lateral axis. The seed's axes, OpenSim's: X forward, Y up, Z to the right.\n",
    );
    let _ = writeln!(
        out,
        "# Body: male, {} kg, {} m. Produced by gaitgen::anthropometry::seed_planar_toml;\n\
         # regenerate rather than edit.",
        num(body_mass),
        num(height)
    );
    out.push_str(SOURCES);
    out.push_str(
        "#  trunk = de Leva's lower + middle + upper trunk (MIDH-CERV, parallel axes), origin at\n\
         #  the hip (MIDH), both hips there, the neck at CERV, the shoulders at MIDS; forearm =\n\
         #  forearm + hand; the sagittal projection of the default skeleton's segments (the\n\
         #  moment about Z is de Leva's transverse one). Positive angles turn X towards Y: hip\n\
         #  flexion, knee extension, ankle dorsiflexion; the trunk angle leans the trunk back.\n",
    );
    out.push_str(
        "name = \"seed_planar\"\ngravity = [0.0, -9.81, 0.0]\nground_frame = \"opensim\"\n\n",
    );
    let _ = writeln!(
        out,
        "[body]\nmass = {}\nheight = {}",
        num(a.body_mass),
        num(a.height)
    );
    out.push_str("\n[[segment]]\nname = \"trunk\"\n");
    let _ = writeln!(out, "mass = {}", num(trunk.mass));
    let _ = writeln!(out, "com = {}", vec3(trunk.com));
    let _ = writeln!(out, "inertia = {}", tensor(&trunk.inertia));
    out.push_str(
        "\n# The base: the hip's position (X forward, Y up) and the trunk's angle to the vertical.\n\
         [segment.joint]\nname = \"ground_trunk\"\ndofs = [\"hip_tx\", \"hip_ty\", \"trunk_angle\"]\n\n\
         [[segment.joint.step]]\ntranslate = [1.0, 0.0, 0.0]\ndof = \"hip_tx\"\n\n\
         [[segment.joint.step]]\ntranslate = [0.0, 1.0, 0.0]\ndof = \"hip_ty\"\n\n\
         [[segment.joint.step]]\nrotate = [0.0, 0.0, 1.0]\ndof = \"trunk_angle\"\n",
    );
    for (name, p, parent, joint, origin) in &bodies {
        write_body(&mut out, name, p, Some((parent, joint, "Z", *origin)));
    }
    // The default skeleton's rocker, in the seed's axes.
    let c = g.rocker_centre;
    out.push_str(
        "\n# Rollover: each foot's circular rocker (radius 0.3 leg length) rolls on Y = 0; at foot\n\
         # angle 0 the ankle is at its height and the contact under the foot's centre of mass.\n",
    );
    write_rollover(
        &mut out,
        ["right_foot", "left_foot"],
        g.rocker_radius,
        [[c[1], c[2], 0.0], [c[1], c[2], 0.0]],
    );
    write_phases(
        &mut out,
        ["right_foot", "left_foot"],
        ["right_foot", "left_foot"],
    );
    Ok(out)
}

/// The three-dimensional model of seed 001, section 2.1, for a male of `body_mass` (kg) and
/// `height` (m) (the seed's: [`SEED_3D_BODY`]): 18 segments (pelvis, torso, neck, head, two
/// upper arms, forearms and hands, two thighs, shanks, hindfeet and forefeet) joined by 17
/// spherical joints (three intrinsic X-Y-Z angles each) and a floating base at the lumbar
/// joint (the pelvis's and the torso's origin; three translations along ground X, Y, Z and the
/// pelvis's X-Y-Z angles): 57 DOFs. gaitgen's frame (X right, Y forward, Z up). With a
/// floating phase (loads on both hindfeet) and the four stance phases on the forefeet, whose
/// rockers are the default skeleton's.
pub fn seed_3d_toml(body_mass: f64, height: f64) -> Result<String, AnthropometryError> {
    let a = de_leva_1996(Sex::Male, body_mass, height)?;
    let g = &a.geometry;
    let t = de_leva_table(Sex::Male);
    let ls = height / (t.stature_mm * 1e-3);
    let s = |name: &str| part(a.segment(name).expect("a de Leva segment"));

    // Neck and head: de Leva's head + neck (origin CERV, +Z up) cut at MIDG.
    let head_neck = s("head");
    let head_length = g.head_length;
    let neck_length = (t.head.length_mm - 203.3) * 1e-3 * ls;
    let neck_fraction = neck_length / head_length;
    let radius = |pc: f64| pc * 1e-2 * neck_length;
    let neck_mass = neck_fraction * head_neck.mass;
    let neck = Part::principal(
        neck_mass,
        [0.0, 0.0, 0.5 * neck_length],
        [
            neck_mass * radius(t.head.r_transverse_percent).powi(2),
            neck_mass * radius(t.head.r_sagittal_percent).powi(2),
            neck_mass * radius(t.head.r_longitudinal_percent).powi(2),
        ],
    );
    let head = rest(&head_neck, &neck).ok_or(AnthropometryError::NonFiniteResult)?;
    let head = shifted(&head, [0.0, 0.0, -neck_length]);

    // Hindfoot and forefoot: de Leva's foot (origin at the ankle, +Y forward) cut at the
    // metatarsophalangeal joint.
    let k = height / GAIT2392_STATURE;
    let mtp = [
        0.0,
        GAIT2392_MTP_FROM_HEEL * k - g.heel_to_ankle,
        -GAIT2392_MTP_BELOW_ANKLE * k,
    ];
    let forefoot_length = g.foot_length - GAIT2392_MTP_FROM_HEEL * k;
    let mut feet = Vec::new();
    for side in [Side::Right, Side::Left] {
        let foot = s(&format!("{}_foot", side.prefix()));
        let m = GAIT2392_TOES_FRACTION * foot.mass;
        let r = |pc: f64| pc * 1e-2 * forefoot_length;
        // Foot rows: transverse -> X, longitudinal -> Y, sagittal -> Z (as the default foot).
        let forefoot = Part::principal(
            m,
            [
                0.0,
                mtp[1] + GAIT2392_TOES_COM[0] * k,
                mtp[2] + GAIT2392_TOES_COM[1] * k,
            ],
            [
                m * r(t.foot.r_transverse_percent).powi(2),
                m * r(t.foot.r_longitudinal_percent).powi(2),
                m * r(t.foot.r_sagittal_percent).powi(2),
            ],
        );
        let hindfoot = rest(&foot, &forefoot).ok_or(AnthropometryError::NonFiniteResult)?;
        let forefoot = shifted(&forefoot, [-mtp[0], -mtp[1], -mtp[2]]);
        feet.push((hindfoot, forefoot));
    }
    let mut all = vec![&neck, &head];
    for (h, f) in &feet {
        all.push(h);
        all.push(f);
    }
    check(&all)?;

    let mut out = String::new();
    out.push_str(
        "# The three-dimensional model of seed 001 (section 2.1): 18 segments joined by 17 spherical\n\
         # joints (X-Y-Z angles) and a floating base at the lumbar joint (three translations and\n\
         # the pelvis's three angles): 57 DOFs. gaitgen's frame: X right, Y forward, Z up (the\n\
         # seed's x forward, y lateral, z up are our Y, X, Z).\n",
    );
    let _ = writeln!(
        out,
        "# Body: male, {} kg, {} m. Produced by gaitgen::anthropometry::seed_3d_toml;\n\
         # regenerate rather than edit.",
        num(body_mass),
        num(height)
    );
    out.push_str(SOURCES);
    out.push_str(
        "#  pelvis = lower trunk, torso = middle + upper trunk, both from the lumbar joint (OMPH);\n\
         #  hip and shoulder centres as the default skeleton (Hara et al. 2016; Pheasant &\n\
         #  Haslegrave 2006). Neck and head: de Leva's head + neck cut at MIDG (his other head\n\
         #  row's endpoint), the neck's mass its share of the length (16.3 %, an assumption), the\n\
         #  head the rest. Hindfoot and forefoot: de Leva's foot cut at the metatarsophalangeal\n\
         #  joint of Delp et al. (1990) IEEE TBME 37:757 (OpenSim gait2392, scaled by stature),\n\
         #  the forefoot with that model's toes' share of the foot mass (13.8 %) and centre of\n\
         #  mass, the hindfoot the rest (gaitgen/core/src/anthropometry/seed.rs says how).\n",
    );
    out.push_str("name = \"seed_3d\"\ngravity = [0.0, 0.0, -9.81]\n\n");
    let _ = writeln!(
        out,
        "[body]\nmass = {}\nheight = {}",
        num(a.body_mass),
        num(a.height)
    );
    out.push_str(
        "\n# The base: the lumbar joint's position along ground X, Y, Z, then the pelvis's angles.\n\
         [floating_base]\nname = \"ground_pelvis\"\n\
         translations = [\"pelvis_tx\", \"pelvis_ty\", \"pelvis_tz\"]\naxes = \"XYZ\"\n\
         rotations = [\"pelvis_tilt\", \"pelvis_list\", \"pelvis_rotation\"]\n",
    );
    write_body(&mut out, "pelvis", &s("pelvis"), None);
    write_body(
        &mut out,
        "torso",
        &s("torso"),
        Some(("pelvis", "lumbar", "XYZ", [0.0; 3])),
    );
    write_body(
        &mut out,
        "neck",
        &neck,
        Some(("torso", "lower_neck", "XYZ", g.neck_origin())),
    );
    write_body(
        &mut out,
        "head",
        &head,
        Some(("neck", "upper_neck", "XYZ", [0.0, 0.0, neck_length])),
    );
    for side in [Side::Right, Side::Left] {
        let p = side.prefix();
        let (ua, fa, hd) = (
            format!("{p}_upper_arm"),
            format!("{p}_forearm"),
            format!("{p}_hand"),
        );
        write_body(
            &mut out,
            &ua,
            &s(&ua),
            Some((
                "torso",
                &format!("{p}_shoulder"),
                "XYZ",
                g.shoulder_origin(side),
            )),
        );
        // de Leva's forearm and hand apart (the default skeleton combines them).
        let fa_row = &t.forearm;
        let hand_row = &t.hand;
        let sum = t.model_mass_percent_sum();
        let sc = |r: &super::DeLevaSegment| super::scale_row(r, body_mass, ls, sum);
        let (f, h) = (sc(fa_row), sc(hand_row));
        let vertical = |x: &super::Scaled| [x.moments_stl[1], x.moments_stl[0], x.moments_stl[2]];
        let forearm = Part::principal(f.mass, [0.0, 0.0, -f.com_fraction * f.length], vertical(&f));
        let hand = Part::principal(h.mass, [0.0, 0.0, -h.com_fraction * h.length], vertical(&h));
        check(&[&forearm, &hand])?;
        write_body(
            &mut out,
            &fa,
            &forearm,
            Some((&ua, &format!("{p}_elbow"), "XYZ", g.elbow_origin())),
        );
        write_body(
            &mut out,
            &hd,
            &hand,
            Some((&fa, &format!("{p}_wrist"), "XYZ", [0.0, 0.0, -f.length])),
        );
    }
    for (side, (hindfoot, forefoot)) in [Side::Right, Side::Left].into_iter().zip(&feet) {
        let p = side.prefix();
        let (th, sh, hf, ff) = (
            format!("{p}_thigh"),
            format!("{p}_shank"),
            format!("{p}_hindfoot"),
            format!("{p}_forefoot"),
        );
        write_body(
            &mut out,
            &th,
            &s(&th),
            Some(("pelvis", &format!("{p}_hip"), "XYZ", g.hip_origin(side))),
        );
        write_body(
            &mut out,
            &sh,
            &s(&sh),
            Some((&th, &format!("{p}_knee"), "XYZ", g.knee_origin())),
        );
        write_body(
            &mut out,
            &hf,
            hindfoot,
            Some((&sh, &format!("{p}_ankle"), "XYZ", g.ankle_origin())),
        );
        write_body(
            &mut out,
            &ff,
            forefoot,
            Some((&hf, &format!("{p}_mtp"), "XYZ", mtp)),
        );
    }
    let c = g.rocker_centre;
    let centre = [c[0] - mtp[0], c[1] - mtp[1], c[2] - mtp[2]];
    out.push_str(
        "\n# Rollover: the default skeleton's rocker (radius 0.3 leg length) on the forefoot, its\n\
         # centre moved from the ankle to the metatarsophalangeal joint; it rolls on z = 0.\n",
    );
    write_rollover(
        &mut out,
        ["right_forefoot", "left_forefoot"],
        g.rocker_radius,
        [centre, centre],
    );
    write_phases(
        &mut out,
        ["right_hindfoot", "left_hindfoot"],
        ["right_forefoot", "left_forefoot"],
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }

    #[test]
    fn the_rest_and_the_piece_make_the_whole() {
        let whole = combine(&[
            Part::principal(3.0, [0.01, 0.1, -0.2], [0.05, 0.04, 0.01]),
            Part::principal(1.0, [0.0, 0.25, -0.3], [0.002, 0.001, 0.002]),
        ]);
        let piece = Part::principal(0.4, [0.0, 0.2, -0.28], [0.001, 0.0005, 0.001]);
        let rest = rest(&whole, &piece).unwrap();
        let back = combine(&[piece, rest]);
        assert!(close(back.mass, whole.mass));
        for i in 0..3 {
            assert!(
                close(back.com[i], whole.com[i]),
                "{:?} {:?}",
                back.com,
                whole.com
            );
            for j in 0..3 {
                assert!(close(back.inertia[i][j], whole.inertia[i][j]));
            }
        }
        // A piece heavier than the whole, or one that takes more inertia than there is, leaves
        // no rigid body.
        assert!(rest_none(
            &whole,
            Part::principal(5.0, [0.0; 3], [0.001; 3])
        ));
        assert!(rest_none(
            &whole,
            Part::principal(0.1, whole.com, [1.0, 1.0, 1.0])
        ));
    }

    fn rest_none(whole: &Part, piece: Part) -> bool {
        rest(whole, &piece).is_none()
    }

    #[test]
    fn the_models_masses_are_the_body_mass_for_any_body() {
        for (mass, height) in [(84.0, 1.75), (85.0, 1.82), (52.5, 1.55), (120.0, 1.95)] {
            for text in [
                seed_planar_toml(mass, height).unwrap(),
                seed_3d_toml(mass, height).unwrap(),
            ] {
                let total: f64 = text
                    .lines()
                    .filter_map(|l| l.strip_prefix("mass = "))
                    .map(|m| m.parse::<f64>().unwrap())
                    .sum();
                // The [body] mass is listed too.
                assert!(close(total, 2.0 * mass), "{total} for {mass} kg");
            }
        }
    }

    #[test]
    fn bad_bodies_are_errors() {
        assert!(seed_planar_toml(-1.0, 1.75).is_err());
        assert!(seed_3d_toml(85.0, f64::NAN).is_err());
        assert!(seed_3d_toml(f64::INFINITY, 1.8).is_err());
    }
}
