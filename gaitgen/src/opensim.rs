//! OpenSim models in: an `.osim` file (OpenSim 4.x, or the 3.x layout with joints inside the
//! bodies) to the text of a gaitgen spec.
//!
//! Each OpenSim joint becomes a general joint (`frame` . steps . `child_frame`^-1, see
//! `gaitgen_core::model::general`): the parent and child offset frames (location, and
//! orientation as body-fixed X-Y-Z angles), then for a `CustomJoint` the translations of its
//! `SpatialTransform` (along the parent frame's axes) and its three rotations (successive,
//! body-fixed), each the axis's function of its coordinate. The other joints are the same with
//! fixed steps: `PinJoint` Rz; `SliderJoint` Tx; `UniversalJoint` Rx Ry; `GimbalJoint` and
//! `BallJoint` Rx Ry Rz (a ball's coordinates as X-Y-Z angles, so its generalised forces are
//! conjugate to the angle rates, not to OpenSim's angular-velocity speeds); `FreeJoint` Tx Ty
//! Tz Rx Ry Rz; `PlanarJoint` Tx Ty Rz; a `WeldJoint` merges its child into its parent (mass,
//! centre of mass and inertia combined; the joints on the child move to the parent). The
//! joint of the body on the ground is the root's joint to the ground, which the spec's one
//! phase, `floating`, is rooted at; the feet (`--feet`, or `calcn_r` and `calcn_l`) take the
//! measured loads. Locked coordinates are ordinary DOFs (OpenSim's inverse dynamics reports
//! what the lock supplies; so does gaitgen). Units are OpenSim's (m, rad, kg); the ground
//! frame is the model's (Y up for OpenSim models).
//!
//! What has no meaning for inverse dynamics (forces, muscles, markers, contact geometry,
//! controllers, probes) is left out and named in one note; what gaitgen cannot represent
//! (constraints, unknown joints and functions, a joint on `reverse`) is an error naming the
//! element and its line. No input panics.

use std::collections::HashMap;
use std::fmt;

use roxmltree::{Document, Node};

/// How to import.
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// The bodies the measured loads act on, in order (default: `calcn_r` and `calcn_l` if the
    /// model has both).
    pub feet: Option<Vec<String>>,
}

/// An imported model: the spec's text and what was left out.
#[derive(Clone, Debug)]
pub struct Imported {
    pub toml: String,
    /// One line naming what the importer skipped (empty if nothing).
    pub skipped: String,
}

/// A problem of the file: the element (tag and name), its line and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportError {
    pub element: String,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.element.is_empty() {
            write!(f, "{}:{}: {}", self.line, self.column, self.message)
        } else {
            write!(
                f,
                "{}:{}: {}: {}",
                self.line, self.column, self.element, self.message
            )
        }
    }
}

/// Every problem found, in file order.
#[derive(Clone, Debug)]
pub struct ImportErrors(pub Vec<ImportError>);

impl fmt::Display for ImportErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ImportErrors {}

type M3 = [[f64; 3]; 3];
type V3 = [f64; 3];

const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mul(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn mulv(a: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[j][i];
        }
    }
    m
}

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `R = Rx(a) Ry(b) Rz(c)`.
fn xyz(a: V3) -> M3 {
    let (sa, ca) = a[0].sin_cos();
    let (sb, cb) = a[1].sin_cos();
    let (sc, cc) = a[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]];
    let ry = [[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]];
    let rz = [[cc, -sc, 0.0], [sc, cc, 0.0], [0.0, 0.0, 1.0]];
    mul(&mul(&rx, &ry), &rz)
}

/// The X-Y-Z angles of a rotation.
fn angles(r: &M3) -> V3 {
    let b = r[0][2].clamp(-1.0, 1.0).asin();
    let a = (-r[1][2]).atan2(r[2][2]);
    let c = (-r[0][1]).atan2(r[0][0]);
    [a, b, c]
}

/// A rigid transform (rotation, origin) in the enclosing frame.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pose {
    r: M3,
    p: V3,
    /// The X-Y-Z angles `r` was made from, when read (written back as read).
    angles: Option<V3>,
}

impl Pose {
    const IDENTITY: Pose = Pose {
        r: IDENTITY,
        p: [0.0; 3],
        angles: None,
    };

    fn from_xyz(p: V3, a: V3) -> Pose {
        Pose {
            r: xyz(a),
            p,
            angles: Some(a),
        }
    }

    fn is_identity(&self) -> bool {
        self.r == IDENTITY && self.p == [0.0; 3]
    }

    fn angles(&self) -> V3 {
        self.angles.unwrap_or_else(|| angles(&self.r))
    }

    fn then(&self, o: &Pose) -> Pose {
        Pose {
            r: mul(&self.r, &o.r),
            p: add(self.p, mulv(&self.r, &o.p)),
            angles: None,
        }
    }

    fn inverse(&self) -> Pose {
        let rt = transpose(&self.r);
        Pose {
            r: rt,
            p: mulv(&rt, &self.p).map(|x| -x),
            angles: None,
        }
    }
}

/// A body's mass properties (inertia about the centre of mass, body frame).
#[derive(Clone, Debug)]
struct Body {
    name: String,
    mass: f64,
    com: V3,
    inertia: M3,
    line: u32,
}

impl Body {
    /// Adds `o`, whose frame is at `x` in this body's frame.
    fn absorb(&mut self, o: &Body, x: &Pose) {
        let m = self.mass + o.mass;
        let oc = add(x.p, mulv(&x.r, &o.com));
        let com = if m > 0.0 {
            [0, 1, 2].map(|k| (self.mass * self.com[k] + o.mass * oc[k]) / m)
        } else {
            self.com
        };
        let oi = mul(&mul(&x.r, &o.inertia), &transpose(&x.r));
        let shift = |mass: f64, c: V3| -> M3 {
            let d = sub(c, com);
            let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let mut s = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    s[i][j] = mass * (if i == j { dd } else { 0.0 } - d[i] * d[j]);
                }
            }
            s
        };
        let (s1, s2) = (shift(self.mass, self.com), shift(o.mass, oc));
        for i in 0..3 {
            for j in 0..3 {
                self.inertia[i][j] += oi[i][j] + s1[i][j] + s2[i][j];
            }
        }
        self.mass = m;
        self.com = com;
    }
}

/// The amount of a step as a function of its coordinate.
#[derive(Clone, Debug, PartialEq)]
enum Func {
    Constant(f64),
    Linear(f64, f64),
    /// Constant term first.
    Polynomial(Vec<f64>),
    Spline {
        x: Vec<f64>,
        y: Vec<f64>,
        scale: f64,
    },
}

impl Func {
    fn scaled(self, k: f64) -> Func {
        match self {
            Func::Constant(c) => Func::Constant(k * c),
            Func::Linear(a, b) => Func::Linear(k * a, k * b),
            Func::Polynomial(c) => Func::Polynomial(c.into_iter().map(|x| k * x).collect()),
            Func::Spline { x, y, scale } => Func::Spline {
                x,
                y,
                scale: k * scale,
            },
        }
    }
}

#[derive(Clone, Debug)]
struct Step {
    rotate: bool,
    axis: V3,
    coordinate: Option<String>,
    func: Func,
}

/// A joint as read: its bodies, frames, coordinates and steps.
#[derive(Clone, Debug)]
struct Joint {
    name: String,
    parent: String,
    child: String,
    /// The joint frame in the parent and in the child body.
    parent_frame: Pose,
    child_frame: Pose,
    coordinates: Vec<String>,
    steps: Vec<Step>,
    weld: bool,
    line: u32,
}

struct Reader<'a, 'i> {
    doc: &'a Document<'i>,
    errors: Vec<ImportError>,
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(|c| c.is_element())
}

fn child<'a, 'i>(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    elements(n).find(|c| c.tag_name().name() == name)
}

/// `<Tag name="x">` as "`Tag` `x`", or "`Tag`".
fn describe(n: Node<'_, '_>) -> String {
    match n.attribute("name") {
        Some(name) => format!("<{} name=\"{name}\">", n.tag_name().name()),
        None => format!("<{}>", n.tag_name().name()),
    }
}

impl<'a, 'i> Reader<'a, 'i> {
    fn error(&mut self, n: Node<'_, '_>, message: impl Into<String>) {
        let pos = self.doc.text_pos_at(n.range().start);
        self.errors.push(ImportError {
            element: describe(n),
            line: pos.row,
            column: pos.col,
            message: message.into(),
        });
    }

    fn line(&self, n: Node<'_, '_>) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    /// The numbers of an element's text.
    fn numbers(&mut self, n: Node<'_, '_>) -> Option<Vec<f64>> {
        let text = n.text().unwrap_or("");
        let mut out = Vec::new();
        for w in text.split_whitespace() {
            match w.parse::<f64>() {
                Ok(x) if x.is_finite() => out.push(x),
                _ => {
                    self.error(n, format!("`{w}` is not a finite number"));
                    return None;
                }
            }
        }
        Some(out)
    }

    fn vec3_of(&mut self, n: Node<'_, '_>) -> Option<V3> {
        let xs = self.numbers(n)?;
        match <[f64; 3]>::try_from(xs.as_slice()) {
            Ok(v) => Some(v),
            Err(_) => {
                self.error(n, format!("has {} numbers; 3 expected", xs.len()));
                None
            }
        }
    }

    /// A child's three numbers, or `default` when absent (OpenSim omits default values).
    fn vec3(&mut self, n: Node<'_, '_>, name: &str, default: V3) -> Option<V3> {
        match child(n, name) {
            Some(c) => self.vec3_of(c),
            None => Some(default),
        }
    }

    fn number(&mut self, n: Node<'_, '_>, name: &str, default: Option<f64>) -> Option<f64> {
        let Some(c) = child(n, name) else {
            if default.is_none() {
                self.error(n, format!("has no <{name}>"));
            }
            return default;
        };
        let xs = self.numbers(c)?;
        match xs.as_slice() {
            [x] => Some(*x),
            _ => {
                self.error(c, format!("has {} numbers; 1 expected", xs.len()));
                None
            }
        }
    }

    fn body(&mut self, n: Node<'_, '_>) -> Option<Body> {
        let name = n.attribute("name").unwrap_or("").to_string();
        if name.is_empty() {
            self.error(n, "a body without a name");
            return None;
        }
        let mass = self.number(n, "mass", None)?;
        if mass < 0.0 {
            let at = child(n, "mass").unwrap_or(n);
            self.error(at, format!("a negative mass ({mass} kg)"));
            return None;
        }
        let com = self.vec3(n, "mass_center", [0.0; 3])?;
        let i = if let Some(c) = child(n, "inertia") {
            let xs = self.numbers(c)?;
            if xs.len() != 6 {
                self.error(
                    c,
                    format!(
                        "has {} numbers; 6 expected (Ixx Iyy Izz Ixy Ixz Iyz)",
                        xs.len()
                    ),
                );
                return None;
            }
            xs
        } else {
            // 3.x: inertia_xx .. inertia_yz.
            let mut xs = Vec::new();
            for k in ["xx", "yy", "zz", "xy", "xz", "yz"] {
                xs.push(self.number(n, &format!("inertia_{k}"), Some(0.0))?);
            }
            xs
        };
        Some(Body {
            name,
            mass,
            com,
            inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
            line: self.line(n),
        })
    }

    /// A function element (`LinearFunction`, `Constant`, ...).
    fn function(&mut self, n: Node<'_, '_>) -> Option<Func> {
        match n.tag_name().name() {
            "Constant" => Some(Func::Constant(self.number(n, "value", Some(0.0))?)),
            "LinearFunction" => {
                let c = match child(n, "coefficients") {
                    Some(c) => self.numbers(c)?,
                    None => vec![1.0, 0.0],
                };
                if c.len() != 2 {
                    self.error(n, format!("has {} coefficients; 2 expected", c.len()));
                    return None;
                }
                Some(Func::Linear(c[0], c[1]))
            }
            "PolynomialFunction" => {
                let Some(c) = child(n, "coefficients") else {
                    self.error(n, "has no <coefficients>");
                    return None;
                };
                let mut c = self.numbers(c)?;
                if c.is_empty() || c.len() > 16 {
                    self.error(n, format!("has {} coefficients; 1 to 16 expected", c.len()));
                    return None;
                }
                c.reverse();
                Some(Func::Polynomial(c))
            }
            "SimmSpline" | "NaturalCubicSpline" => {
                let (Some(x), Some(y)) = (child(n, "x"), child(n, "y")) else {
                    self.error(n, "needs <x> and <y>");
                    return None;
                };
                let (x, y) = (self.numbers(x)?, self.numbers(y)?);
                if x.len() < 2 || x.len() != y.len() {
                    self.error(n, format!("has {} knots and {} values", x.len(), y.len()));
                    return None;
                }
                if x.windows(2).any(|w| w[1] <= w[0] || w[1].is_nan()) {
                    self.error(n, "its knots <x> do not increase strictly");
                    return None;
                }
                Some(Func::Spline { x, y, scale: 1.0 })
            }
            "MultiplierFunction" => {
                let scale = self.number(n, "scale", Some(1.0))?;
                let inner = child(n, "function")
                    .and_then(|f| elements(f).next())
                    .or_else(|| {
                        elements(n).find(|c| !matches!(c.tag_name().name(), "scale" | "function"))
                    });
                let Some(inner) = inner else {
                    self.error(n, "has no function to multiply");
                    return None;
                };
                Some(self.function(inner)?.scaled(scale))
            }
            other => {
                self.error(
                    n,
                    format!("function type `{other}` is not supported (supported: Constant, LinearFunction, PolynomialFunction, SimmSpline, NaturalCubicSpline, MultiplierFunction)"),
                );
                None
            }
        }
    }

    /// A `CustomJoint`'s `SpatialTransform`: translations first (along the parent frame's
    /// axes), then the rotations.
    fn spatial_transform(&mut self, joint: Node<'_, '_>) -> Option<Vec<Step>> {
        let Some(st) = child(joint, "SpatialTransform") else {
            self.error(joint, "has no <SpatialTransform>");
            return None;
        };
        let mut rot = Vec::new();
        let mut tra = Vec::new();
        let mut ok = true;
        for ax in elements(st) {
            if ax.tag_name().name() != "TransformAxis" {
                self.error(ax, "unexpected element in <SpatialTransform>");
                ok = false;
                continue;
            }
            let name = ax.attribute("name").unwrap_or("");
            let rotate = match name {
                "rotation1" | "rotation2" | "rotation3" => true,
                "translation1" | "translation2" | "translation3" => false,
                _ => {
                    self.error(
                        ax,
                        "a TransformAxis is named rotation1..3 or translation1..3",
                    );
                    ok = false;
                    continue;
                }
            };
            let Some(axis) = child(ax, "axis").and_then(|a| self.vec3_of(a)) else {
                if child(ax, "axis").is_none() {
                    self.error(ax, "has no <axis>");
                }
                ok = false;
                continue;
            };
            let coords: Vec<String> = child(ax, "coordinates")
                .and_then(|c| c.text())
                .unwrap_or("")
                .split_whitespace()
                .map(str::to_string)
                .collect();
            if coords.len() > 1 {
                self.error(
                    ax,
                    "a function of more than one coordinate is not supported",
                );
                ok = false;
                continue;
            }
            let func_node = child(ax, "function")
                .and_then(|f| elements(f).next())
                .or_else(|| {
                    elements(ax).find(|c| {
                        !matches!(c.tag_name().name(), "axis" | "coordinates" | "function")
                    })
                });
            let func = match func_node {
                Some(f) => match self.function(f) {
                    Some(f) => f,
                    None => {
                        ok = false;
                        continue;
                    }
                },
                None if coords.is_empty() => Func::Constant(0.0),
                None => Func::Linear(1.0, 0.0),
            };
            let coordinate = coords.into_iter().next();
            let norm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            let moves = coordinate.is_some() || func != Func::Constant(0.0);
            if moves && norm <= 1e-12 {
                self.error(ax, "its axis is zero");
                ok = false;
                continue;
            }
            let step = Step {
                rotate,
                axis,
                coordinate,
                func,
            };
            // A constant zero does nothing.
            if step.coordinate.is_none() && step.func == Func::Constant(0.0) {
                continue;
            }
            if rotate {
                rot.push(step);
            } else {
                tra.push(step);
            }
        }
        tra.extend(rot);
        ok.then_some(tra)
    }

    /// The coordinates of a joint: 4.x `<coordinates>`, 3.x `<CoordinateSet><objects>`.
    fn coordinates(&mut self, joint: Node<'_, '_>) -> Vec<String> {
        let list = child(joint, "coordinates")
            .or_else(|| child(joint, "CoordinateSet").and_then(|c| child(c, "objects")));
        let Some(list) = list else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for c in elements(list) {
            if c.tag_name().name() != "Coordinate" {
                self.error(c, "unexpected element among the coordinates");
                continue;
            }
            match c.attribute("name") {
                Some(n) if !n.is_empty() => out.push(n.to_string()),
                _ => self.error(c, "a coordinate without a name"),
            }
        }
        out
    }

    /// The steps of a joint of a fixed kind, by its coordinates.
    fn fixed_steps(
        &mut self,
        joint: Node<'_, '_>,
        kind: &str,
        coords: &[String],
    ) -> Option<Vec<Step>> {
        let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        // (rotate, axis) per coordinate, in the coordinates' order; then the order of steps.
        let (layout, order): (Vec<(bool, V3)>, Vec<usize>) = match kind {
            "PinJoint" => (vec![(true, z)], vec![0]),
            "SliderJoint" => (vec![(false, x)], vec![0]),
            "UniversalJoint" => (vec![(true, x), (true, y)], vec![0, 1]),
            "GimbalJoint" | "BallJoint" => (vec![(true, x), (true, y), (true, z)], vec![0, 1, 2]),
            "FreeJoint" => (
                vec![
                    (true, x),
                    (true, y),
                    (true, z),
                    (false, x),
                    (false, y),
                    (false, z),
                ],
                vec![3, 4, 5, 0, 1, 2],
            ),
            "PlanarJoint" => (vec![(true, z), (false, x), (false, y)], vec![1, 2, 0]),
            "WeldJoint" => (vec![], vec![]),
            _ => unreachable!("only called for the kinds above"),
        };
        if coords.len() != layout.len() {
            self.error(
                joint,
                format!(
                    "a {kind} has {} coordinates; this one has {}",
                    layout.len(),
                    coords.len()
                ),
            );
            return None;
        }
        Some(
            order
                .into_iter()
                .map(|k| Step {
                    rotate: layout[k].0,
                    axis: layout[k].1,
                    coordinate: Some(coords[k].clone()),
                    func: Func::Linear(1.0, 0.0),
                })
                .collect(),
        )
    }

    /// A joint element (4.x in the `JointSet`, or 3.x inside its child body `child3`).
    fn joint(&mut self, n: Node<'_, '_>, child3: Option<&str>) -> Option<Joint> {
        let kind = n.tag_name().name();
        let name = n.attribute("name").unwrap_or("").to_string();
        if name.is_empty() {
            self.error(n, "a joint without a name");
            return None;
        }
        const KINDS: &[&str] = &[
            "CustomJoint",
            "PinJoint",
            "SliderJoint",
            "UniversalJoint",
            "GimbalJoint",
            "BallJoint",
            "FreeJoint",
            "PlanarJoint",
            "WeldJoint",
        ];
        if !KINDS.contains(&kind) {
            self.error(
                n,
                format!(
                    "joint type `{kind}` is not supported (supported: {})",
                    KINDS.join(", ")
                ),
            );
            return None;
        }
        if child(n, "reverse").and_then(|r| r.text()).map(str::trim) == Some("true") {
            self.error(n, "a reversed joint (`<reverse>true`) is not supported");
            return None;
        }
        let coords = self.coordinates(n);
        let (parent, child_body, parent_frame, child_frame) = match child3 {
            Some(c) => {
                let Some(p) = child(n, "parent_body").and_then(|p| p.text()) else {
                    self.error(n, "has no <parent_body>");
                    return None;
                };
                let pf = Pose::from_xyz(
                    self.vec3(n, "location_in_parent", [0.0; 3])?,
                    self.vec3(n, "orientation_in_parent", [0.0; 3])?,
                );
                let cf = Pose::from_xyz(
                    self.vec3(n, "location", [0.0; 3])?,
                    self.vec3(n, "orientation", [0.0; 3])?,
                );
                (p.trim().to_string(), c.to_string(), pf, cf)
            }
            None => {
                let (p, pf) = self.socket_frame(n, "socket_parent_frame")?;
                let (c, cf) = self.socket_frame(n, "socket_child_frame")?;
                (p, c, pf, cf)
            }
        };
        let steps = match kind {
            "CustomJoint" => {
                let steps = self.spatial_transform(n)?;
                for s in &steps {
                    if let Some(c) = &s.coordinate
                        && !coords.contains(c)
                    {
                        self.error(n, format!("a TransformAxis names `{c}`, which is not a coordinate of this joint"));
                        return None;
                    }
                }
                steps
            }
            _ => self.fixed_steps(n, kind, &coords)?,
        };
        Some(Joint {
            name,
            parent,
            child: child_body,
            parent_frame,
            child_frame,
            coordinates: coords,
            steps,
            weld: kind == "WeldJoint",
            line: self.line(n),
        })
    }

    /// A 4.x socket: the body it ends on and the frame's pose in that body (an offset frame
    /// of the joint's `<frames>`, or the body itself).
    fn socket_frame(&mut self, joint: Node<'_, '_>, socket: &str) -> Option<(String, Pose)> {
        let Some(path) = child(joint, socket).and_then(|s| s.text()).map(str::trim) else {
            self.error(joint, format!("has no <{socket}>"));
            return None;
        };
        let last = path.rsplit('/').next().unwrap_or(path);
        let frame = child(joint, "frames").and_then(|f| {
            elements(f).find(|c| {
                c.tag_name().name() == "PhysicalOffsetFrame" && c.attribute("name") == Some(last)
            })
        });
        let Some(frame) = frame else {
            // The socket names a body (or the ground) directly.
            return Some((last.to_string(), Pose::IDENTITY));
        };
        let Some(parent) = child(frame, "socket_parent").and_then(|s| s.text()) else {
            self.error(frame, "has no <socket_parent>");
            return None;
        };
        let body = parent.trim().rsplit('/').next().unwrap_or("").to_string();
        let pose = Pose::from_xyz(
            self.vec3(frame, "translation", [0.0; 3])?,
            self.vec3(frame, "orientation", [0.0; 3])?,
        );
        Some((body, pose))
    }
}

/// The sets of a `<Model>` that have no meaning for inverse dynamics, skipped.
const SKIPPED_SETS: &[&str] = &[
    "ForceSet",
    "MarkerSet",
    "ContactGeometrySet",
    "ControllerSet",
    "ProbeSet",
    "ComponentSet",
];

/// Elements of a `<Model>` read or ignored as metadata.
const KNOWN: &[&str] = &[
    "credits",
    "publications",
    "length_units",
    "force_units",
    "gravity",
    "Ground",
    "BodySet",
    "JointSet",
    "ConstraintSet",
    "defaults",
    "assembly_accuracy",
    "validate_for_dynamics",
];

/// The `.osim` text to a spec's text.
pub fn import(text: &str, options: &ImportOptions) -> Result<Imported, ImportErrors> {
    let doc = Document::parse(text).map_err(|e| {
        let pos = e.pos();
        ImportErrors(vec![ImportError {
            element: String::new(),
            line: pos.row,
            column: pos.col,
            message: format!("not well-formed XML: {e}"),
        }])
    })?;
    let mut r = Reader {
        doc: &doc,
        errors: Vec::new(),
    };
    let root = doc.root_element();
    let model = if root.tag_name().name() == "Model" {
        Some(root)
    } else {
        child(root, "Model")
    };
    let Some(model) = model else {
        r.error(
            root,
            "no <Model> (an OpenSim model file is <OpenSimDocument><Model>...)",
        );
        return Err(ImportErrors(r.errors));
    };
    let version = root.attribute("Version").unwrap_or("?").to_string();
    let model_name = model.attribute("name").unwrap_or("model");
    let gravity = r.vec3(model, "gravity", [0.0, -9.80665, 0.0]);
    let mut skipped: Vec<String> = Vec::new();
    for e in elements(model) {
        let tag = e.tag_name().name();
        if SKIPPED_SETS.contains(&tag) {
            let n = child(e, "objects").map_or(0, |o| elements(o).count());
            if n > 0 {
                skipped.push(format!("{n} in <{tag}>"));
            }
        } else if !KNOWN.contains(&tag) {
            skipped.push(format!("<{tag}>"));
        }
    }
    if let Some(cs) = child(model, "ConstraintSet").and_then(|c| child(c, "objects")) {
        for c in elements(cs) {
            r.error(
                c,
                "kinematic constraints are not supported (gaitgen computes the open tree's inverse dynamics)",
            );
        }
    }
    // Bodies, and joints (4.x JointSet, or 3.x inside the bodies).
    let mut bodies: Vec<Body> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let body_nodes: Vec<Node<'_, '_>> = child(model, "BodySet")
        .and_then(|b| child(b, "objects"))
        .map(|o| {
            elements(o)
                .filter(|b| b.tag_name().name() == "Body")
                .collect()
        })
        .unwrap_or_default();
    let mut ground = "ground".to_string();
    if let Some(g) = child(model, "Ground") {
        ground = g.attribute("name").unwrap_or("ground").to_string();
    }
    for b in &body_nodes {
        let name = b.attribute("name").unwrap_or("");
        let j3 = child(*b, "Joint");
        if name == ground && child(model, "Ground").is_none() {
            continue; // 3.x: the ground is a body
        }
        if let Some(body) = r.body(*b) {
            bodies.push(body);
        }
        if let Some(j3) = j3 {
            for j in elements(j3) {
                if let Some(j) = r.joint(j, Some(name)) {
                    joints.push(j);
                }
            }
        }
    }
    for o in elements(model).filter(|e| e.tag_name().name() == "BodySet") {
        for e in child(o, "objects").into_iter().flat_map(elements) {
            if e.tag_name().name() != "Body" {
                r.error(e, "unexpected element in the <BodySet> (only <Body>)");
            }
        }
    }
    if let Some(js) = child(model, "JointSet").and_then(|j| child(j, "objects")) {
        for j in elements(js) {
            if let Some(j) = r.joint(j, None) {
                joints.push(j);
            }
        }
    }
    let Some(gravity) = gravity else {
        return Err(ImportErrors(r.errors));
    };
    if !r.errors.is_empty() {
        return Err(ImportErrors(r.errors));
    }
    build(
        &doc, model, &ground, model_name, &version, gravity, bodies, joints, skipped, options,
    )
    .map_err(ImportErrors)
}

fn plain_error(doc: &Document<'_>, n: Node<'_, '_>, message: String) -> ImportError {
    let pos = doc.text_pos_at(n.range().start);
    ImportError {
        element: describe(n),
        line: pos.row,
        column: pos.col,
        message,
    }
}

#[allow(clippy::too_many_arguments)]
fn build(
    doc: &Document<'_>,
    model: Node<'_, '_>,
    ground: &str,
    model_name: &str,
    version: &str,
    gravity: V3,
    mut bodies: Vec<Body>,
    joints: Vec<Joint>,
    skipped: Vec<String>,
    options: &ImportOptions,
) -> Result<Imported, Vec<ImportError>> {
    let mut errors = Vec::new();
    let at_line = |line: u32, element: String, message: String| ImportError {
        element,
        line,
        column: 1,
        message,
    };
    let index: HashMap<String, usize> = bodies
        .iter()
        .enumerate()
        .map(|(i, b)| (b.name.clone(), i))
        .collect();
    let is_ground = |n: &str| n == ground && !index.contains_key(n);
    // One joint per child body; parents known.
    let mut joint_of: Vec<Option<usize>> = vec![None; bodies.len()];
    for (k, j) in joints.iter().enumerate() {
        let what = format!("joint `{}`", j.name);
        let Some(&c) = index.get(&j.child) else {
            errors.push(at_line(
                j.line,
                what,
                format!("its child `{}` is not a body", j.child),
            ));
            continue;
        };
        if !is_ground(&j.parent) && !index.contains_key(&j.parent) {
            errors.push(at_line(
                j.line,
                what,
                format!("its parent `{}` is not a body", j.parent),
            ));
            continue;
        }
        if let Some(first) = joint_of[c] {
            errors.push(at_line(
                j.line,
                what,
                format!(
                    "body `{}` already has joint `{}`: a closed loop is not supported",
                    j.child, joints[first].name
                ),
            ));
            continue;
        }
        joint_of[c] = Some(k);
    }
    for (i, b) in bodies.iter().enumerate() {
        if joint_of[i].is_none() {
            errors.push(at_line(
                b.line,
                format!("<Body name=\"{}\">", b.name),
                "no joint connects this body to the model".into(),
            ));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    // Welds: each welded body's host (a body that keeps its joint) and its pose there.
    // Depth from the ground, iteratively; a cycle of parents is an error.
    let n = bodies.len();
    let parent_of =
        |i: usize| -> Option<usize> { index.get(&joints[joint_of[i]?].parent).copied() };
    let mut host: Vec<Option<(usize, Pose)>> = vec![None; n];
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut state = vec![0u8; n]; // 0 new, 1 on the path, 2 done
    for start in 0..n {
        let mut path = Vec::new();
        let mut i = start;
        loop {
            if state[i] == 2 {
                break;
            }
            if state[i] == 1 {
                errors.push(at_line(
                    bodies[i].line,
                    format!("<Body name=\"{}\">", bodies[i].name),
                    "its joints form a loop: the bodies must form a tree rooted at the ground"
                        .into(),
                ));
                return Err(errors);
            }
            state[i] = 1;
            path.push(i);
            match parent_of(i) {
                Some(p) => i = p,
                None => break,
            }
        }
        for &b in path.iter().rev() {
            state[b] = 2;
            order.push(b);
        }
    }
    for &b in &order {
        let j = &joints[joint_of[b].expect("checked")];
        if j.weld {
            let x = j.parent_frame.then(&j.child_frame.inverse());
            match parent_of(b) {
                None => {
                    errors.push(at_line(
                        j.line,
                        format!("joint `{}`", j.name),
                        "a body welded to the ground is not supported (it takes no part in the motion: remove it)".into(),
                    ));
                }
                Some(p) => {
                    let (h, hp) = host[p].unwrap_or((p, Pose::IDENTITY));
                    host[b] = Some((h, hp.then(&x)));
                }
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    for &b in &order {
        if let Some((h, x)) = host[b] {
            let welded = bodies[b].clone();
            bodies[h].absorb(&welded, &x);
        }
    }
    // The segments: every body that is not welded; the root is the one on the ground.
    let kept: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&b| host[b].is_none())
        .collect();
    let roots: Vec<usize> = kept
        .iter()
        .copied()
        .filter(|&b| parent_of(b).is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<&str> = roots.iter().map(|&b| bodies[b].name.as_str()).collect();
        errors.push(plain_error(
            doc,
            model,
            format!(
                "{} bodies are joined to the ground ({}); gaitgen's skeletons have exactly one",
                roots.len(),
                names.join(", ")
            ),
        ));
        return Err(errors);
    }
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &b in &kept {
        if let Some(p) = parent_of(b) {
            let p = host[p].map_or(p, |(h, _)| h);
            children[p].push(b);
        }
    }
    let leaves: Vec<&str> = kept
        .iter()
        .filter(|&&b| children[b].is_empty())
        .map(|&b| bodies[b].name.as_str())
        .collect();
    let feet: Vec<String> = match &options.feet {
        Some(f) => f.clone(),
        None if index.contains_key("calcn_r") && index.contains_key("calcn_l") => {
            vec!["calcn_r".into(), "calcn_l".into()]
        }
        None => Vec::new(),
    };
    for f in &feet {
        match index.get(f) {
            Some(&b) if host[b].is_some() => errors.push(plain_error(
                doc,
                model,
                format!(
                    "foot `{f}` is welded to `{}`: name that body",
                    bodies[host[b].expect("some").0].name
                ),
            )),
            Some(_) => {}
            None => errors.push(plain_error(
                doc,
                model,
                format!("foot `{f}` is not a body of the model"),
            )),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    // The rollover: on leaves (a spec needs one); the feet's leaves, else the first leaf.
    let mut rollover_feet: Vec<&str> = Vec::new();
    for f in &feet {
        let mut b = index[f.as_str()];
        while let Some(&c) = children[b].first() {
            b = c;
        }
        if !rollover_feet.contains(&bodies[b].name.as_str()) {
            rollover_feet.push(bodies[b].name.as_str());
        }
    }
    if rollover_feet.is_empty()
        && let Some(l) = leaves.first()
    {
        rollover_feet.push(l);
    }
    let mut t = String::new();
    let num = |x: f64| format!("{:?}", if x == 0.0 { 0.0 } else { x });
    let v3 = |v: V3| format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]));
    let list = |xs: &[f64]| {
        let items: Vec<String> = xs.iter().map(|&x| num(x)).collect();
        format!("[{}]", items.join(", "))
    };
    let quoted = |s: &str| format!("{s:?}");
    t.push_str(&format!(
        "# Imported from OpenSim model `{model_name}` (document version {version}) by `gaitgen import`.\n"
    ));
    t.push_str("# Units and frames are OpenSim's: m, rad, kg, the model's ground frame.\n");
    if !skipped.is_empty() {
        t.push_str(&format!(
            "# Left out (no meaning for inverse dynamics): {}.\n",
            skipped.join(", ")
        ));
    }
    t.push_str(&format!("name = {}\n", quoted(&spec_name(model_name))));
    t.push_str(&format!("gravity = {}\n", v3(gravity)));
    // Y up: OpenSim's ground frame, which the stance phases' rollover and centres of pressure
    // follow. Any other gravity leaves the frame to the spec's rule, with no stance phases.
    let opensim_frame = gravity[0] == 0.0 && gravity[2] == 0.0 && gravity[1] < 0.0;
    if opensim_frame {
        t.push_str("ground_frame = \"opensim\"\n");
    }
    if kept
        .iter()
        .any(|&b| !triangle_inequality(&bodies[b].inertia))
    {
        t.push_str(
            "# OpenSim accepts inertias no rigid body has (one principal moment above the\n",
        );
        t.push_str("# sum of the other two), and this model has some.\n");
        t.push_str("triangle_inequality = false\n");
    }
    for &b in &kept {
        let body = &bodies[b];
        let j = &joints[joint_of[b].expect("checked")];
        t.push_str("\n[[segment]]\n");
        t.push_str(&format!("name = {}\n", quoted(&body.name)));
        if let Some(p) = parent_of(b) {
            let p = host[p].map_or(p, |(h, _)| h);
            t.push_str(&format!("parent = {}\n", quoted(&bodies[p].name)));
        }
        t.push_str(&format!("mass = {}\n", num(body.mass)));
        t.push_str(&format!("com = {}\n", v3(body.com)));
        let i = body.inertia;
        t.push_str(&format!(
            "inertia = [{}, {}, {}]\n",
            v3(i[0]),
            v3(i[1]),
            v3(i[2])
        ));
        t.push_str("\n[segment.joint]\n");
        t.push_str(&format!("name = {}\n", quoted(&j.name)));
        let names: Vec<String> = j.coordinates.iter().map(|c| quoted(c)).collect();
        t.push_str(&format!("dofs = [{}]\n", names.join(", ")));
        // The parent frame, moved onto the host of a welded parent.
        let mut pf = j.parent_frame;
        if let Some(p) = parent_of(b)
            && let Some((_, x)) = host[p]
        {
            pf = x.then(&pf);
        }
        let frame = |pose: &Pose| {
            format!(
                "{{ origin = {}, orientation = {} }}",
                v3(pose.p),
                v3(pose.angles())
            )
        };
        if !pf.is_identity() {
            t.push_str(&format!("frame = {}\n", frame(&pf)));
        }
        if !j.child_frame.is_identity() {
            t.push_str(&format!("child_frame = {}\n", frame(&j.child_frame)));
        }
        if j.steps.is_empty() {
            t.push_str("step = []\n");
        }
        for s in &j.steps {
            t.push_str("\n[[segment.joint.step]]\n");
            let key = if s.rotate { "rotate" } else { "translate" };
            t.push_str(&format!("{key} = {}\n", v3(s.axis)));
            let Some(c) = &s.coordinate else {
                let value = match &s.func {
                    Func::Constant(c) => *c,
                    _ => 0.0,
                };
                t.push_str(&format!("value = {}\n", num(value)));
                continue;
            };
            t.push_str(&format!("dof = {}\n", quoted(c)));
            match &s.func {
                Func::Linear(a, b) if *a == 1.0 && *b == 0.0 => {}
                Func::Linear(a, b) => t.push_str(&format!("linear = [{}, {}]\n", num(*a), num(*b))),
                Func::Constant(k) => t.push_str(&format!("polynomial = [{}]\n", num(*k))),
                Func::Polynomial(c) => t.push_str(&format!("polynomial = {}\n", list(c))),
                Func::Spline { x, y, scale } => {
                    t.push_str(&format!(
                        "spline = {{ x = {}, y = {} }}\n",
                        list(x),
                        list(y)
                    ));
                    if *scale != 1.0 {
                        t.push_str(&format!("scale = {}\n", num(*scale)));
                    }
                }
            }
        }
    }
    let loads: Vec<String> = feet.iter().map(|f| quoted(f)).collect();
    let floating = format!(
        "\n[[phase]]\nname = \"floating\"\nkind = \"floating\"\nloads = [{}]\n",
        loads.join(", ")
    );
    let idle = |t: &mut String| {
        t.push_str(
            "\n# The spec format joins a stance foot to the ground by a rollover joint; the\n",
        );
        t.push_str(
            "# imported model's phase is floating, which leaves it idle (a pivot at the origin).\n",
        );
        t.push_str("[rollover]\ndof = \"rollover\"\n");
        for f in &rollover_feet {
            t.push_str(&format!(
                "\n[[rollover.foot]]\nsegment = {}\nrocker = {{ radius = 0.0, centre = [0.0, 0.0, 0.0] }}\n",
                quoted(f)
            ));
        }
    };
    // Stance phases need two feet on two leaves, in OpenSim's frame; their rockers come from
    // the model in its default pose, so from the spec with the floating phase alone.
    let mut floating_only = t.clone();
    idle(&mut floating_only);
    floating_only.push_str(&floating);
    let rockers = (opensim_frame && feet.len() == 2 && rollover_feet.len() == 2)
        .then(|| stance_rockers(&floating_only, &feet, &rollover_feet))
        .flatten();
    let Some(rockers) = rockers else {
        return Ok(Imported {
            toml: floating_only,
            skipped: skipped_note(&skipped),
        });
    };
    t.push_str(&format!(
        "\n# Stance phases: the stance foot rolls on the ground (Y = 0) by a rollover joint\n\
         # about Z, on a circular rocker of radius 0.3 L (L: the hip joint centre's height\n\
         # above the sole; Hansen AH et al. 2004, Clin Biomech 19(4):407-414) that touches the\n\
         # ground at foot angle 0 under the centre of mass of `{}` (and of `{}`), the sole\n\
         # at the foot's lowest joint centre, in the model's default pose. Replace them with\n\
         # measured roll-over shapes where known.\n",
        feet[0], feet[1]
    ));
    t.push_str("[rollover]\ndof = \"rollover\"\n");
    for (leaf, (radius, centre)) in rollover_feet.iter().zip(&rockers) {
        t.push_str(&format!(
            "\n[[rollover.foot]]\nsegment = {}\nrocker = {{ radius = {}, centre = {} }}\n",
            quoted(leaf),
            num(*radius),
            v3(*centre)
        ));
    }
    t.push_str(&floating);
    let [right, left] = [rollover_feet[0], rollover_feet[1]].map(quoted);
    for (side, stance, other) in [("right", &right, &left), ("left", &left, &right)] {
        t.push_str(&format!(
            "\n[[phase]]\nname = \"{side}_double_stance\"\nkind = \"double_stance\"\n\
             stance = {stance}\nsupport = [{stance}, {other}]\nheel_strike = {stance}\n\
             \n[[phase]]\nname = \"{side}_single_stance\"\nkind = \"single_stance\"\n\
             stance = {stance}\nsupport = [{stance}]\n"
        ));
    }
    Ok(Imported {
        toml: t,
        skipped: skipped_note(&skipped),
    })
}

/// The note naming what was left out (empty if nothing).
fn skipped_note(skipped: &[String]) -> String {
    if skipped.is_empty() {
        String::new()
    } else {
        format!(
            "left out (no meaning for inverse dynamics): {}",
            skipped.join(", ")
        )
    }
}

/// Each foot's rocker (radius, centre in its rollover leaf's frame), from the model of
/// `floating_only` in its default pose (every coordinate zero; OpenSim's ground frame, Y up):
/// the contact at foot angle 0 under the foot's centre of mass at the sole's height (the lowest
/// origin of the foot's segments), the radius 0.3 times the leg length (the height above the
/// sole of the origin of the leg's first segment, the hip joint centre). `None` if the model
/// does not load or the leg has no length.
fn stance_rockers(floating_only: &str, feet: &[String], leaves: &[&str]) -> Option<Vec<(f64, V3)>> {
    use crate::dynamics::reference::Reference;
    let model = crate::load_spec("<import>", floating_only).ok()?;
    let up = 1;
    let zeros = vec![0.0; model.dofs.len()];
    let mut reference = Reference::new(&model);
    let ws = reference.kinematics(0, &zeros, &zeros).ok()?;
    let mut rockers = Vec::new();
    for (foot, leaf) in feet.iter().zip(leaves) {
        let f = model.segment_id(foot)?;
        let l = model.segment_id(leaf)?;
        // The foot's segments: it and everything below it.
        let mut below = vec![f];
        let mut k = 0;
        while k < below.len() {
            below.extend(model.segments[below[k]].children.iter().copied());
            k += 1;
        }
        let sole = below
            .iter()
            .map(|&b| ws.motion[b].position[up])
            .fold(f64::INFINITY, f64::min);
        let mut hip = f;
        while let Some(p) = model.segments[hip].parent {
            if model.segments[p].parent.is_none() {
                break;
            }
            hip = p;
        }
        let leg = ws.motion[hip].position[up] - sole;
        if leg.is_nan() || leg <= 0.0 || hip == f {
            return None;
        }
        let m = &ws.motion[f];
        let com = model.segments[f].com.map(|c| c.nominal(&model));
        let com = m.position + m.rotation * nalgebra::Vector3::from(com);
        let radius = 0.3 * leg;
        let mut centre = com;
        centre[up] = sole + radius;
        let ml = &ws.motion[l];
        let c = ml.rotation.transpose() * (centre - ml.position);
        rockers.push((radius, [c[0], c[1], c[2]]));
    }
    Some(rockers)
}

/// Whether the principal moments of `i` satisfy the triangle inequality (with the
/// validator's tolerance). The principal moments come from the characteristic polynomial.
fn triangle_inequality(i: &M3) -> bool {
    let m = nalgebra::Matrix3::from_fn(|r, c| i[r][c]);
    let mut e: Vec<f64> = nalgebra::SymmetricEigen::new(m)
        .eigenvalues
        .iter()
        .copied()
        .collect();
    e.sort_by(f64::total_cmp);
    e[2] <= (e[0] + e[1]) * (1.0 + 1e-9)
}

/// The model's name as an identifier.
fn spec_name(name: &str) -> String {
    let mut s: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "model_");
    }
    s
}
