//! Simplification as each node is built: a few small rewrite passes, tried in order. Every
//! rewrite gives the same f64 result as the unsimplified expression for finite operands (up to
//! the sign of a zero), so generated code agrees with the reference to rounding.
//!
//! * [`fold_constants`]: an operation on constants is the constant;
//! * [`identities`]: `x + 0`, `x * 1`, `x * 0`, `x * -1`, `0 / x`, ...;
//! * [`cancellation`]: `x - x`, `x + -x`;
//! * [`negations`]: negations move outwards and cancel (`--x`, `a + -b = a - b`,
//!   `-a * -b = a * b`, a negative constant factor becomes a negation), so that `c x` and `-c x`
//!   share `c x`;
//! * [`canonical_order`]: the operands of `+` and `*` in id order, so `a + b` and `b + a` are
//!   one node.

use super::graph::{BinOp, Graph, Id, Node, UnOp};
use crate::dynamics::MIN_LOAD_FOR_COP;

pub fn binary(g: &mut Graph, op: BinOp, a: Id, b: Id) -> Id {
    if let Some(id) = fold_constants(g, op, a, b) {
        return id;
    }
    if let Some(id) = identities(g, op, a, b) {
        return id;
    }
    if let Some(id) = cancellation(g, op, a, b) {
        return id;
    }
    if let Some(id) = negations(g, op, a, b) {
        return id;
    }
    let (a, b) = canonical_order(op, a, b);
    g.intern(match op {
        BinOp::Add => Node::Add(a, b),
        BinOp::Sub => Node::Sub(a, b),
        BinOp::Mul => Node::Mul(a, b),
        BinOp::Div => Node::Div(a, b),
        BinOp::DivIfLoaded => Node::DivIfLoaded(a, b),
    })
}

pub fn unary(g: &mut Graph, op: UnOp, a: Id) -> Id {
    if let Some(x) = g.as_const(a) {
        let y = match op {
            UnOp::Neg => -x,
            UnOp::Sin => x.sin(),
            UnOp::Cos => x.cos(),
        };
        return g.constant(y);
    }
    match (op, g.node(a)) {
        (UnOp::Neg, Node::Neg(x)) => x,
        (UnOp::Neg, Node::Sub(x, y)) => binary(g, BinOp::Sub, y, x),
        (UnOp::Neg, _) => g.intern(Node::Neg(a)),
        (UnOp::Sin, _) => g.intern(Node::Sin(a)),
        (UnOp::Cos, _) => g.intern(Node::Cos(a)),
    }
}

fn neg(g: &mut Graph, a: Id) -> Id {
    unary(g, UnOp::Neg, a)
}

/// An operation on two constants is a constant (unless the result is not finite, which is left
/// to run time rather than written into code).
pub fn fold_constants(g: &mut Graph, op: BinOp, a: Id, b: Id) -> Option<Id> {
    let (x, y) = (g.as_const(a)?, g.as_const(b)?);
    let z = match op {
        BinOp::Add => x + y,
        BinOp::Sub => x - y,
        BinOp::Mul => x * y,
        BinOp::Div => x / y,
        BinOp::DivIfLoaded => {
            if y.abs() > MIN_LOAD_FOR_COP {
                x / y
            } else {
                0.0
            }
        }
    };
    z.is_finite().then(|| g.constant(z))
}

/// Additive and multiplicative units and zeros.
pub fn identities(g: &mut Graph, op: BinOp, a: Id, b: Id) -> Option<Id> {
    let (ca, cb) = (g.as_const(a), g.as_const(b));
    match op {
        BinOp::Add if ca == Some(0.0) => Some(b),
        BinOp::Add | BinOp::Sub if cb == Some(0.0) => Some(a),
        BinOp::Sub if ca == Some(0.0) => Some(neg(g, b)),
        BinOp::Mul if ca == Some(0.0) || cb == Some(0.0) => Some(g.constant(0.0)),
        BinOp::Mul if ca == Some(1.0) => Some(b),
        BinOp::Mul | BinOp::Div if cb == Some(1.0) => Some(a),
        BinOp::Mul if ca == Some(-1.0) => Some(neg(g, b)),
        BinOp::Mul | BinOp::Div if cb == Some(-1.0) => Some(neg(g, a)),
        BinOp::Div | BinOp::DivIfLoaded if ca == Some(0.0) => Some(g.constant(0.0)),
        _ => None,
    }
}

/// A term less itself, or plus its negation, is zero.
pub fn cancellation(g: &mut Graph, op: BinOp, a: Id, b: Id) -> Option<Id> {
    match op {
        BinOp::Sub if a == b => Some(g.constant(0.0)),
        BinOp::Add if g.node(b) == Node::Neg(a) || g.node(a) == Node::Neg(b) => {
            Some(g.constant(0.0))
        }
        _ => None,
    }
}

/// Negations move outwards and cancel; a negative constant factor becomes a negation.
pub fn negations(g: &mut Graph, op: BinOp, a: Id, b: Id) -> Option<Id> {
    let (na, nb) = (g.node(a), g.node(b));
    let negated = |n: Node| match n {
        Node::Neg(x) => Some(x),
        _ => None,
    };
    let negative_const = |g: &Graph, id: Id| g.as_const(id).filter(|c| *c < 0.0);
    match op {
        BinOp::Add => {
            if let Some(y) = negated(nb) {
                return Some(binary(g, BinOp::Sub, a, y));
            }
            negated(na).map(|x| binary(g, BinOp::Sub, b, x))
        }
        BinOp::Sub => {
            if let Some(y) = negated(nb) {
                return Some(binary(g, BinOp::Add, a, y));
            }
            let x = negated(na)?;
            let sum = binary(g, BinOp::Add, x, b);
            Some(neg(g, sum))
        }
        BinOp::Mul | BinOp::Div => {
            let (x, y) = (negated(na), negated(nb));
            if let (Some(x), Some(y)) = (x, y) {
                return Some(binary(g, op, x, y));
            }
            if let Some(x) = x {
                let p = binary(g, op, x, b);
                return Some(neg(g, p));
            }
            if let Some(y) = y {
                let p = binary(g, op, a, y);
                return Some(neg(g, p));
            }
            if op == BinOp::Mul {
                if let Some(c) = negative_const(g, a) {
                    let pc = g.constant(-c);
                    let p = binary(g, op, pc, b);
                    return Some(neg(g, p));
                }
                if let Some(c) = negative_const(g, b) {
                    let pc = g.constant(-c);
                    let p = binary(g, op, a, pc);
                    return Some(neg(g, p));
                }
            }
            None
        }
        BinOp::DivIfLoaded => None,
    }
}

/// Commutative operands in id order.
pub fn canonical_order(op: BinOp, a: Id, b: Id) -> (Id, Id) {
    match op {
        BinOp::Add | BinOp::Mul if b < a => (b, a),
        _ => (a, b),
    }
}

#[cfg(test)]
mod tests {
    use super::super::eval::evaluate;
    use super::*;

    fn setup() -> (Graph, Id, Id) {
        let mut g = Graph::new();
        let x = g.input(0);
        let y = g.input(1);
        (g, x, y)
    }

    #[test]
    fn constants_fold_but_not_into_infinities() {
        let (mut g, _, _) = setup();
        let (two, three, zero) = (g.constant(2.0), g.constant(3.0), g.constant(0.0));
        let six = g.binary(BinOp::Mul, two, three);
        assert_eq!(g.as_const(six), Some(6.0));
        let s = g.unary(UnOp::Sin, two);
        assert_eq!(g.as_const(s), Some(2f64.sin()));
        let inf = g.binary(BinOp::Div, two, zero);
        assert_eq!(g.as_const(inf), None);
        let cop = g.binary(BinOp::DivIfLoaded, two, zero);
        assert_eq!(g.as_const(cop), Some(0.0));
    }

    #[test]
    fn units_and_zeros_vanish() {
        let (mut g, x, _) = setup();
        let (zero, one, m1) = (g.constant(0.0), g.constant(1.0), g.constant(-1.0));
        assert_eq!(g.binary(BinOp::Add, zero, x), x);
        assert_eq!(g.binary(BinOp::Sub, x, zero), x);
        assert_eq!(g.binary(BinOp::Mul, one, x), x);
        assert_eq!(g.binary(BinOp::Div, x, one), x);
        assert_eq!(g.binary(BinOp::Mul, x, zero), zero);
        assert_eq!(
            {
                let id = g.binary(BinOp::Mul, m1, x);
                g.node(id)
            },
            Node::Neg(x)
        );
        assert_eq!(
            {
                let id = g.binary(BinOp::Sub, zero, x);
                g.node(id)
            },
            Node::Neg(x)
        );
        assert_eq!(g.binary(BinOp::DivIfLoaded, zero, x), zero);
    }

    #[test]
    fn terms_cancel() {
        let (mut g, x, _) = setup();
        let zero = g.constant(0.0);
        assert_eq!(g.binary(BinOp::Sub, x, x), zero);
        let nx = g.unary(UnOp::Neg, x);
        assert_eq!(g.binary(BinOp::Add, nx, x), zero);
    }

    #[test]
    fn negations_move_out_and_cancel() {
        let (mut g, x, y) = setup();
        let (nx, ny) = (g.unary(UnOp::Neg, x), g.unary(UnOp::Neg, y));
        assert_eq!(g.unary(UnOp::Neg, nx), x);
        assert_eq!(
            {
                let id = g.binary(BinOp::Add, x, ny);
                g.node(id)
            },
            Node::Sub(x, y)
        );
        assert_eq!(
            {
                let id = g.binary(BinOp::Sub, x, ny);
                g.node(id)
            },
            Node::Add(x, y)
        );
        let xy = g.binary(BinOp::Mul, x, y);
        assert_eq!(g.binary(BinOp::Mul, nx, ny), xy);
        assert_eq!(
            {
                let id = g.binary(BinOp::Mul, nx, y);
                g.node(id)
            },
            Node::Neg(xy)
        );
        let d = g.binary(BinOp::Sub, x, y);
        assert_eq!(
            {
                let id = g.unary(UnOp::Neg, d);
                g.node(id)
            },
            Node::Sub(y, x)
        );
        // A negative factor: -2 x is -(2 x), sharing 2 x.
        let (two, m2) = (g.constant(2.0), g.constant(-2.0));
        let tx = g.binary(BinOp::Mul, two, x);
        assert_eq!(
            {
                let id = g.binary(BinOp::Mul, m2, x);
                g.node(id)
            },
            Node::Neg(tx)
        );
    }

    #[test]
    fn commutative_operands_are_ordered() {
        let (mut g, x, y) = setup();
        assert_eq!(g.binary(BinOp::Add, x, y), g.binary(BinOp::Add, y, x));
        assert_eq!(g.binary(BinOp::Mul, y, x), g.binary(BinOp::Mul, x, y));
        assert_ne!(g.binary(BinOp::Sub, x, y), g.binary(BinOp::Sub, y, x));
    }

    /// Every rewrite keeps the value: random expressions over random inputs, built once with the
    /// graph and once directly in f64.
    #[test]
    fn rewrites_keep_the_value() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for _ in 0..200 {
            let mut g = Graph::new();
            let inputs: Vec<f64> = (0..4)
                .map(|_| (rand() % 2000) as f64 / 500.0 - 2.0)
                .collect();
            let mut pool: Vec<(Id, f64)> =
                (0..4).map(|k| (g.input(k), inputs[k as usize])).collect();
            for c in [0.0, 1.0, -1.0, 2.5, -0.5] {
                pool.push((g.constant(c), c));
            }
            for _ in 0..60 {
                let (a, va) = pool[(rand() % pool.len() as u64) as usize];
                let (b, vb) = pool[(rand() % pool.len() as u64) as usize];
                let (id, v) = match rand() % 6 {
                    0 => (g.binary(BinOp::Add, a, b), va + vb),
                    1 => (g.binary(BinOp::Sub, a, b), va - vb),
                    2 => (g.binary(BinOp::Mul, a, b), va * vb),
                    3 => (g.unary(UnOp::Neg, a), -va),
                    4 => (g.unary(UnOp::Sin, a), crate::trig::sin_cos(va).0),
                    _ => (g.unary(UnOp::Cos, a), crate::trig::sin_cos(va).1),
                };
                pool.push((id, v));
            }
            let values = evaluate(&g, &inputs);
            for (id, v) in pool {
                let got = values[id.index()];
                assert!(
                    got == v || (got - v).abs() <= 1e-15 * v.abs().max(1.0),
                    "{got} vs {v}"
                );
            }
        }
    }
}
