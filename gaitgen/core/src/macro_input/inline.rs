//! Reading a [`Spec`] from the inline form of `gait_model!`: the skeleton written as Rust-like
//! tokens instead of a TOML file.
//!
//! ```text
//! name: salehi2017,
//! gravity: [0.0, 0.0, -9.81],
//! body: { mass: 75.0, height: 1.75 },
//!
//! segment pelvis { mass: 8.3775, com: [0.0, 0.0, -0.0896], inertia: [0.0546, 0.068, 0.0619] }
//! segment right_thigh: pelvis {
//!     mass: 10.62,
//!     com: [0.0, 0.0, -0.18],
//!     inertia: [[0.21, 0.0, 0.0], [0.0, 0.21, 0.0], [0.0, 0.0, 0.04]],
//!     joint right_hip: XYZ at [0.089, 0.0, -0.146] (right_hip_x, right_hip_y, right_hip_z),
//! }
//! rollover rollover {
//!     right_foot: rocker { radius: 0.279, centre: [0.0, 0.067, 0.21] },
//!     left_foot: polynomial { x: [-0.02], y: [-0.03, -0.2, 0.05], z: [0.08, 0.01, 0.1] },
//! }
//! phase right_double_stance: double_stance on right_foot, support [right_foot, left_foot], heel_strike right_foot;
//! phase right_single_stance: single_stance on right_foot, support [right_foot];
//!
//! // Optionally: a free six-DOF joint from the ground to the root, and a phase rooted at it
//! // whose measured loads act on the listed segments.
//! floating_base ground_pelvis {
//!     translations: [pelvis_tx, pelvis_ty, pelvis_tz],
//!     axes: XYZ,
//!     rotations: [pelvis_tilt, pelvis_list, pelvis_rotation],
//! }
//! phase floating: floating, loads [right_foot, left_foot];
//! ```
//!
//! A general joint (OpenSim's; the TOML form's `[segment.joint]` with `frame`, `child_frame`
//! and `[[segment.joint.step]]`s) is written with braces instead of `: AXES at ..`, its steps
//! as `step { .. }` entries in order, with the TOML keys:
//!
//! ```text
//! triangle_inequality: false,        // optional, as in the TOML form
//! ground_frame: opensim,             // optional, as in the TOML form
//!
//! segment shank: thigh {
//!     mass: 3.2, com: [0.0, -0.18, 0.0], inertia: [0.05, 0.01, 0.05],
//!     joint knee {
//!         dofs: [knee_angle],                                          // may be []
//!         frame: { origin: [0.0, -0.4, 0.0], orientation: [0.0, 0.0, 0.05] },  // optional
//!         child_frame: { origin: [0.0, 0.0, 0.0] },                        // optional
//!         step { translate: [1.0, 0.0, 0.0], dof: knee_angle, spline: { x: [-2.0, 0.0, 0.2], y: [0.0, 0.001, 0.002] } },
//!         step { translate: [0.0, 1.0, 0.0], dof: knee_angle, polynomial: [-0.4, 0.01], scale: 1.05 },
//!         step { rotate: [0.0, 0.0, 1.0], dof: knee_angle },              // the identity
//!         step { rotate: [1.0, 0.0, 0.0], value: 0.15 },                  // a constant
//!         // step { rotate: [..], dof: .., linear: [slope, intercept] },
//!     },
//! }
//! ```
//!
//! Only the syntax is checked here; what the skeleton means (known parents, axis letters,
//! positive masses, ...) is checked by [`crate::model::Model::from_spec`] like for the TOML
//! form. The spans of the spec index a table of token spans, so that the caller can put each
//! validation error under the token it is about.
//!
//! Syntax errors are collected: a bad entry is reported and skipped up to the next `,` (or the
//! next item), and reading goes on, so one compilation shows every syntax error.

use proc_macro2::{Span as TokenSpan, TokenStream, TokenTree};
use syn::ext::IdentExt;
use syn::parse::{End, ParseStream, Parser};
use syn::{
    Error, Ident, LitBool, LitFloat, LitInt, Result, Token, braced, bracketed, parenthesized, token,
};

use crate::diagnostics::Span;
use crate::spec::{
    AnkleProfileSpec, BodySpec, CopRule, FloatingBaseSpec, FootRolloverSpec, FrameSpec,
    FunctionSpec, GeneralJointSpec, GroundFrame, InertiaSpec, JointSpec, PhaseFunction, PhaseKind,
    PhaseSpec, RolloverSpec, SegmentSpec, Spanned, Spec, StepKindSpec, StepSpec, Vec3,
};

mod kw {
    syn::custom_keyword!(name);
    syn::custom_keyword!(gravity);
    syn::custom_keyword!(body);
    syn::custom_keyword!(triangle_inequality);
    syn::custom_keyword!(ground_frame);
    syn::custom_keyword!(cop);
    syn::custom_keyword!(segment);
    syn::custom_keyword!(rollover);
    syn::custom_keyword!(phase);
    syn::custom_keyword!(joint);
    syn::custom_keyword!(at);
    syn::custom_keyword!(rocker);
    syn::custom_keyword!(polynomial);
    syn::custom_keyword!(single_stance);
    syn::custom_keyword!(double_stance);
    syn::custom_keyword!(on);
    syn::custom_keyword!(support);
    syn::custom_keyword!(heel_strike);
    syn::custom_keyword!(floating_base);
    syn::custom_keyword!(floating);
    syn::custom_keyword!(loads);
    syn::custom_keyword!(generate);
    syn::custom_keyword!(step);
}

/// Reads the inline form of a skeleton. Returns the spec and a span table: every `Span` in the
/// spec is `Span { start: i, end: i + 1 }` where `i` indexes `spans`, the proc-macro span of the
/// token(s) that value came from; errors are reported at those tokens by the caller.
///
/// Every syntax error found is returned, combined into one [`syn::Error`]; the spec itself is
/// not validated (see [`crate::model::Model::from_spec`]).
pub fn parse_inline(input: TokenStream) -> Result<(Spec, Vec<TokenSpan>)> {
    let whole = whole_span(&input);
    let mut cx = Cx::default();
    let spec = (|stream: ParseStream<'_>| document(&mut cx, stream, whole)).parse2(input)?;
    match cx.errors {
        Some(e) => Err(e),
        None => Ok((spec, cx.spans)),
    }
}

/// The span of the whole input: from its first to its last token where spans can be joined,
/// else the macro call's.
fn whole_span(input: &TokenStream) -> TokenSpan {
    let mut tokens = input.clone().into_iter();
    let Some(first) = tokens.next() else {
        return TokenSpan::call_site();
    };
    let last = tokens.last().unwrap_or_else(|| first.clone());
    first
        .span()
        .join(last.span())
        .unwrap_or_else(TokenSpan::call_site)
}

/// `a` to `b` where the compiler can join spans, else `a`.
fn join(a: TokenSpan, b: TokenSpan) -> TokenSpan {
    a.join(b).unwrap_or(a)
}

/// The reading state: the span table and the syntax errors found so far.
#[derive(Default)]
struct Cx {
    spans: Vec<TokenSpan>,
    errors: Option<Error>,
}

impl Cx {
    /// Enters a token span in the table; the spec refers to it by the returned index span.
    fn span(&mut self, span: TokenSpan) -> Span {
        let i = self.spans.len();
        self.spans.push(span);
        Span::new(i, i + 1)
    }

    fn ident(&mut self, ident: &Ident) -> Spanned<String> {
        Spanned::new(ident.to_string(), self.span(ident.span()))
    }

    fn error(&mut self, e: Error) {
        match &mut self.errors {
            Some(all) => all.combine(e),
            None => self.errors = Some(e),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Recovery: where reading goes on after an error.

/// Whether the stream is at an item's keyword: `segment`, `rollover`, `floating_base`, `phase`.
fn at_item_keyword(input: ParseStream<'_>) -> bool {
    input.peek(kw::segment)
        || input.peek(kw::rollover)
        || input.peek(kw::floating_base)
        || input.peek(kw::phase)
}

/// Whether the stream is at the start of an item: `segment NAME`, `rollover NAME`,
/// `floating_base NAME`, `phase NAME`.
fn at_item(input: ParseStream<'_>) -> bool {
    at_item_keyword(input) && input.peek2(Ident::peek_any)
}

/// Skips token trees until `stop` holds or the stream ends; consumes nothing at a stop.
fn skip_until(input: ParseStream<'_>, stop: impl Fn(ParseStream<'_>) -> bool) {
    while !input.is_empty() && !stop(input) {
        if input.parse::<TokenTree>().is_err() {
            break;
        }
    }
}

/// Skips past the next `,` at this level (or to the end, or to the next item).
fn skip_past_comma(input: ParseStream<'_>) {
    skip_until(input, |s| s.peek(Token![,]) || at_item(s));
    let _ = input.parse::<Option<Token![,]>>();
}

/// Reads a `,`-separated list of entries up to the end of `input` (a group's content), going on
/// after each bad entry. A missing `,` is reported; reading goes on at the next entry if one
/// seems to start there.
fn entries(
    cx: &mut Cx,
    input: ParseStream<'_>,
    mut entry: impl FnMut(&mut Cx, ParseStream<'_>) -> Result<()>,
) {
    while !input.is_empty() {
        match entry(cx, input) {
            Ok(()) => {
                if input.is_empty() {
                    break;
                }
                let lookahead = input.lookahead1();
                if lookahead.peek(Token![,]) {
                    let _ = input.parse::<Token![,]>();
                } else {
                    cx.error(lookahead.error());
                    if !input.peek(Ident::peek_any) {
                        skip_past_comma(input);
                    }
                }
            }
            Err(e) => {
                cx.error(e);
                skip_past_comma(input);
            }
        }
    }
}

/// A value read once: a second one is an error at its key.
fn set_once<T>(cx: &mut Cx, slot: &mut Option<T>, value: T, key: &Ident, what: &str) {
    if slot.is_some() {
        cx.error(Error::new(
            key.span(),
            format!("duplicate `{key}` in {what}; give it once"),
        ));
    } else {
        *slot = Some(value);
    }
}

fn unknown_key(key: &Ident, what: &str, known: &[&str]) -> Error {
    Error::new(
        key.span(),
        format!(
            "unknown key `{key}` in {what}; the keys are {}",
            known.join(", ")
        ),
    )
}

fn missing(span: TokenSpan, what: &str, key: &str, hint: &str) -> Error {
    Error::new(span, format!("{what} has no `{key}`; {hint}"))
}

/// The entries of one item (a segment, the body, a foot's profile): for messages, and which
/// keys were written, so that a key whose value was wrong (and reported) is not also missing.
struct Fields {
    /// Where errors about the whole item go: its name.
    at: TokenSpan,
    /// The item in messages: "segment `thigh`".
    what: String,
    seen: Vec<String>,
}

impl Fields {
    fn new(at: TokenSpan, what: String) -> Fields {
        Fields {
            at,
            what,
            seen: Vec::new(),
        }
    }

    /// Reads the item's key of an entry and remembers it.
    fn key(&mut self, input: ParseStream<'_>) -> Result<Ident> {
        let k = key(input)?;
        self.seen.push(k.to_string());
        Ok(k)
    }

    /// A required value; when absent and not written at all, reported at the item.
    fn required<T>(
        &self,
        cx: &mut Cx,
        value: Option<T>,
        key: &str,
        hint: &str,
        fallback: impl FnOnce() -> T,
    ) -> T {
        value.unwrap_or_else(|| {
            if !self.seen.iter().any(|s| s == key) {
                cx.error(missing(self.at, &self.what, key, hint));
            }
            fallback()
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Values.

/// A number: a float or integer literal with an optional leading `-`, and its span.
fn number_token(input: ParseStream<'_>) -> Result<(f64, TokenSpan)> {
    let minus: Option<Token![-]> = input.parse()?;
    let (x, span) = if input.peek(LitFloat) {
        let lit: LitFloat = input.parse()?;
        no_suffix(lit.suffix(), lit.span())?;
        (lit.base10_parse::<f64>()?, lit.span())
    } else if input.peek(LitInt) {
        let lit: LitInt = input.parse()?;
        no_suffix(lit.suffix(), lit.span())?;
        (lit.base10_parse::<f64>()?, lit.span())
    } else {
        return Err(input.error("expected a number"));
    };
    match minus {
        Some(m) => Ok((-x, join(m.span, span))),
        None => Ok((x, span)),
    }
}

fn no_suffix(suffix: &str, span: TokenSpan) -> Result<()> {
    if suffix.is_empty() {
        Ok(())
    } else {
        Err(Error::new(
            span,
            format!("a number here takes no suffix: remove `{suffix}`"),
        ))
    }
}

fn number(cx: &mut Cx, input: ParseStream<'_>) -> Result<Spanned<f64>> {
    let (x, span) = number_token(input)?;
    Ok(Spanned::new(x, cx.span(span)))
}

/// `[a, b, ...]`: numbers of any count, and the span of the brackets.
fn numbers(input: ParseStream<'_>, expected: &str) -> Result<(Vec<f64>, TokenSpan)> {
    if !input.peek(token::Bracket) {
        return Err(input.error(format!("expected {expected}")));
    }
    let content;
    let brackets = bracketed!(content in input);
    let mut xs = Vec::new();
    while !content.is_empty() {
        xs.push(number_token(&content)?.0);
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok((xs, brackets.span.join()))
}

/// `[x, y, z]`, without its span.
fn vec3_token(input: ParseStream<'_>, key: &str) -> Result<(Vec3, TokenSpan)> {
    let (xs, span) = numbers(input, "`[x, y, z]`")?;
    match <[f64; 3]>::try_from(xs.as_slice()) {
        Ok(v) => Ok((v, span)),
        Err(_) => Err(Error::new(
            span,
            format!(
                "`{key}` must have 3 components, found {}; write it as [x, y, z]",
                xs.len()
            ),
        )),
    }
}

fn vec3(cx: &mut Cx, input: ParseStream<'_>, key: &str) -> Result<Spanned<Vec3>> {
    let (v, span) = vec3_token(input, key)?;
    Ok(Spanned::new(v, cx.span(span)))
}

/// `[a, b, ...]` of any length, for polynomial coefficients.
fn coefficients(cx: &mut Cx, input: ParseStream<'_>) -> Result<Spanned<Vec<f64>>> {
    let (xs, span) = numbers(input, "a list of coefficients `[c0, c1, ...]`")?;
    Ok(Spanned::new(xs, cx.span(span)))
}

/// Principal moments `[Ixx, Iyy, Izz]` or a full matrix `[[..], [..], [..]]`.
fn inertia(cx: &mut Cx, input: ParseStream<'_>) -> Result<Spanned<InertiaSpec>> {
    if !input.peek(token::Bracket) {
        return Err(input.error(
            "expected principal moments `[Ixx, Iyy, Izz]` or a matrix `[[..], [..], [..]]`",
        ));
    }
    let fork = input.fork();
    let content;
    bracketed!(content in fork);
    if !content.peek(token::Bracket) {
        let (v, span) = vec3_token(input, "inertia")?;
        return Ok(Spanned::new(InertiaSpec::Principal(v), cx.span(span)));
    }
    let content;
    let brackets = bracketed!(content in input);
    let mut rows = Vec::new();
    while !content.is_empty() {
        rows.push(vec3_token(&content, "inertia")?.0);
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    let span = brackets.span.join();
    match <[Vec3; 3]>::try_from(rows.as_slice()) {
        Ok(m) => Ok(Spanned::new(InertiaSpec::Full(m), cx.span(span))),
        Err(_) => Err(Error::new(
            span,
            format!(
                "a full `inertia` matrix must have 3 rows, found {}; write [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]] or principal moments [Ixx, Iyy, Izz]",
                rows.len()
            ),
        )),
    }
}

/// A name: any identifier, keywords included (validation judges them).
fn name(cx: &mut Cx, input: ParseStream<'_>, what: &str) -> Result<Spanned<String>> {
    let ident = name_ident(input, what)?;
    Ok(cx.ident(&ident))
}

fn name_ident(input: ParseStream<'_>, what: &str) -> Result<Ident> {
    if !input.peek(Ident::peek_any) {
        return Err(input.error(format!("expected {what}")));
    }
    input.call(Ident::parse_any)
}

/// `NAME, NAME, ...` up to the end of a group's content.
fn name_list(cx: &mut Cx, input: ParseStream<'_>, what: &str) -> Result<Vec<Spanned<String>>> {
    let mut out = Vec::new();
    while !input.is_empty() {
        out.push(name(cx, input, what)?);
        if input.is_empty() {
            break;
        }
        input.parse::<Token![,]>()?;
    }
    Ok(out)
}

/// The key of a `key: value` entry.
fn key(input: ParseStream<'_>) -> Result<Ident> {
    if !input.peek(Ident::peek_any) {
        return Err(input.error("expected a key, as in `key: value`"));
    }
    let key = input.call(Ident::parse_any)?;
    input.parse::<Token![:]>()?;
    Ok(key)
}

// ---------------------------------------------------------------------------------------------
// The document and its items.

const SPEC_KEYS: &[&str] = &[
    "name",
    "gravity",
    "body",
    "triangle_inequality",
    "ground_frame",
];

fn document(cx: &mut Cx, input: ParseStream<'_>, whole: TokenSpan) -> Result<Spec> {
    let mut name = None;
    let mut gravity = None;
    let mut body = None;
    let mut triangle_inequality = None;
    let mut ground_frame = None;
    let mut segments = Vec::new();
    let mut rollover: Option<RolloverSpec> = None;
    let mut floating_base: Option<FloatingBaseSpec> = None;
    let mut phases = Vec::new();
    // A `name:` entry was written, though maybe wrongly (and reported).
    let mut name_written = false;
    while !input.is_empty() {
        if at_item_keyword(input) && !input.peek2(Token![:]) {
            if input.peek(kw::segment) {
                match segment(cx, input) {
                    Ok(s) => segments.push(s),
                    Err(e) => {
                        cx.error(e);
                        skip_until(input, at_item);
                    }
                }
            } else if input.peek(kw::rollover) {
                let keyword_span = input.span();
                match rollover_item(cx, input) {
                    Ok(_) if rollover.is_some() => {
                        cx.error(Error::new(
                            keyword_span,
                            "a second `rollover`; give one `rollover` with a profile per foot",
                        ));
                    }
                    Ok(r) => rollover = Some(r),
                    Err(e) => {
                        cx.error(e);
                        skip_until(input, at_item);
                    }
                }
            } else if input.peek(kw::floating_base) {
                let keyword_span = input.span();
                match floating_base_item(cx, input) {
                    Ok(_) if floating_base.is_some() => {
                        cx.error(Error::new(
                            keyword_span,
                            "a second `floating_base`; a spec has at most one, at its root",
                        ));
                    }
                    Ok(b) => floating_base = Some(b),
                    Err(e) => {
                        cx.error(e);
                        skip_until(input, at_item);
                    }
                }
            } else {
                match phase(cx, input) {
                    Ok(p) => phases.push(p),
                    Err(e) => {
                        cx.error(e);
                        skip_until(input, at_item);
                    }
                }
            }
        } else if input.peek(Ident::peek_any) && input.peek2(Token![:]) {
            name_written |= input.peek(kw::name);
            let entry = header_entry(
                cx,
                input,
                &mut name,
                &mut gravity,
                &mut body,
                &mut triangle_inequality,
                &mut ground_frame,
            );
            if let Err(e) = entry {
                cx.error(e);
                skip_until(input, |s| s.peek(Token![,]) || at_item(s));
                let _ = input.parse::<Option<Token![,]>>();
                continue;
            }
            if input.is_empty() || at_item(input) {
                continue;
            }
            let lookahead = input.lookahead1();
            if lookahead.peek(Token![,]) {
                let _ = input.parse::<Token![,]>();
            } else {
                cx.error(lookahead.error());
                if !input.peek(Ident::peek_any) {
                    skip_until(input, |s| s.peek(Token![,]) || at_item(s));
                    let _ = input.parse::<Option<Token![,]>>();
                }
            }
        } else {
            let lookahead = input.lookahead1();
            lookahead.peek(kw::name);
            lookahead.peek(kw::gravity);
            lookahead.peek(kw::body);
            lookahead.peek(kw::triangle_inequality);
            lookahead.peek(kw::ground_frame);
            lookahead.peek(kw::segment);
            lookahead.peek(kw::rollover);
            lookahead.peek(kw::floating_base);
            lookahead.peek(kw::phase);
            cx.error(lookahead.error());
            // Always moves on: the current token is not an item's start.
            let _ = input.parse::<TokenTree>();
            skip_until(input, at_item);
        }
    }
    let name = match name {
        Some(n) => n,
        None => {
            if !name_written {
                cx.error(Error::new(
                    whole,
                    "the spec has no `name`; start it with `name: my_model,`",
                ));
            }
            Spanned::new("<unnamed>".to_string(), Span::default())
        }
    };
    Ok(Spec {
        name,
        gravity,
        body,
        segments,
        rollover,
        floating_base,
        phases,
        triangle_inequality,
        ground_frame,
        span: cx.span(whole),
        incomplete: false,
    })
}

/// `name: NAME`, `gravity: [x, y, z]`, `body: { mass: .., height: .. }` or
/// `triangle_inequality: false` or `ground_frame: opensim`.
#[allow(clippy::too_many_arguments)]
fn header_entry(
    cx: &mut Cx,
    input: ParseStream<'_>,
    name_slot: &mut Option<Spanned<String>>,
    gravity: &mut Option<Spanned<Vec3>>,
    body_slot: &mut Option<BodySpec>,
    triangle_inequality: &mut Option<Spanned<bool>>,
    ground_frame: &mut Option<Spanned<GroundFrame>>,
) -> Result<()> {
    let key = key(input)?;
    match key.to_string().as_str() {
        "name" => {
            let n = name(cx, input, "the model's name, an identifier")?;
            set_once(cx, name_slot, n, &key, "the spec");
        }
        "gravity" => {
            let g = vec3(cx, input, "gravity")?;
            set_once(cx, gravity, g, &key, "the spec");
        }
        "body" => {
            let b = body(cx, input, &key)?;
            set_once(cx, body_slot, b, &key, "the spec");
        }
        "triangle_inequality" => {
            if !input.peek(LitBool) {
                return Err(input.error(
                    "`triangle_inequality` must be a boolean: `triangle_inequality: false` accepts inertias that break the triangle inequality, as OpenSim does",
                ));
            }
            let b: LitBool = input.parse()?;
            let b = Spanned::new(b.value, cx.span(b.span));
            set_once(cx, triangle_inequality, b, &key, "the spec");
        }
        "ground_frame" => {
            let ident = name_ident(input, "a ground frame, `gaitgen` or `opensim`")?;
            let Some(g) = GroundFrame::parse(&ident.to_string()) else {
                return Err(Error::new(
                    ident.span(),
                    format!("unknown ground frame `{ident}`; {}", GroundFrame::HINT),
                ));
            };
            let g = Spanned::new(g, cx.span(ident.span()));
            set_once(cx, ground_frame, g, &key, "the spec");
        }
        _ => {
            return Err(Error::new(
                key.span(),
                format!(
                    "unknown key `{key}` in the spec; the keys are {}, and the items are segment, rollover, floating_base, phase",
                    SPEC_KEYS.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// `{ mass: 75.0, height: 1.75 }`, after `body:`.
fn body(cx: &mut Cx, input: ParseStream<'_>, key: &Ident) -> Result<BodySpec> {
    if !input.peek(token::Brace) {
        return Err(input.error("expected `{ mass: .., height: .. }`"));
    }
    let content;
    braced!(content in input);
    let (mut mass, mut height) = (None, None);
    let mut fields = Fields::new(key.span(), "`body`".to_string());
    entries(cx, &content, |cx, input| {
        let k = fields.key(input)?;
        match k.to_string().as_str() {
            "mass" => {
                let v = number(cx, input)?;
                set_once(cx, &mut mass, v, &k, &fields.what);
            }
            "height" => {
                let v = number(cx, input)?;
                set_once(cx, &mut height, v, &k, &fields.what);
            }
            _ => return Err(unknown_key(&k, &fields.what, &["mass", "height"])),
        }
        Ok(())
    });
    let span = cx.span(key.span());
    let fallback = || Spanned::new(1.0, span);
    let mass = fields.required(
        cx,
        mass,
        "mass",
        "the body mass in kg that the segment values describe",
        fallback,
    );
    let height = fields.required(
        cx,
        height,
        "height",
        "the body height in m that the segment values describe",
        fallback,
    );
    Ok(BodySpec { mass, height, span })
}

const SEGMENT_KEYS: &[&str] = &["mass", "com", "inertia", "joint"];

/// `segment NAME (: PARENT)? { fields }`.
fn segment(cx: &mut Cx, input: ParseStream<'_>) -> Result<SegmentSpec> {
    input.parse::<kw::segment>()?;
    let ident = name_ident(input, "the segment's name")?;
    let name = cx.ident(&ident);
    let lookahead = input.lookahead1();
    let parent = if lookahead.peek(Token![:]) {
        input.parse::<Token![:]>()?;
        Some(self::name(cx, input, "the parent segment's name")?)
    } else if lookahead.peek(token::Brace) {
        None
    } else {
        return Err(lookahead.error());
    };
    if !input.peek(token::Brace) {
        return Err(input.error(format!("expected `{{` and the fields of segment `{ident}`")));
    }
    let content;
    braced!(content in input);
    let mut fields = Fields::new(ident.span(), format!("segment `{ident}`"));
    let (mut mass, mut com, mut inertia_value, mut joint_value) = (None, None, None, None);
    entries(cx, &content, |cx, input| {
        if input.peek(kw::joint) && !input.peek2(Token![:]) {
            let keyword: Ident = input.call(Ident::parse_any)?;
            fields.seen.push(keyword.to_string());
            let j = joint(cx, input)?;
            set_once(cx, &mut joint_value, j, &keyword, &fields.what);
            return Ok(());
        }
        let k = fields.key(input)?;
        let what = &fields.what;
        match k.to_string().as_str() {
            "mass" => {
                let v = number(cx, input)?;
                set_once(cx, &mut mass, v, &k, what);
            }
            "com" => {
                let v = vec3(cx, input, "com")?;
                set_once(cx, &mut com, v, &k, what);
            }
            "inertia" => {
                let v = inertia(cx, input)?;
                set_once(cx, &mut inertia_value, v, &k, what);
            }
            "joint" => {
                return Err(Error::new(
                    k.span(),
                    "a joint is written without a colon: `joint NAME: AXES at [x, y, z] (dof, ...)`, or a general joint `joint NAME { dofs: [..], step { .. }, .. }`",
                ));
            }
            _ => return Err(unknown_key(&k, what, SEGMENT_KEYS)),
        }
        Ok(())
    });
    let mass = fields.required(
        cx,
        mass,
        "mass",
        "the segment mass in kg: `mass: 7.5`",
        || Spanned::new(1.0, name.span),
    );
    let com = fields.required(
        cx,
        com,
        "com",
        "the centre of mass in the segment frame, in m: `com: [0.0, 0.0, -0.18]`",
        || Spanned::new([0.0; 3], name.span),
    );
    let inertia = fields.required(
        cx,
        inertia_value,
        "inertia",
        "principal moments about the centre of mass in kg m^2, `inertia: [0.1, 0.1, 0.02]`, or a full symmetric 3x3 matrix",
        || Spanned::new(InertiaSpec::Principal([1.0; 3]), name.span),
    );
    Ok(SegmentSpec {
        span: name.span,
        name,
        parent,
        mass,
        com,
        inertia,
        joint: joint_value,
    })
}

/// `NAME: AXES at [x, y, z] (dof, ...)`, or a general joint `NAME { .. }`, after `joint`.
fn joint(cx: &mut Cx, input: ParseStream<'_>) -> Result<JointSpec> {
    let ident = name_ident(input, "the joint's name")?;
    let name = cx.ident(&ident);
    let lookahead = input.lookahead1();
    if !lookahead.peek(Token![:]) {
        if lookahead.peek(token::Brace) {
            return general_joint(cx, input, &ident, name);
        }
        return Err(lookahead.error());
    }
    input.parse::<Token![:]>()?;
    let axes = self::name(cx, input, "the joint's axes, e.g. `XYZ`")?;
    if !input.peek(kw::at) {
        return Err(
            input.error("expected `at` and the joint centre in the parent frame, `at [x, y, z]`")
        );
    }
    input.parse::<kw::at>()?;
    let origin = vec3(cx, input, "origin")?;
    if !input.peek(token::Paren) {
        return Err(
            input.error("expected the DOF names in parentheses, one per axis: `(hip_x, hip_y)`")
        );
    }
    let content;
    let parens = parenthesized!(content in input);
    let dofs = name_list(cx, &content, "a DOF name")?;
    let dofs = Spanned::new(dofs, cx.span(parens.span.join()));
    Ok(JointSpec {
        span: name.span,
        name,
        axes: Some(axes),
        origin,
        dofs: Some(dofs),
        general: None,
    })
}

const GENERAL_JOINT_KEYS: &[&str] = &["dofs", "frame", "child_frame", "step"];

/// A general joint, `NAME { dofs: [..], frame: { .. }, child_frame: { .. }, step { .. }, .. }`
/// after `joint`: the keys of the TOML form's `[segment.joint]` with `[[segment.joint.step]]`s,
/// each step an entry `step { .. }`, in order.
fn general_joint(
    cx: &mut Cx,
    input: ParseStream<'_>,
    ident: &Ident,
    name: Spanned<String>,
) -> Result<JointSpec> {
    let content;
    let braces = braced!(content in input);
    let mut fields = Fields::new(ident.span(), format!("joint `{ident}`"));
    let (mut dofs, mut frame_value, mut child_frame) = (None, None, None);
    let mut steps = Vec::new();
    // The first `step` keyword: the steps' span, as the TOML form's `step` key.
    let mut first_step = None;
    entries(cx, &content, |cx, input| {
        if input.peek(kw::step) && !input.peek2(Token![:]) {
            let keyword: Ident = input.call(Ident::parse_any)?;
            fields.seen.push(keyword.to_string());
            first_step.get_or_insert(keyword.span());
            if let Some(s) = step(cx, input, &keyword, &ident.to_string())? {
                steps.push(s);
            }
            return Ok(());
        }
        let k = fields.key(input)?;
        let what = &fields.what;
        match k.to_string().as_str() {
            "dofs" => {
                let v = bracketed_names(cx, input, "the joint's DOFs", "a DOF name")?;
                set_once(cx, &mut dofs, v, &k, what);
            }
            "frame" => {
                let v = frame(cx, input, &k)?;
                set_once(cx, &mut frame_value, v, &k, what);
            }
            "child_frame" => {
                let v = frame(cx, input, &k)?;
                set_once(cx, &mut child_frame, v, &k, what);
            }
            "step" => {
                return Err(Error::new(
                    k.span(),
                    "a step is written without a colon: `step { rotate: [x, y, z], dof: NAME }`",
                ));
            }
            "axes" | "origin" => {
                return Err(Error::new(
                    k.span(),
                    format!(
                        "`{k}` in general {what}; a general joint places its child by `frame`, \
                         its steps and `child_frame`: remove `axes` and `origin`, or write a \
                         joint about the segment axes as `joint NAME: AXES at [x, y, z] (dof, ...)`"
                    ),
                ));
            }
            _ => return Err(unknown_key(&k, what, GENERAL_JOINT_KEYS)),
        }
        Ok(())
    });
    if dofs.is_none() && !fields.seen.iter().any(|s| s == "dofs") {
        cx.error(missing(
            fields.at,
            &fields.what,
            "dofs",
            "the joint's DOFs, in order: `dofs: [knee_angle]` (`[]` for none)",
        ));
    }
    let steps_span = cx.span(first_step.unwrap_or_else(|| braces.span.join()));
    Ok(JointSpec {
        span: name.span,
        origin: Spanned::new([0.0; 3], name.span),
        name,
        axes: None,
        dofs,
        general: Some(GeneralJointSpec {
            frame: frame_value,
            child_frame,
            steps,
            span: steps_span,
        }),
    })
}

/// `{ origin: [x, y, z], orientation: [a, b, c] }` after `frame:` or `child_frame:`; both
/// optional, zero when absent.
fn frame(cx: &mut Cx, input: ParseStream<'_>, keyword: &Ident) -> Result<FrameSpec> {
    if !input.peek(token::Brace) {
        return Err(input.error(format!(
            "expected `{{ origin: [x, y, z], orientation: [a, b, c] }}` after `{keyword}`"
        )));
    }
    let content;
    let braces = braced!(content in input);
    let span = cx.span(braces.span.join());
    let what = format!("`{keyword}`");
    let (mut origin, mut orientation) = (None, None);
    entries(cx, &content, |cx, input| {
        let k = key(input)?;
        match k.to_string().as_str() {
            "origin" => {
                let v = vec3(cx, input, "origin")?;
                set_once(cx, &mut origin, v, &k, &what);
            }
            "orientation" => {
                let v = vec3(cx, input, "orientation")?;
                set_once(cx, &mut orientation, v, &k, &what);
            }
            _ => return Err(unknown_key(&k, &what, &["origin", "orientation"])),
        }
        Ok(())
    });
    let zero = || Spanned::new([0.0; 3], span);
    Ok(FrameSpec {
        origin: origin.unwrap_or_else(zero),
        orientation: orientation.unwrap_or_else(zero),
        span,
    })
}

const STEP_KEYS: &[&str] = &[
    "rotate",
    "translate",
    "dof",
    "value",
    "linear",
    "polynomial",
    "spline",
    "scale",
];

/// `{ rotate: [x, y, z] or translate: [x, y, z], dof: NAME, linear: [..] or polynomial: [..]
/// or spline: { x: [..], y: [..] }, scale: .. }` or `{ rotate: [..], value: .. }`, after
/// `step`: the keys of the TOML form's `[[segment.joint.step]]`. `None` (reported) when it
/// neither rotates nor translates, or does both.
fn step(
    cx: &mut Cx,
    input: ParseStream<'_>,
    keyword: &Ident,
    joint: &str,
) -> Result<Option<StepSpec>> {
    if !input.peek(token::Brace) {
        return Err(input.error(
            "expected `{` and the fields of the step: `step { rotate: [x, y, z], dof: NAME }`",
        ));
    }
    let content;
    braced!(content in input);
    let mut fields = Fields::new(keyword.span(), format!("a step of joint `{joint}`"));
    let (mut rotate, mut translate) = (None, None);
    let (mut dof, mut value, mut scale) = (None, None, None);
    let mut function: Option<Spanned<FunctionSpec>> = None;
    entries(cx, &content, |cx, input| {
        let k = fields.key(input)?;
        let what = &fields.what;
        match k.to_string().as_str() {
            "rotate" => {
                let v = vec3(cx, input, "rotate")?;
                set_once(cx, &mut rotate, (v, k.span()), &k, what);
            }
            "translate" => {
                let v = vec3(cx, input, "translate")?;
                set_once(cx, &mut translate, (v, k.span()), &k, what);
            }
            "dof" => {
                let v = name(cx, input, "the name of the DOF the step moves by")?;
                set_once(cx, &mut dof, v, &k, what);
            }
            "value" => {
                let v = number(cx, input)?;
                set_once(cx, &mut value, v, &k, what);
            }
            "scale" => {
                let v = number(cx, input)?;
                set_once(cx, &mut scale, v, &k, what);
            }
            f @ ("linear" | "polynomial" | "spline") => {
                let v = match f {
                    "linear" => {
                        let (xs, span) = numbers(input, "`[slope, intercept]`")?;
                        Spanned::new(FunctionSpec::Linear(xs), cx.span(span))
                    }
                    "polynomial" => {
                        let (xs, span) = numbers(input, "a list of coefficients `[c0, c1, ...]`")?;
                        Spanned::new(FunctionSpec::Polynomial(xs), cx.span(span))
                    }
                    _ => spline(cx, input, &k)?,
                };
                if function.is_some() {
                    cx.error(Error::new(
                        k.span(),
                        format!(
                            "{what} has two functions; give one of `linear`, `polynomial`, `spline`"
                        ),
                    ));
                } else {
                    function = Some(v);
                }
            }
            _ => return Err(unknown_key(&k, what, STEP_KEYS)),
        }
        Ok(())
    });
    let (kind, axis) = match (rotate, translate) {
        (Some((axis, _)), None) => (StepKindSpec::Rotate, axis),
        (None, Some((axis, _))) => (StepKindSpec::Translate, axis),
        (Some(_), Some((_, key))) => {
            cx.error(Error::new(
                key,
                format!(
                    "{} both rotates and translates; one step is one rotation or one \
                     translation: split it in two",
                    fields.what
                ),
            ));
            return Ok(None);
        }
        (None, None) => {
            if !fields
                .seen
                .iter()
                .any(|s| s == "rotate" || s == "translate")
            {
                cx.error(missing(
                    fields.at,
                    &fields.what,
                    "rotate",
                    "a step is `rotate: [x, y, z]` (an axis) or `translate: [x, y, z]`",
                ));
            }
            return Ok(None);
        }
    };
    Ok(Some(StepSpec {
        kind,
        axis,
        dof,
        value,
        function,
        scale,
        span: cx.span(keyword.span()),
    }))
}

/// `{ x: [..], y: [..] }` after `spline:`: the knots and values of OpenSim's `SimmSpline`.
fn spline(cx: &mut Cx, input: ParseStream<'_>, key: &Ident) -> Result<Spanned<FunctionSpec>> {
    if !input.peek(token::Brace) {
        return Err(input.error(
            "expected the spline's knots and values in braces: `spline: { x: [..], y: [..] }`",
        ));
    }
    let content;
    let braces = braced!(content in input);
    let span = cx.span(braces.span.join());
    let mut fields = Fields::new(key.span(), "`spline`".to_string());
    let (mut x, mut y) = (None, None);
    entries(cx, &content, |cx, input| {
        let k = fields.key(input)?;
        let what = &fields.what;
        match k.to_string().as_str() {
            "x" => {
                let v = coefficients(cx, input)?;
                set_once(cx, &mut x, v, &k, what);
            }
            "y" => {
                let v = coefficients(cx, input)?;
                set_once(cx, &mut y, v, &k, what);
            }
            _ => return Err(unknown_key(&k, what, &["x", "y"])),
        }
        Ok(())
    });
    let hint = "a spline has knots `x` and values `y`, as many of each";
    let x = fields.required(cx, x, "x", hint, || Spanned::new(Vec::new(), span));
    let y = fields.required(cx, y, "y", hint, || Spanned::new(Vec::new(), span));
    Ok(Spanned::new(FunctionSpec::Spline { x, y }, span))
}

const FLOATING_BASE_KEYS: &[&str] = &["translations", "axes", "rotations"];

/// `floating_base NAME { translations: [..], axes: XYZ, rotations: [..] }`: the keys of the
/// TOML form's `[floating_base]`.
fn floating_base_item(cx: &mut Cx, input: ParseStream<'_>) -> Result<FloatingBaseSpec> {
    input.parse::<kw::floating_base>()?;
    let ident = name_ident(input, "the floating base's name, e.g. `ground_pelvis`")?;
    let name = cx.ident(&ident);
    if !input.peek(token::Brace) {
        return Err(input.error(format!(
            "expected `{{` and the fields of floating base `{ident}`: \
             `{{ translations: [..], axes: XYZ, rotations: [..] }}`"
        )));
    }
    let content;
    braced!(content in input);
    let mut fields = Fields::new(ident.span(), format!("floating base `{ident}`"));
    let (mut translations, mut axes, mut rotations) = (None, None, None);
    entries(cx, &content, |cx, input| {
        let k = fields.key(input)?;
        let what = &fields.what;
        match k.to_string().as_str() {
            "translations" => {
                let v = bracketed_names(cx, input, "the translation DOFs", "a DOF name")?;
                set_once(cx, &mut translations, v, &k, what);
            }
            "axes" => {
                let v = self::name(cx, input, "the rotation axes, e.g. `XYZ`")?;
                set_once(cx, &mut axes, v, &k, what);
            }
            "rotations" => {
                let v = bracketed_names(cx, input, "the rotation DOFs", "a DOF name")?;
                set_once(cx, &mut rotations, v, &k, what);
            }
            _ => return Err(unknown_key(&k, what, FLOATING_BASE_KEYS)),
        }
        Ok(())
    });
    // Reported when missing, as in the TOML form.
    let mut required = |absent: bool, key: &str, hint: &str| {
        if absent && !fields.seen.iter().any(|s| s == key) {
            cx.error(missing(fields.at, &fields.what, key, hint));
        }
    };
    required(
        translations.is_none(),
        "translations",
        "the root's translation DOFs along the ground's X, Y, Z: \
         `translations: [pelvis_tx, pelvis_ty, pelvis_tz]`",
    );
    required(
        axes.is_none(),
        "axes",
        "the rotation sequence, three of X, Y, Z: `axes: XYZ`",
    );
    required(
        rotations.is_none(),
        "rotations",
        "one DOF name per rotation axis: `rotations: [pelvis_tilt, pelvis_list, pelvis_rotation]`",
    );
    Ok(FloatingBaseSpec {
        span: name.span,
        name,
        translations,
        axes,
        rotations,
    })
}

/// `[NAME, NAME, ...]`, with the brackets' span.
fn bracketed_names(
    cx: &mut Cx,
    input: ParseStream<'_>,
    what: &str,
    each: &str,
) -> Result<Spanned<Vec<Spanned<String>>>> {
    if !input.peek(token::Bracket) {
        return Err(input.error(format!("expected {what} in brackets: `[a, b, c]`")));
    }
    let content;
    let brackets = bracketed!(content in input);
    let names = name_list(cx, &content, each)?;
    Ok(Spanned::new(names, cx.span(brackets.span.join())))
}

/// `rollover DOF { FOOT: rocker { .. }, FOOT: polynomial { .. }, ... }`.
fn rollover_item(cx: &mut Cx, input: ParseStream<'_>) -> Result<RolloverSpec> {
    let keyword = input.parse::<kw::rollover>()?;
    let span = cx.span(keyword.span);
    let dof = name(cx, input, "the name of the rollover DOF")?;
    if !input.peek(token::Brace) {
        return Err(input.error(
            "expected `{` and one ankle profile per foot, `FOOT: rocker { .. }` or `FOOT: polynomial { .. }`",
        ));
    }
    let content;
    braced!(content in input);
    let mut feet = Vec::new();
    entries(cx, &content, |cx, input| {
        feet.push(foot(cx, input)?);
        Ok(())
    });
    Ok(RolloverSpec { dof, feet, span })
}

/// `FOOT: rocker { radius: .., centre: [..] }` or `FOOT: polynomial { x: [..], y: [..], z: [..] }`.
fn foot(cx: &mut Cx, input: ParseStream<'_>) -> Result<FootRolloverSpec> {
    let segment = name(cx, input, "a foot segment's name")?;
    input.parse::<Token![:]>()?;
    let lookahead = input.lookahead1();
    let rocker = if lookahead.peek(kw::rocker) {
        true
    } else if lookahead.peek(kw::polynomial) {
        false
    } else {
        return Err(lookahead.error());
    };
    let kind: Ident = input.call(Ident::parse_any)?;
    if !input.peek(token::Brace) {
        let fields = if rocker { "radius, centre" } else { "x, y, z" };
        return Err(input.error(format!("expected `{{ {fields} }}` after `{kind}`")));
    }
    let content;
    let braces = braced!(content in input);
    let mut fields = Fields::new(kind.span(), format!("the `{kind}` of `{}`", segment.value));
    let known: &[&str] = if rocker {
        &["radius", "centre"]
    } else {
        &["x", "y", "z"]
    };
    let mut radius = None;
    let mut centre = None;
    let mut coeffs: [Option<Spanned<Vec<f64>>>; 3] = [None, None, None];
    entries(cx, &content, |cx, input| {
        let k = fields.key(input)?;
        let what = &fields.what;
        match (rocker, k.to_string().as_str()) {
            (true, "radius") => {
                let v = number(cx, input)?;
                set_once(cx, &mut radius, v, &k, what);
            }
            (true, "centre") => {
                let v = vec3(cx, input, "centre")?;
                set_once(cx, &mut centre, v, &k, what);
            }
            (false, c @ ("x" | "y" | "z")) => {
                let i = usize::from(c.as_bytes()[0] - b'x');
                let v = coefficients(cx, input)?;
                set_once(cx, &mut coeffs[i], v, &k, what);
            }
            _ => return Err(unknown_key(&k, what, known)),
        }
        Ok(())
    });
    let profile_span = cx.span(join(kind.span(), braces.span.join()));
    let profile = if rocker {
        let radius = fields.required(cx, radius, "radius", "the rocker radius in m", || {
            Spanned::new(1.0, profile_span)
        });
        let centre = fields.required(
            cx,
            centre,
            "centre",
            "the rocker centre in the foot frame, in m",
            || Spanned::new([0.0; 3], profile_span),
        );
        AnkleProfileSpec::Rocker { radius, centre }
    } else {
        let [x, y, z] = coeffs;
        let mut required = |c: Option<Spanned<Vec<f64>>>, k: &str| {
            fields.required(
                cx,
                c,
                k,
                "coefficients of the ankle coordinate in the angle, constant term first",
                || Spanned::new(vec![0.0], profile_span),
            )
        };
        let (x, y, z) = (required(x, "x"), required(y, "y"), required(z, "z"));
        AnkleProfileSpec::Polynomial { x, y, z }
    };
    Ok(FootRolloverSpec {
        span: segment.span,
        segment,
        profile: Some(Spanned::new(profile, profile_span)),
    })
}

const KIND_HINT: &str = "the kinds are single_stance, double_stance, floating";

/// `phase NAME: KIND on FOOT, support [FOOT, ...], heel_strike FOOT;` (clauses in any order,
/// `heel_strike` optional), or `phase NAME: floating, loads [SEGMENT, ...];`.
fn phase(cx: &mut Cx, input: ParseStream<'_>) -> Result<PhaseSpec> {
    input.parse::<kw::phase>()?;
    let ident = name_ident(input, "the phase's name")?;
    let name = cx.ident(&ident);
    input.parse::<Token![:]>()?;
    let what = format!("phase `{ident}`");
    let mut clauses = PhaseClauses::default();
    loop {
        if let Err(e) = phase_clause(cx, input, &what, &mut clauses) {
            cx.error(e);
            skip_until(input, |s| {
                s.peek(Token![,]) || s.peek(Token![;]) || at_item(s)
            });
        }
        let lookahead = input.lookahead1();
        if lookahead.peek(Token![;]) {
            input.parse::<Token![;]>()?;
            break;
        }
        if lookahead.peek(Token![,]) {
            input.parse::<Token![,]>()?;
            if input.peek(Token![;]) {
                input.parse::<Token![;]>()?;
                break;
            }
            continue;
        }
        if input.is_empty() || at_item(input) {
            cx.error(input.error(format!("expected `;` at the end of {what}")));
            break;
        }
        cx.error(lookahead.error());
        if !input.peek(Ident::peek_any) {
            skip_until(input, |s| {
                s.peek(Token![,]) || s.peek(Token![;]) || at_item(s)
            });
        }
    }
    let at = ident.span();
    if clauses.kind.is_none() && !clauses.bad_kind {
        cx.error(Error::new(
            at,
            format!("{what} has no kind; begin it with `single_stance on FOOT`, `double_stance on FOOT` or `floating`"),
        ));
    }
    let floating = clauses
        .kind
        .as_ref()
        .is_some_and(|k| k.value == PhaseKind::Floating);
    if floating {
        return Ok(floating_phase(cx, name, clauses, &what, at));
    }
    if let Some((_, keyword)) = clauses.keywords.iter().find(|(c, _)| *c == "loads") {
        cx.error(Error::new(
            *keyword,
            format!(
                "{what} is not floating: it has no measured loads; `loads` belongs to a \
                 `floating` phase, a stance phase lists its feet in `support`"
            ),
        ));
    }
    let written = |c: &str| clauses.keywords.iter().any(|(k, _)| *k == c);
    let stance_written = written("on");
    let support_written = written("support");
    let stance = clauses.stance.unwrap_or_else(|| {
        if !stance_written {
            cx.error(missing(
                at,
                &what,
                "on",
                "name the foot that roots the kinematics: `on right_foot`",
            ));
        }
        Spanned::new("<stance>".to_string(), name.span)
    });
    if clauses.support.is_none() && !support_written {
        cx.error(missing(
            at,
            &what,
            "support",
            "list the feet on the ground: `support [right_foot]`",
        ));
    }
    Ok(PhaseSpec {
        span: name.span,
        name,
        kind: clauses.kind,
        stance,
        support: clauses.support,
        heel_strike: clauses.heel_strike,
        cop: clauses.cop,
        generate: clauses.generate,
    })
}

/// A floating phase: rooted at the floating base, with `loads` and none of a stance phase's
/// clauses. Its stance is an empty name and its `support` the loads, as in the TOML form.
fn floating_phase(
    cx: &mut Cx,
    name: Spanned<String>,
    clauses: PhaseClauses,
    what: &str,
    at: TokenSpan,
) -> PhaseSpec {
    for (clause, keyword) in &clauses.keywords {
        if matches!(*clause, "on" | "support" | "heel_strike" | "cop") {
            cx.error(Error::new(
                *keyword,
                format!(
                    "floating {what} has `{clause}`; a floating phase is rooted at the floating \
                     base and takes measured loads: list the segments they act on, \
                     `loads [right_foot, left_foot]`"
                ),
            ));
        }
    }
    if clauses.loads.is_none() && !clauses.keywords.iter().any(|(c, _)| *c == "loads") {
        cx.error(missing(
            at,
            what,
            "loads",
            "list the segments measured loads act on: `loads [right_foot, left_foot]`",
        ));
    }
    PhaseSpec {
        span: name.span,
        stance: Spanned::new(String::new(), name.span),
        name,
        kind: clauses.kind,
        support: clauses.loads,
        heel_strike: None,
        cop: None,
        generate: clauses.generate,
    }
}

#[derive(Default)]
struct PhaseClauses {
    kind: Option<Spanned<PhaseKind>>,
    /// An unknown kind was reported: do not report the kind missing as well.
    bad_kind: bool,
    stance: Option<Spanned<String>>,
    support: Option<Spanned<Vec<Spanned<String>>>>,
    heel_strike: Option<Spanned<String>>,
    cop: Option<Spanned<CopRule>>,
    loads: Option<Spanned<Vec<Spanned<String>>>>,
    generate: Option<Spanned<Vec<Spanned<PhaseFunction>>>>,
    /// The clauses written, though maybe wrongly (and reported), at their keywords: not also
    /// missing, and where a clause that does not belong to the kind is reported.
    keywords: Vec<(&'static str, TokenSpan)>,
}

fn phase_clause(
    cx: &mut Cx,
    input: ParseStream<'_>,
    what: &str,
    clauses: &mut PhaseClauses,
) -> Result<()> {
    let lookahead = input.lookahead1();
    let is_kind = lookahead.peek(kw::single_stance)
        || lookahead.peek(kw::double_stance)
        || lookahead.peek(kw::floating);
    if is_kind || (input.peek(Ident::peek_any) && looks_like_kind(input)) {
        let ident = input.call(Ident::parse_any)?;
        let kind = match ident.to_string().as_str() {
            "single_stance" => Some(PhaseKind::SingleStance),
            "double_stance" => Some(PhaseKind::DoubleStance),
            "floating" => Some(PhaseKind::Floating),
            other => {
                cx.error(Error::new(
                    ident.span(),
                    format!("unknown phase kind `{other}`; {KIND_HINT}"),
                ));
                None
            }
        };
        if clauses.kind.is_some() || clauses.bad_kind {
            cx.error(Error::new(
                ident.span(),
                format!(
                    "{what} has a second kind; give one of single_stance, double_stance, floating"
                ),
            ));
        } else if let Some(kind) = kind {
            clauses.kind = Some(Spanned::new(kind, cx.span(ident.span())));
        }
        clauses.bad_kind |= kind.is_none();
        if input.peek(kw::on) {
            on_clause(cx, input, what, clauses)?;
        }
        return Ok(());
    }
    if lookahead.peek(kw::on) {
        on_clause(cx, input, what, clauses)
    } else if lookahead.peek(kw::support) {
        let keyword: Ident = input.call(Ident::parse_any)?;
        clauses.keywords.push(("support", keyword.span()));
        if !input.peek(token::Bracket) {
            return Err(input.error(
                "expected the supporting feet in brackets: `support [right_foot, left_foot]`",
            ));
        }
        let content;
        let brackets = bracketed!(content in input);
        let feet = name_list(cx, &content, "a foot segment's name")?;
        let feet = Spanned::new(feet, cx.span(brackets.span.join()));
        set_once(cx, &mut clauses.support, feet, &keyword, what);
        Ok(())
    } else if lookahead.peek(kw::loads) {
        let keyword: Ident = input.call(Ident::parse_any)?;
        clauses.keywords.push(("loads", keyword.span()));
        let segments = bracketed_names(
            cx,
            input,
            "the segments measured loads act on",
            "a segment's name",
        )?;
        set_once(cx, &mut clauses.loads, segments, &keyword, what);
        Ok(())
    } else if lookahead.peek(kw::heel_strike) {
        let keyword: Ident = input.call(Ident::parse_any)?;
        clauses.keywords.push(("heel_strike", keyword.span()));
        let foot = name(cx, input, "the heel-strike foot's name")?;
        set_once(cx, &mut clauses.heel_strike, foot, &keyword, what);
        Ok(())
    } else if lookahead.peek(kw::cop) {
        let keyword: Ident = input.call(Ident::parse_any)?;
        clauses.keywords.push(("cop", keyword.span()));
        let rule = name_ident(
            input,
            "a centre-of-pressure rule, `total` or `contact_points`",
        )?;
        let Some(r) = CopRule::parse(&rule.to_string()) else {
            return Err(Error::new(
                rule.span(),
                format!(
                    "unknown centre-of-pressure rule `{rule}`; write `cop total` or `cop contact_points`"
                ),
            ));
        };
        let r = Spanned::new(r, cx.span(rule.span()));
        set_once(cx, &mut clauses.cop, r, &keyword, what);
        Ok(())
    } else if lookahead.peek(kw::generate) {
        let keyword: Ident = input.call(Ident::parse_any)?;
        clauses.keywords.push(("generate", keyword.span()));
        let list = generate_list(cx, input)?;
        set_once(cx, &mut clauses.generate, list, &keyword, what);
        Ok(())
    } else if input.peek(Ident::peek_any) {
        let ident = input.call(Ident::parse_any)?;
        Err(Error::new(
            ident.span(),
            format!(
                "unknown clause `{ident}` in {what}; write `KIND on FOOT, support [FOOT, ...]` and optionally `heel_strike FOOT`, `cop RULE` and `generate [FUNCTION, ...]`, or `floating, loads [SEGMENT, ...]` and optionally `generate [FUNCTION, ...]`"
            ),
        ))
    } else {
        Err(lookahead.error())
    }
}

/// `[FUNCTION, ...]` after `generate`: the phase's optional functions by name (an unknown
/// name is reported at its token and left out).
fn generate_list(
    cx: &mut Cx,
    input: ParseStream<'_>,
) -> Result<Spanned<Vec<Spanned<PhaseFunction>>>> {
    if !input.peek(token::Bracket) {
        return Err(input.error(
            "expected the generated functions in brackets: `generate [vjp, frames, frames_vjp, forward_dynamics]`",
        ));
    }
    let content;
    let brackets = bracketed!(content in input);
    let mut out = Vec::new();
    while !content.is_empty() {
        let ident = name_ident(&content, "the name of a generated function")?;
        match PhaseFunction::parse(&ident.to_string()) {
            Some(f) => out.push(Spanned::new(f, cx.span(ident.span()))),
            None => cx.error(Error::new(
                ident.span(),
                format!(
                    "unknown generated function `{ident}`; {}",
                    PhaseFunction::HINT
                ),
            )),
        }
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    Ok(Spanned::new(out, cx.span(brackets.span.join())))
}

/// Whether an unknown identifier at the start of a phase clause is a (misspelled) kind rather
/// than a misspelled clause: it is followed by `on`, or ends the clause.
fn looks_like_kind(input: ParseStream<'_>) -> bool {
    input.peek2(kw::on) || input.peek2(Token![,]) || input.peek2(Token![;]) || input.peek2(End)
}

/// `on FOOT`.
fn on_clause(
    cx: &mut Cx,
    input: ParseStream<'_>,
    what: &str,
    clauses: &mut PhaseClauses,
) -> Result<()> {
    let keyword: Ident = input.call(Ident::parse_any)?;
    clauses.keywords.push(("on", keyword.span()));
    let foot = name(cx, input, "the stance foot's name")?;
    set_once(cx, &mut clauses.stance, foot, &keyword, what);
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::str::FromStr;

    use super::*;
    use crate::model::Model;
    use crate::spec::from_toml;

    /// `generated-model/skeleton.toml` in the inline syntax, numbers copied as written there.
    const DEFAULT_MODEL: &str = r#"
name: salehi2017,
gravity: [0.0, 0.0, -9.81],
body: { mass: 75.0, height: 1.75 },

segment pelvis {
    mass: 8.3775,
    com: [0.0, 0.0, -0.08955612435381964],
    inertia: [0.05455257975290341, 0.06796140156666773, 0.06191391943003541],
}
segment torso: pelvis {
    mass: 24.217499999999998,
    com: [0.0, 0.0, 0.22664238038514758],
    inertia: [0.44349302465874996, 0.6008953291330247, 0.2791410030825838],
    joint lumbosacral: XYZ at [0.0, 0.0, 0.0] (lumbosacral_x, lumbosacral_y, lumbosacral_z),
}
segment head: torso {
    mass: 5.205,
    com: [0.0, 0.0, 0.12202899770246982],
    inertia: [0.030787570984977204, 0.02848653166600929, 0.02113660995784966],
    joint neck: XYZ at [0.0, 0.0, 0.4599655370476737] (neck_x, neck_y, neck_z),
}
segment right_upper_arm: torso {
    mass: 2.0325,
    com: [0.0, 0.0, -0.16343777713957494],
    inertia: [0.01179199709107327, 0.013236480475980517, 0.004068150182854756],
    joint right_shoulder: XY at [0.2011494252873563, 0.0, 0.371711659965537] (right_shoulder_x, right_shoulder_y),
}
segment right_forearm: right_upper_arm {
    mass: 1.6725,
    com: [0.0, 0.0, -0.18247226430354183],
    inertia: [0.022516059396860612, 0.023494972802305947, 0.0018518897586743814],
    joint right_elbow: X at [0.0, 0.0, -0.28315623205054563] (right_elbow_x),
}
segment left_upper_arm: torso {
    mass: 2.0325,
    com: [0.0, 0.0, -0.16343777713957494],
    inertia: [0.01179199709107327, 0.013236480475980517, 0.004068150182854756],
    joint left_shoulder: XY at [-0.2011494252873563, 0.0, 0.371711659965537] (left_shoulder_x, left_shoulder_y),
}
segment left_forearm: left_upper_arm {
    mass: 1.6725,
    com: [0.0, 0.0, -0.18247226430354183],
    inertia: [0.022516059396860612, 0.023494972802305947, 0.0018518897586743814],
    joint left_elbow: X at [0.0, 0.0, -0.28315623205054563] (left_elbow_x),
}
segment right_thigh: pelvis {
    mass: 10.62,
    com: [0.0, 0.0, -0.17378464962665136],
    inertia: [0.20702906737846757, 0.20702906737846757, 0.042463136194874004],
    joint right_hip: XYZ at [0.08916049195054578, 0.0, -0.14645318782309016] (right_hip_x, right_hip_y, right_hip_z),
}
segment right_shank: right_thigh {
    mass: 3.2475,
    com: [0.0, 0.0, -0.19452099368179207],
    inertia: [0.038318267781349905, 0.04018718024680696, 0.006556644294323337],
    joint right_knee: X at [0.0, 0.0, -0.4243825387708213] (right_knee_x),
}
segment right_foot: right_shank {
    mass: 1.0275,
    com: [0.0, 0.06712493617971792, -0.034124999999999996],
    inertia: [0.004151151307572116, 0.0010633586423195143, 0.004567753314682727],
    joint right_ankle: XZ at [0.0, 0.0, -0.4362435381964388] (right_ankle_x, right_ankle_z),
}
segment left_thigh: pelvis {
    mass: 10.62,
    com: [0.0, 0.0, -0.17378464962665136],
    inertia: [0.20702906737846757, 0.20702906737846757, 0.042463136194874004],
    joint left_hip: XYZ at [-0.08916049195054578, 0.0, -0.14645318782309016] (left_hip_x, left_hip_y, left_hip_z),
}
segment left_shank: left_thigh {
    mass: 3.2475,
    com: [0.0, 0.0, -0.19452099368179207],
    inertia: [0.038318267781349905, 0.04018718024680696, 0.006556644294323337],
    joint left_knee: X at [0.0, 0.0, -0.4243825387708213] (left_knee_x),
}
segment left_foot: left_shank {
    mass: 1.0275,
    com: [0.0, 0.06712493617971792, -0.034124999999999996],
    inertia: [0.004151151307572116, 0.0010633586423195143, 0.004567753314682727],
    joint left_ankle: XZ at [0.0, 0.0, -0.4362435381964388] (left_ankle_x, left_ankle_z),
}
rollover rollover {
    right_foot: rocker { radius: 0.27866282309017804, centre: [0.0, 0.06712493617971792, 0.21041282309017806] },
    left_foot: rocker { radius: 0.27866282309017804, centre: [0.0, 0.06712493617971792, 0.21041282309017806] },
}
phase right_double_stance: double_stance on right_foot, support [right_foot, left_foot], heel_strike right_foot;
phase right_single_stance: single_stance on right_foot, support [right_foot];
phase left_double_stance: double_stance on left_foot, support [left_foot, right_foot], heel_strike left_foot;
phase left_single_stance: single_stance on left_foot, support [left_foot];
floating_base ground_pelvis {
    translations: [pelvis_tx, pelvis_ty, pelvis_tz],
    axes: XYZ,
    rotations: [pelvis_tilt, pelvis_list, pelvis_rotation],
}
phase floating: floating, loads [right_foot, left_foot], generate [];
"#;

    fn parse(text: &str) -> Result<(Spec, Vec<TokenSpan>)> {
        parse_inline(TokenStream::from_str(text).expect("tokenizes"))
    }

    fn parse_ok(text: &str) -> (Spec, Vec<TokenSpan>) {
        match parse(text) {
            Ok(r) => r,
            Err(e) => panic!("{}", messages(e).join("\n")),
        }
    }

    fn messages(e: Error) -> Vec<String> {
        e.into_iter().map(|e| e.to_string()).collect()
    }

    fn errors(text: &str) -> Vec<String> {
        match parse(text) {
            Ok(_) => panic!("parsed without error: {text}"),
            Err(e) => messages(e),
        }
    }

    fn toml_spec(text: &str) -> Spec {
        let (spec, diagnostics) = from_toml(text);
        assert!(diagnostics.is_empty(), "{diagnostics:?}");
        spec.expect("reads")
    }

    /// Calls `f` on every span of the spec.
    fn each_span(spec: &mut Spec, f: &mut dyn FnMut(&mut Span)) {
        fn name(n: &mut Spanned<String>, f: &mut dyn FnMut(&mut Span)) {
            f(&mut n.span);
        }
        fn names(l: &mut Spanned<Vec<Spanned<String>>>, f: &mut dyn FnMut(&mut Span)) {
            f(&mut l.span);
            l.value.iter_mut().for_each(|n| name(n, f));
        }
        f(&mut spec.span);
        name(&mut spec.name, f);
        if let Some(g) = &mut spec.gravity {
            f(&mut g.span);
        }
        if let Some(t) = &mut spec.triangle_inequality {
            f(&mut t.span);
        }
        if let Some(g) = &mut spec.ground_frame {
            f(&mut g.span);
        }
        if let Some(b) = &mut spec.body {
            f(&mut b.span);
            f(&mut b.mass.span);
            f(&mut b.height.span);
        }
        for s in &mut spec.segments {
            f(&mut s.span);
            name(&mut s.name, f);
            if let Some(p) = &mut s.parent {
                name(p, f);
            }
            f(&mut s.mass.span);
            f(&mut s.com.span);
            f(&mut s.inertia.span);
            if let Some(j) = &mut s.joint {
                f(&mut j.span);
                name(&mut j.name, f);
                if let Some(a) = &mut j.axes {
                    name(a, f);
                }
                f(&mut j.origin.span);
                if let Some(d) = &mut j.dofs {
                    names(d, f);
                }
                if let Some(g) = &mut j.general {
                    f(&mut g.span);
                    for fr in [&mut g.frame, &mut g.child_frame].into_iter().flatten() {
                        f(&mut fr.span);
                        f(&mut fr.origin.span);
                        f(&mut fr.orientation.span);
                    }
                    for st in &mut g.steps {
                        f(&mut st.span);
                        f(&mut st.axis.span);
                        if let Some(d) = &mut st.dof {
                            name(d, f);
                        }
                        if let Some(v) = &mut st.value {
                            f(&mut v.span);
                        }
                        if let Some(s) = &mut st.scale {
                            f(&mut s.span);
                        }
                        if let Some(func) = &mut st.function {
                            f(&mut func.span);
                            if let FunctionSpec::Spline { x, y } = &mut func.value {
                                f(&mut x.span);
                                f(&mut y.span);
                            }
                        }
                    }
                }
            }
        }
        if let Some(r) = &mut spec.rollover {
            f(&mut r.span);
            name(&mut r.dof, f);
            for foot in &mut r.feet {
                f(&mut foot.span);
                name(&mut foot.segment, f);
                if let Some(p) = &mut foot.profile {
                    f(&mut p.span);
                    match &mut p.value {
                        AnkleProfileSpec::Rocker { radius, centre } => {
                            f(&mut radius.span);
                            f(&mut centre.span);
                        }
                        AnkleProfileSpec::Polynomial { x, y, z } => {
                            f(&mut x.span);
                            f(&mut y.span);
                            f(&mut z.span);
                        }
                    }
                }
            }
        }
        if let Some(b) = &mut spec.floating_base {
            f(&mut b.span);
            name(&mut b.name, f);
            if let Some(t) = &mut b.translations {
                names(t, f);
            }
            if let Some(a) = &mut b.axes {
                name(a, f);
            }
            if let Some(r) = &mut b.rotations {
                names(r, f);
            }
        }
        for p in &mut spec.phases {
            f(&mut p.span);
            name(&mut p.name, f);
            if let Some(k) = &mut p.kind {
                f(&mut k.span);
            }
            name(&mut p.stance, f);
            if let Some(s) = &mut p.support {
                names(s, f);
            }
            if let Some(h) = &mut p.heel_strike {
                name(h, f);
            }
            if let Some(c) = &mut p.cop {
                f(&mut c.span);
            }
            if let Some(g) = &mut p.generate {
                f(&mut g.span);
                for x in &mut g.value {
                    f(&mut x.span);
                }
            }
        }
    }

    fn without_spans(mut spec: Spec) -> Spec {
        each_span(&mut spec, &mut |s| *s = Span::default());
        spec
    }

    /// A phase's `generate` clause in the inline syntax (with its leading comma), or nothing.
    fn generate(p: &PhaseSpec) -> String {
        p.generate.as_ref().map_or(String::new(), |g| {
            let names: Vec<&str> = g.value.iter().map(|f| f.value.name()).collect();
            format!(", generate [{}]", names.join(", "))
        })
    }

    /// The spec written in the inline syntax, for round trips.
    fn to_inline(spec: &Spec) -> String {
        let v = |a: &Vec3| format!("[{:?}, {:?}, {:?}]", a[0], a[1], a[2]);
        let list = |xs: &[f64]| {
            let xs: Vec<String> = xs.iter().map(|x| format!("{x:?}")).collect();
            format!("[{}]", xs.join(", "))
        };
        let names = |ns: &[Spanned<String>]| {
            ns.iter()
                .map(|n| n.value.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mut out = format!("name: {},\n", spec.name.value);
        if let Some(g) = &spec.gravity {
            out += &format!("gravity: {},\n", v(&g.value));
        }
        if let Some(b) = &spec.body {
            out += &format!(
                "body: {{ height: {:?}, mass: {:?} }}\n",
                b.height.value, b.mass.value
            );
        }
        if let Some(t) = &spec.triangle_inequality {
            out += &format!("triangle_inequality: {},\n", t.value);
        }
        if let Some(g) = &spec.ground_frame {
            out += &format!("ground_frame: {},\n", g.value.name());
        }
        for s in &spec.segments {
            out += &format!("segment {}", s.name.value);
            if let Some(p) = &s.parent {
                out += &format!(": {}", p.value);
            }
            out += " {\n";
            if let Some(j) = &s.joint
                && let Some(g) = &j.general
            {
                out += &format!(
                    "    joint {} {{\n        dofs: [{}],\n",
                    j.name.value,
                    names(&j.dofs.as_ref().unwrap().value)
                );
                for (key, fr) in [("child_frame", &g.child_frame), ("frame", &g.frame)] {
                    if let Some(fr) = fr {
                        out += &format!(
                            "        {key}: {{ orientation: {}, origin: {} }},\n",
                            v(&fr.orientation.value),
                            v(&fr.origin.value)
                        );
                    }
                }
                for st in &g.steps {
                    let mut entries = Vec::new();
                    if let Some(sc) = &st.scale {
                        entries.push(format!("scale: {:?}", sc.value));
                    }
                    match st.function.as_ref().map(|f| &f.value) {
                        None => {}
                        Some(FunctionSpec::Linear(c)) => {
                            entries.push(format!("linear: {}", list(c)))
                        }
                        Some(FunctionSpec::Polynomial(c)) => {
                            entries.push(format!("polynomial: {}", list(c)))
                        }
                        Some(FunctionSpec::Spline { x, y }) => entries.push(format!(
                            "spline: {{ y: {}, x: {} }}",
                            list(&y.value),
                            list(&x.value)
                        )),
                    }
                    if let Some(d) = &st.dof {
                        entries.push(format!("dof: {}", d.value));
                    }
                    if let Some(val) = &st.value {
                        entries.push(format!("value: {:?}", val.value));
                    }
                    let kind = match st.kind {
                        StepKindSpec::Rotate => "rotate",
                        StepKindSpec::Translate => "translate",
                    };
                    entries.push(format!("{kind}: {}", v(&st.axis.value)));
                    out += &format!("        step {{ {} }},\n", entries.join(", "));
                }
                out += "    },\n";
            } else if let Some(j) = &s.joint {
                out += &format!(
                    "    joint {}: {} at {} ({}),\n",
                    j.name.value,
                    j.axes.as_ref().unwrap().value,
                    v(&j.origin.value),
                    names(&j.dofs.as_ref().unwrap().value)
                );
            }
            match &s.inertia.value {
                InertiaSpec::Principal(i) => out += &format!("    inertia: {},\n", v(i)),
                InertiaSpec::Full(m) => {
                    out += &format!("    inertia: [{}, {}, {}],\n", v(&m[0]), v(&m[1]), v(&m[2]))
                }
            }
            out += &format!(
                "    com: {},\n    mass: {:?}\n}}\n",
                v(&s.com.value),
                s.mass.value
            );
        }
        if let Some(r) = &spec.rollover {
            out += &format!("rollover {} {{\n", r.dof.value);
            for f in &r.feet {
                match &f.profile.as_ref().unwrap().value {
                    AnkleProfileSpec::Rocker { radius, centre } => {
                        out += &format!(
                            "    {}: rocker {{ centre: {}, radius: {:?} }},\n",
                            f.segment.value,
                            v(&centre.value),
                            radius.value
                        )
                    }
                    AnkleProfileSpec::Polynomial { x, y, z } => {
                        out += &format!(
                            "    {}: polynomial {{ z: {}, x: {}, y: {}, }},\n",
                            f.segment.value,
                            list(&z.value),
                            list(&x.value),
                            list(&y.value)
                        )
                    }
                }
            }
            out += "}\n";
        }
        if let Some(b) = &spec.floating_base {
            out += &format!(
                "floating_base {} {{ rotations: [{}], axes: {}, translations: [{}] }}\n",
                b.name.value,
                names(&b.rotations.as_ref().unwrap().value),
                b.axes.as_ref().unwrap().value,
                names(&b.translations.as_ref().unwrap().value),
            );
        }
        for p in &spec.phases {
            let kind = match p.kind.as_ref().unwrap().value {
                PhaseKind::SingleStance => "single_stance",
                PhaseKind::DoubleStance => "double_stance",
                PhaseKind::Floating => {
                    out += &format!(
                        "phase {}: floating, loads [{}]{};\n",
                        p.name.value,
                        names(&p.support.as_ref().unwrap().value),
                        generate(p)
                    );
                    continue;
                }
            };
            out += &format!(
                "phase {}: {kind} on {}, support [{}]",
                p.name.value,
                p.stance.value,
                names(&p.support.as_ref().unwrap().value)
            );
            if let Some(h) = &p.heel_strike {
                out += &format!(", heel_strike {}", h.value);
            }
            if let Some(c) = &p.cop {
                out += &format!(", cop {}", c.value.name());
            }
            out += &generate(p);
            out += ";\n";
        }
        out
    }

    #[test]
    fn the_default_model_reads_as_from_its_toml_file() {
        let (inline, spans) = parse_ok(DEFAULT_MODEL);
        let toml = toml_spec(include_str!("../../../../generated-model/skeleton.toml"));
        assert_eq!(inline.segments.len(), 13);
        assert_eq!(inline.phases.len(), 5);
        assert!(!inline.incomplete);
        // Field by field first, for a readable failure; then everything at once.
        assert_eq!(inline.name.value, toml.name.value);
        assert_eq!(
            inline.gravity.as_ref().map(|g| g.value),
            toml.gravity.as_ref().map(|g| g.value)
        );
        for (a, b) in inline.segments.iter().zip(&toml.segments) {
            let what = &b.name.value;
            assert_eq!(a.name.value, b.name.value);
            assert_eq!(
                a.parent.as_ref().map(|p| &p.value),
                b.parent.as_ref().map(|p| &p.value),
                "{what}"
            );
            assert_eq!(a.mass.value, b.mass.value, "{what}");
            assert_eq!(a.com.value, b.com.value, "{what}");
            assert_eq!(a.inertia.value, b.inertia.value, "{what}");
            match (&a.joint, &b.joint) {
                (None, None) => {}
                (Some(ja), Some(jb)) => {
                    assert_eq!(ja.name.value, jb.name.value, "{what}");
                    assert_eq!(
                        ja.axes.as_ref().unwrap().value,
                        jb.axes.as_ref().unwrap().value,
                        "{what}"
                    );
                    assert_eq!(ja.origin.value, jb.origin.value, "{what}");
                    let dofs = |j: &JointSpec| -> Vec<String> {
                        j.dofs
                            .as_ref()
                            .unwrap()
                            .value
                            .iter()
                            .map(|d| d.value.clone())
                            .collect()
                    };
                    assert_eq!(dofs(ja), dofs(jb), "{what}");
                }
                _ => panic!("joint of {what}"),
            }
        }
        let stripped = without_spans(inline.clone());
        let expected = without_spans(toml);
        assert_eq!(stripped.body, expected.body);
        assert_eq!(stripped.rollover, expected.rollover);
        assert_eq!(stripped.phases, expected.phases);
        assert_eq!(stripped, expected);

        let model = Model::from_spec(&inline).expect("validates");
        assert_eq!(model.dofs.len(), 31);
        assert!(!spans.is_empty());
    }

    #[test]
    fn every_feature_of_the_toml_form_round_trips() {
        // Principal and full inertias, a rocker and a polynomial foot, out-of-order segments,
        // entries in another order than the TOML's.
        let default = include_str!("../../../../generated-model/skeleton.toml");
        for text in [
            include_str!("../../../../tests/models/every_axis.toml"),
            default,
            include_str!("../../../../tests/models/floating_leg.toml"),
            // General joints: frames, every kind of step and function, scales, a root joint
            // to the ground, `triangle_inequality = false` (gait23).
            include_str!("../../../../tests/models/general_legs.toml"),
            include_str!("../../../../tests/models/general_legs_poly.toml"),
            include_str!("../../../../tests/opensim/specs/chain_custom.toml"),
            include_str!("../../../../tests/opensim/specs/chain_joints_a.toml"),
            include_str!("../../../../tests/opensim/specs/chain_joints_b.toml"),
            include_str!("../../../../tests/opensim/specs/osim3_chain.toml"),
            include_str!("../../../../tests/opensim/specs/gait23.toml"),
        ] {
            let toml = toml_spec(text);
            let inline = to_inline(&toml);
            let (spec, _) = parse_ok(&inline);
            assert_eq!(without_spans(spec.clone()), without_spans(toml), "{inline}");
            Model::from_spec(&spec).expect("validates");
        }
    }

    #[test]
    fn every_span_is_a_distinct_entry_of_the_table() {
        let (mut spec, spans) = parse_ok(DEFAULT_MODEL);
        let mut seen = Vec::new();
        each_span(&mut spec, &mut |s| {
            assert_eq!(s.end, s.start + 1, "{s:?}");
            assert!(s.start < spans.len(), "{s:?}");
            seen.push(s.start);
        });
        // A segment's, a phase's, a joint's, a foot's and the floating base's own span is its
        // name's, and so is a floating phase's (empty) stance.
        let own = spec.segments.len()
            + spec.phases.len()
            + spec.floating_base.iter().count()
            + spec
                .phases
                .iter()
                .filter(|p| p.stance.value.is_empty())
                .count()
            + spec.segments.iter().filter(|s| s.joint.is_some()).count()
            + spec.rollover.as_ref().map_or(0, |r| r.feet.len());
        let total = seen.len();
        seen.sort();
        seen.dedup();
        assert_eq!(seen.len(), total - own);
        assert_eq!(seen.len(), spans.len());
        assert_eq!(
            spec.span.start,
            spans.len() - 1,
            "the whole input comes last"
        );
    }

    const SMALL: &str = r#"name: pendulum,
        segment base { mass: 1, com: [0, 0, 0], inertia: [1, 1, 1] }
        segment link: base {
            mass: 2.5,
            com: [0.0, 0.0, -0.5],
            inertia: [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.01]],
            joint hinge: XQ at [0, 0, 0] (q),
        }
        rollover r { link: rocker { radius: 0.3, centre: [0, 0, 0] } }
        phase p: single_stance on link, support [link];
    "#;

    /// The source text under a span, where proc-macro2 records locations (its `span-locations`
    /// feature); `text` must start with its first token.
    fn located(text: &str, first: TokenSpan, span: TokenSpan) -> Option<&str> {
        fn bytes(span: TokenSpan) -> Option<(usize, usize)> {
            let debug = format!("{span:?}");
            let range = debug.strip_prefix("bytes(")?.strip_suffix(')')?;
            let (lo, hi) = range.split_once("..")?;
            Some((lo.parse().ok()?, hi.parse().ok()?))
        }
        let (base, _) = bytes(first)?;
        let (lo, hi) = bytes(span)?;
        text.get(lo - base..hi - base)
    }

    #[test]
    fn a_wrong_axis_letter_parses_and_validation_points_at_the_axes_token() {
        let (spec, spans) = parse_ok(SMALL);
        let joint = spec.segments[1].joint.as_ref().unwrap();
        let axes = joint.axes.as_ref().unwrap();
        assert_eq!(axes.value, "XQ");
        let errors = Model::from_spec(&spec).expect_err("XQ is no axis sequence");
        let d = errors
            .iter()
            .find(|d| d.message.contains("unknown axis letter `Q`"))
            .unwrap_or_else(|| panic!("{errors:?}"));
        assert_eq!(d.span, Some(axes.span));
        // Distinct from its neighbours in the table.
        assert_ne!(axes.span, joint.name.span);
        assert_ne!(axes.span, joint.origin.span);
        // And, where spans carry locations, the very token.
        let first = spans[spec.span.start];
        if let Some(t) = located(SMALL, first, spans[axes.span.start]) {
            assert_eq!(t, "XQ");
            let at = |s: Span| located(SMALL, first, spans[s.start]).unwrap();
            assert_eq!(at(joint.name.span), "hinge");
            assert_eq!(at(joint.origin.span), "[0, 0, 0]");
            assert_eq!(at(joint.dofs.as_ref().unwrap().span), "(q)");
            assert_eq!(at(spec.segments[1].com.span), "[0.0, 0.0, -0.5]");
            assert_eq!(at(spec.segments[1].mass.span), "2.5");
            assert_eq!(
                at(spec.phases[0].kind.as_ref().unwrap().span),
                "single_stance"
            );
        }
    }

    #[test]
    fn semantic_mistakes_are_left_to_validation() {
        let text = SMALL
            .replace("link: base", "link: bsae")
            .replace("mass: 2.5", "mass: -2.5")
            .replace("on link", "on type");
        let (spec, _) = parse_ok(&text);
        assert_eq!(spec.segments[1].parent.as_ref().unwrap().value, "bsae");
        assert_eq!(spec.segments[1].mass.value, -2.5);
        assert_eq!(spec.phases[0].stance.value, "type");
        let errors = Model::from_spec(&spec).expect_err("wrong");
        assert!(errors.len() >= 3, "{errors:?}");
    }

    #[test]
    fn numbers_are_floats_or_integers_with_an_optional_minus() {
        let text = SMALL
            .replace("mass: 2.5", "mass: 75")
            .replace("[0.0, 0.0, -0.5]", "[1e-3, -2, -9.81]")
            .replace("radius: 0.3", "radius: 0x10");
        let (spec, _) = parse_ok(&text);
        assert_eq!(spec.segments[1].mass.value, 75.0);
        assert_eq!(spec.segments[1].com.value, [1e-3, -2.0, -9.81]);
        let r = &spec.rollover.as_ref().unwrap().feet[0];
        let Some(Spanned {
            value: AnkleProfileSpec::Rocker { radius, .. },
            ..
        }) = &r.profile
        else {
            panic!("{r:?}");
        };
        assert_eq!(radius.value, 16.0);
    }

    #[test]
    fn names_may_be_keywords_and_the_header_is_optional_but_the_name() {
        let (spec, _) = parse_ok(
            &SMALL
                .replace("segment base", "segment type")
                .replace("link: base", "link: type"),
        );
        assert_eq!(spec.segments[0].name.value, "type");
        assert!(spec.gravity.is_none() && spec.body.is_none());
        let e = errors(&SMALL.replace("name: pendulum,", ""));
        assert_eq!(e.len(), 1, "{e:?}");
        assert!(e[0].contains("the spec has no `name`"), "{e:?}");
    }

    #[test]
    fn the_inline_form_reads_from_quoted_tokens() {
        let tokens = quote::quote! {
            name: q, gravity: [0.0, 0.0, -9.81], body: { height: 1.8, mass: 80 },
            phase p: double_stance on a, support [a, b], heel_strike a;
            segment b: a { joint j: Z at [0.1, 0.0, -0.4] (j_z), mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }
            segment a { mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0], }
            rollover roll { a: polynomial { x: [0.0], y: [0.0], z: [0.1, -0.02] }, b: rocker { radius: 0.2, centre: [0.0, 0.0, 0.2] }, }
        };
        let (spec, _) =
            parse_inline(tokens).unwrap_or_else(|e| panic!("{}", messages(e).join("\n")));
        assert_eq!(spec.gravity.unwrap().value, [0.0, 0.0, -9.81]);
        let body = spec.body.unwrap();
        assert_eq!((body.mass.value, body.height.value), (80.0, 1.8));
        assert_eq!(
            spec.segments[0].joint.as_ref().unwrap().origin.value,
            [0.1, 0.0, -0.4]
        );
        let p = &spec.phases[0];
        assert_eq!(p.kind.as_ref().unwrap().value, PhaseKind::DoubleStance);
        assert_eq!(p.heel_strike.as_ref().unwrap().value, "a");
        assert_eq!(p.support.as_ref().unwrap().value.len(), 2);
        let r = spec.rollover.unwrap();
        assert_eq!(r.dof.value, "roll");
        assert!(matches!(
            &r.feet[0].profile.as_ref().unwrap().value,
            AnkleProfileSpec::Polynomial { z, .. } if z.value == [0.1, -0.02]
        ));
    }

    #[test]
    fn syntax_errors_name_what_was_expected_and_reading_goes_on() {
        let text = SMALL
            .replace("mass: 2.5,", "mass: 2.5\ncolour: red,")
            .replace("com: [0, 0, 0], inertia", "com: [0, 0, 0] inertia")
            .replace("single_stance on", "triple_stance on");
        let e = errors(&text);
        let joined = e.join("\n");
        assert!(joined.contains("expected `,`"), "{joined}");
        assert!(
            joined.contains(
                "unknown key `colour` in segment `link`; the keys are mass, com, inertia, joint"
            ),
            "{joined}"
        );
        assert!(
            joined.contains(
                "unknown phase kind `triple_stance`; the kinds are single_stance, double_stance, floating"
            ),
            "{joined}"
        );
        // Two missing commas (after `2.5`, after `[0, 0, 0]`), the unknown key, the kind.
        assert_eq!(e.len(), 4, "{joined}");
    }

    #[test]
    fn missing_fields_are_reported_at_the_item() {
        let text = SMALL
            .replace("mass: 2.5,", "")
            .replace("inertia: [1, 1, 1]", "")
            .replace("single_stance on link, support [link]", "on link");
        let e = errors(&text);
        let joined = e.join("\n");
        assert!(joined.contains("segment `link` has no `mass`"), "{joined}");
        assert!(
            joined.contains("segment `base` has no `inertia`"),
            "{joined}"
        );
        assert!(joined.contains("phase `p` has no kind"), "{joined}");
        assert!(joined.contains("phase `p` has no `support`"), "{joined}");
        assert_eq!(e.len(), 4, "{joined}");
        let e = errors(&SMALL.replace("support [link]", "support link"));
        assert_eq!(
            e,
            ["expected the supporting feet in brackets: `support [right_foot, left_foot]`"]
        );
        let e = errors(&SMALL.replace("single_stance on link, ", "single_stance, "));
        assert_eq!(
            e,
            ["phase `p` has no `on`; name the foot that roots the kinematics: `on right_foot`"]
        );
    }

    #[test]
    fn the_cop_rule_is_read_and_checked() {
        let two = |clause: &str| {
            format!(
                "name: q,
                segment a {{ mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }}
                segment b: a {{ joint j: Z at [0.1, 0.0, -0.4] (j_z), mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }}
                segment c: a {{ joint k: Z at [-0.1, 0.0, -0.4] (k_z), mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }}
                rollover roll {{ b: rocker {{ radius: 0.2, centre: [0.0, 0.0, 0.2] }}, c: rocker {{ radius: 0.2, centre: [0.0, 0.0, 0.2] }} }}
                phase p: double_stance on b, support [b, c], heel_strike b{clause};"
            )
        };
        let (spec, _) = parse(&two(", cop contact_points")).expect("reads");
        assert_eq!(
            spec.phases[0].cop.as_ref().map(|c| c.value),
            Some(CopRule::ContactPoints)
        );
        let model = Model::from_spec(&spec).expect("validates");
        assert_eq!(model.phases[0].cop, CopRule::ContactPoints);
        let e = errors(&two(", cop middle"));
        assert_eq!(
            e,
            ["unknown centre-of-pressure rule `middle`; write `cop total` or `cop contact_points`"]
        );
    }

    #[test]
    fn the_generate_list_is_read_and_checked() {
        let two = |clause: &str| {
            format!(
                "name: q,
                segment a {{ mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }}
                segment b: a {{ joint j: Z at [0.1, 0.0, -0.4] (j_z), mass: 1.0, com: [0.0, 0.0, 0.0], inertia: [1.0, 1.0, 1.0] }}
                rollover roll {{ b: rocker {{ radius: 0.2, centre: [0.0, 0.0, 0.2] }} }}
                floating_base base {{ translations: [tx, ty, tz], axes: XYZ, rotations: [rx, ry, rz] }}
                phase p: single_stance on b, support [b]{clause};
                phase f: floating, loads [b], generate [forward_dynamics, vjp];"
            )
        };
        let (spec, _) = parse(&two(", generate [frames, frames_vjp]")).expect("reads");
        let list: Vec<PhaseFunction> = spec.phases[0]
            .generate
            .as_ref()
            .unwrap()
            .value
            .iter()
            .map(|f| f.value)
            .collect();
        assert_eq!(list, [PhaseFunction::Frames, PhaseFunction::FramesVjp]);
        let model = Model::from_spec(&spec).expect("validates");
        let f = model.phases[0].functions;
        assert!(f.frames && f.frames_vjp && !f.vjp && !f.forward_dynamics);
        let f = model.phases[1].functions;
        assert!(f.vjp && f.forward_dynamics && !f.frames && !f.frames_vjp);
        // Without the clause, everything; with an empty list, the phase function alone.
        let (spec, _) = parse(&two("")).expect("reads");
        let model = Model::from_spec(&spec).expect("validates");
        assert_eq!(model.phases[0].functions, crate::model::PhaseFunctions::ALL);
        let (spec, _) = parse(&two(", generate []")).expect("reads");
        let model = Model::from_spec(&spec).expect("validates");
        assert_eq!(
            model.phases[0].functions,
            crate::model::PhaseFunctions::of([])
        );
        let e = errors(&two(", generate [vjp, jacobian]"));
        assert_eq!(
            e,
            [format!(
                "unknown generated function `jacobian`; {}",
                PhaseFunction::HINT
            )]
        );
        let e = errors(&two(", generate vjp"));
        assert_eq!(
            e,
            [
                "expected the generated functions in brackets: `generate [vjp, frames, frames_vjp, forward_dynamics]`"
            ]
        );
        let e = errors(&two(", generate [vjp], generate [frames]"));
        assert_eq!(e, ["duplicate `generate` in phase `p`; give it once"]);
    }

    #[test]
    fn the_ground_frame_is_read_and_checked() {
        let spec =
            parse(&SMALL.replace("name: pendulum,", "name: pendulum, ground_frame: opensim,"))
                .expect("reads");
        assert_eq!(
            spec.0.ground_frame.map(|g| g.value),
            Some(GroundFrame::OpenSim)
        );
        let e = errors(&SMALL.replace("name: pendulum,", "name: pendulum, ground_frame: vicon,"));
        assert_eq!(
            e,
            [format!(
                "unknown ground frame `vicon`; {}",
                GroundFrame::HINT
            )]
        );
        let e = errors(&SMALL.replace(
            "name: pendulum,",
            "name: pendulum, ground_frame: gaitgen, ground_frame: opensim,",
        ));
        assert_eq!(e, ["duplicate `ground_frame` in the spec; give it once"]);
    }

    #[test]
    fn unexpected_tokens_get_an_expected_one_of_message() {
        let e = errors(&SMALL.replace("segment base", "segmnt base"));
        assert!(
            e[0].starts_with(
                "expected one of: `name`, `gravity`, `body`, `triangle_inequality`, `ground_frame`, `segment`, `rollover`, `floating_base`, `phase`"
            ),
            "{e:?}"
        );
        // Reading went on at the next item: nothing else is wrong.
        assert_eq!(e.len(), 1, "{e:?}");
        let e = errors(&SMALL.replace("segment base {", "segment {"));
        assert_eq!(e, ["expected the segment's name"]);
        let e = errors(&SMALL.replace("name: pendulum,", "name: \"pendulum\", colour: red,"));
        assert_eq!(
            e,
            [
                "expected the model's name, an identifier",
                "unknown key `colour` in the spec; the keys are name, gravity, body, triangle_inequality, ground_frame, and the items are segment, rollover, floating_base, phase",
            ]
        );
        let e = errors(&SMALL.replace("link: rocker", "link: rockr"));
        assert_eq!(e, ["expected `rocker` or `polynomial`"]);
        let e = errors(&SMALL.replace("support [link];", "support [link]"));
        assert_eq!(e.len(), 1, "{e:?}");
        assert!(
            e[0].ends_with("expected `;` at the end of phase `p`"),
            "{e:?}"
        );
        // Before another item: reported, and the next item is read.
        let text = SMALL.replace(
            "support [link];",
            "support [link]\nphase q: single_stance on link, support [link], colour red;",
        );
        let e = errors(&text);
        assert_eq!(
            e,
            [
                "expected `;` at the end of phase `p`",
                "unknown clause `colour` in phase `q`; write `KIND on FOOT, support [FOOT, ...]` and optionally `heel_strike FOOT`, `cop RULE` and `generate [FUNCTION, ...]`, or `floating, loads [SEGMENT, ...]` and optionally `generate [FUNCTION, ...]`",
            ]
        );
        let e = errors(&SMALL.replace("segment link: base {", "segment link base {"));
        assert_eq!(e, ["expected `:` or curly braces"]);
    }

    #[test]
    fn wrong_shapes_and_duplicates_are_syntax_errors() {
        let text = SMALL
            .replace("com: [0.0, 0.0, -0.5]", "com: [0.0, -0.5]")
            .replace("mass: 1,", "mass: 1, mass: 2,")
            .replace("[0.0, 0.0, 0.01]]", "]")
            .replace("(q)", "q");
        let e = errors(&text);
        let joined = e.join("\n");
        assert!(
            joined.contains("`com` must have 3 components, found 2"),
            "{joined}"
        );
        assert!(
            joined.contains("duplicate `mass` in segment `base`"),
            "{joined}"
        );
        assert!(
            joined.contains("a full `inertia` matrix must have 3 rows, found 2"),
            "{joined}"
        );
        assert!(
            joined.contains("expected the DOF names in parentheses"),
            "{joined}"
        );
        assert_eq!(e.len(), 4, "{joined}");
    }

    #[test]
    fn error_spans_are_at_the_offending_token_where_located() {
        let text = SMALL.replace("mass: 2.5,", "colour: 2.5,");
        let ts = TokenStream::from_str(&text).unwrap();
        let first = ts.clone().into_iter().next().unwrap().span();
        let e = parse_inline(ts).expect_err("unknown key");
        if let Some(t) = located(&text, first, e.span()) {
            assert_eq!(t, "colour");
        }
        // Missing fields: at the segment's name.
        let text = SMALL.replace("mass: 2.5,", "");
        let ts = TokenStream::from_str(&text).unwrap();
        let first = ts.clone().into_iter().next().unwrap().span();
        let e = parse_inline(ts).expect_err("no mass");
        if let Some(t) = located(&text, first, e.span()) {
            assert_eq!(t, "link");
        }
    }

    /// `SMALL` with a floating base at its root and a floating phase loading the link.
    fn small_floating() -> String {
        SMALL.replace("XQ at", "X at").replace(
            "phase p:",
            "floating_base free {\n translations: [tx, ty, tz],\n axes: ZXY,\n rotations: [rz, rx, ry],\n}\n\
             phase f: floating, loads [link];\nphase p:",
        )
    }

    #[test]
    fn a_floating_base_and_phase_read_as_in_the_toml_form() {
        let (spec, spans) = parse_ok(&small_floating());
        let b = spec.floating_base.as_ref().expect("a floating base");
        assert_eq!(b.name.value, "free");
        let names = |l: &Option<Spanned<Vec<Spanned<String>>>>| -> Vec<String> {
            l.as_ref()
                .unwrap()
                .value
                .iter()
                .map(|n| n.value.clone())
                .collect()
        };
        assert_eq!(names(&b.translations), ["tx", "ty", "tz"]);
        assert_eq!(b.axes.as_ref().unwrap().value, "ZXY");
        assert_eq!(names(&b.rotations), ["rz", "rx", "ry"]);
        let f = &spec.phases[0];
        assert_eq!(f.kind.as_ref().unwrap().value, PhaseKind::Floating);
        assert_eq!(f.stance.value, "");
        assert_eq!(names(&f.support), ["link"]);
        let model = Model::from_spec(&spec).expect("validates");
        let floating = model.floating.as_ref().expect("a floating model");
        assert_eq!(floating.name, "free");
        // The rollover DOF, the base's six, the hinge.
        assert_eq!(model.dofs.len(), 8);
        // Spans point at the tokens, where located.
        let text = small_floating();
        let first = spans[spec.span.start];
        if let Some(t) = located(&text, first, spans[b.axes.as_ref().unwrap().span.start]) {
            assert_eq!(t, "ZXY");
            let at = |s: Span| located(&text, first, spans[s.start]).unwrap();
            assert_eq!(at(b.name.span), "free");
            assert_eq!(at(b.translations.as_ref().unwrap().span), "[tx, ty, tz]");
            assert_eq!(at(f.support.as_ref().unwrap().span), "[link]");
        }
    }

    #[test]
    fn floating_mistakes_are_reported_where_written() {
        let text = small_floating();
        // A stance clause in a floating phase, `loads` in a stance phase.
        let e = errors(
            &text
                .replace("floating, loads [link];", "floating on link, loads [link];")
                .replace("support [link];", "support [link], loads [link];"),
        );
        assert_eq!(
            e,
            [
                "floating phase `f` has `on`; a floating phase is rooted at the floating base and takes measured loads: list the segments they act on, `loads [right_foot, left_foot]`",
                "phase `p` is not floating: it has no measured loads; `loads` belongs to a `floating` phase, a stance phase lists its feet in `support`",
            ]
        );
        // Missing keys at the base's name, a missing `loads` at the phase's, unknown keys,
        // a second base.
        let e = errors(
            &text
                .replace(" axes: ZXY,\n", "")
                .replace("rotations:", "rotation:")
                .replace("floating, loads [link];", "floating;"),
        );
        assert_eq!(
            e,
            [
                "unknown key `rotation` in floating base `free`; the keys are translations, axes, rotations",
                "floating base `free` has no `axes`; the rotation sequence, three of X, Y, Z: `axes: XYZ`",
                "floating base `free` has no `rotations`; one DOF name per rotation axis: `rotations: [pelvis_tilt, pelvis_list, pelvis_rotation]`",
                "phase `f` has no `loads`; list the segments measured loads act on: `loads [right_foot, left_foot]`",
            ]
        );
        let e = errors(&text.replace(
            "phase f:",
            "floating_base other { translations: [a, b, c], axes: XYZ, rotations: [d, e, g] }\nphase f:",
        ));
        assert_eq!(
            e,
            ["a second `floating_base`; a spec has at most one, at its root",]
        );
        let e = errors(&text.replace("translations: [tx, ty, tz]", "translations: tx"));
        assert_eq!(
            e,
            ["expected the translation DOFs in brackets: `[a, b, c]`"]
        );
        // What the syntax allows but the model does not is left to validation, at its token.
        let (spec, spans) = parse_ok(&text.replace("axes: ZXY", "axes: ZXZX"));
        let errors = Model::from_spec(&spec).expect_err("four axes");
        let axes = spec.floating_base.as_ref().unwrap().axes.as_ref().unwrap();
        assert!(
            errors.iter().any(|d| d.span == Some(axes.span)),
            "{errors:?}"
        );
        let first = spans[spec.span.start];
        if let Some(t) = located(
            &text.replace("axes: ZXY", "axes: ZXZX"),
            first,
            spans[axes.span.start],
        ) {
            assert_eq!(t, "ZXZX");
        }
    }

    /// General joints in TOML: a root joint to the ground (a floating phase is rooted there),
    /// frames with and without each key, translations and rotations by constants, the identity,
    /// linear (scaled), polynomial and spline (scaled) functions, oblique axes, a translational
    /// DOF, a joint of no DOFs, and an inertia that breaks the triangle inequality.
    const GENERAL_TOML: &str = r#"
name = "general_inline"
gravity = [0.0, -9.80665, 0.0]
triangle_inequality = false

[[segment]]
name = "pelvis"
mass = 10.0
com = [0.0, 0.02, 0.0]
inertia = [0.1, 0.04, 0.05]

[segment.joint]
name = "ground_pelvis"
dofs = ["pelvis_tx", "pelvis_ty", "pelvis_tz", "pelvis_tilt", "pelvis_list", "pelvis_rotation"]
frame = { origin = [0.0, 0.9, 0.0] }

[[segment.joint.step]]
translate = [1, 0, 0]
dof = "pelvis_tx"

[[segment.joint.step]]
translate = [0, 1, 0]
dof = "pelvis_ty"

[[segment.joint.step]]
translate = [0, 0, 1]
dof = "pelvis_tz"

[[segment.joint.step]]
rotate = [0, 0, 1]
dof = "pelvis_tilt"

[[segment.joint.step]]
rotate = [1, 0, 0]
dof = "pelvis_list"

[[segment.joint.step]]
rotate = [0, 1, 0]
dof = "pelvis_rotation"

[[segment]]
name = "thigh"
parent = "pelvis"
mass = 8.0
com = [0.0, -0.18, 0.0]
inertia = [[0.12, 0.001, 0.0], [0.001, 0.02, 0.0], [0.0, 0.0, 0.11]]

[segment.joint]
name = "hip"
dofs = ["hip_flexion", "hip_adduction"]
frame = { origin = [0.08, -0.07, 0.0], orientation = [0.1, -0.2, 0.05] }
child_frame = { orientation = [0.0, 0.05, 0.0] }

[[segment.joint.step]]
translate = [0, 1, 0]
value = 0.01

[[segment.joint.step]]
translate = [1, 0, 0]
dof = "hip_flexion"
polynomial = [0.002, -0.001, 0.0005]

[[segment.joint.step]]
rotate = [0.0, 0.0, 1.0]
dof = "hip_flexion"

[[segment.joint.step]]
rotate = [1.0, 0.1, -0.2]
dof = "hip_adduction"
linear = [0.8, 0.1]
scale = -1

[[segment]]
name = "shank"
parent = "thigh"
mass = 3.4
com = [0.0, -0.2, 0.01]
inertia = [0.05, 0.005, 0.048]

[segment.joint]
name = "knee"
dofs = ["knee_angle", "knee_slide"]
frame = { origin = [0.0, -0.4, 0.0], orientation = [0.0, 0.0, 0.05] }

[[segment.joint.step]]
translate = [1.0, 0.0, 0.0]
dof = "knee_angle"
spline = { x = [-2.0, -1.0, 0.0, 0.2], y = [-0.003, 0.004, 0.001, -0.005] }
scale = 1.05

[[segment.joint.step]]
translate = [0.2, 1.0, 0.1]
dof = "knee_slide"

[[segment.joint.step]]
rotate = [0.0, 0.0, 1.0]
dof = "knee_angle"

[[segment]]
name = "foot"
parent = "shank"
mass = 1.0
com = [0.05, -0.03, 0.0]
inertia = [0.001, 0.004, 0.004]

[segment.joint]
name = "ankle"
dofs = []
frame = { origin = [0.0, -0.43, 0.0] }

[[segment.joint.step]]
rotate = [1.0, 0.0, 0.0]
value = 0.15

[rollover]
dof = "rollover"

[[rollover.foot]]
segment = "foot"
rocker = { radius = 0.05, centre = [0.02, -0.03, 0.01] }

[[phase]]
name = "measured"
kind = "floating"
loads = ["foot"]

[[phase]]
name = "stance"
kind = "single_stance"
stance = "foot"
support = ["foot"]
"#;

    /// `GENERAL_TOML` written by hand in the inline syntax.
    const GENERAL_INLINE: &str = r#"
name: general_inline,
gravity: [0.0, -9.80665, 0.0],
triangle_inequality: false,

segment pelvis {
    mass: 10.0,
    com: [0.0, 0.02, 0.0],
    inertia: [0.1, 0.04, 0.05],
    joint ground_pelvis {
        dofs: [pelvis_tx, pelvis_ty, pelvis_tz, pelvis_tilt, pelvis_list, pelvis_rotation],
        frame: { origin: [0.0, 0.9, 0.0] },
        step { translate: [1, 0, 0], dof: pelvis_tx },
        step { translate: [0, 1, 0], dof: pelvis_ty },
        step { translate: [0, 0, 1], dof: pelvis_tz },
        step { rotate: [0, 0, 1], dof: pelvis_tilt },
        step { rotate: [1, 0, 0], dof: pelvis_list },
        step { rotate: [0, 1, 0], dof: pelvis_rotation },
    },
}
segment thigh: pelvis {
    mass: 8.0,
    com: [0.0, -0.18, 0.0],
    inertia: [[0.12, 0.001, 0.0], [0.001, 0.02, 0.0], [0.0, 0.0, 0.11]],
    joint hip {
        dofs: [hip_flexion, hip_adduction],
        frame: { origin: [0.08, -0.07, 0.0], orientation: [0.1, -0.2, 0.05] },
        child_frame: { orientation: [0.0, 0.05, 0.0] },
        step { translate: [0, 1, 0], value: 0.01 },
        step { translate: [1, 0, 0], dof: hip_flexion, polynomial: [0.002, -0.001, 0.0005] },
        step { rotate: [0.0, 0.0, 1.0], dof: hip_flexion },
        step { rotate: [1.0, 0.1, -0.2], dof: hip_adduction, linear: [0.8, 0.1], scale: -1 },
    },
}
segment shank: thigh {
    mass: 3.4,
    com: [0.0, -0.2, 0.01],
    inertia: [0.05, 0.005, 0.048],
    joint knee {
        dofs: [knee_angle, knee_slide],
        frame: { origin: [0.0, -0.4, 0.0], orientation: [0.0, 0.0, 0.05] },
        step {
            translate: [1.0, 0.0, 0.0],
            dof: knee_angle,
            spline: { x: [-2.0, -1.0, 0.0, 0.2], y: [-0.003, 0.004, 0.001, -0.005] },
            scale: 1.05,
        },
        step { translate: [0.2, 1.0, 0.1], dof: knee_slide },
        step { rotate: [0.0, 0.0, 1.0], dof: knee_angle },
    },
}
segment foot: shank {
    mass: 1.0,
    com: [0.05, -0.03, 0.0],
    inertia: [0.001, 0.004, 0.004],
    joint ankle {
        dofs: [],
        frame: { origin: [0.0, -0.43, 0.0] },
        step { rotate: [1.0, 0.0, 0.0], value: 0.15 },
    },
}
rollover rollover { foot: rocker { radius: 0.05, centre: [0.02, -0.03, 0.01] } }
phase measured: floating, loads [foot];
phase stance: single_stance on foot, support [foot];
"#;

    /// A validated model without the places of its segments (which differ between the forms).
    fn model_without_spans(spec: &Spec) -> Model {
        let mut m = Model::from_spec(spec).unwrap_or_else(|e| panic!("{e:?}"));
        for s in &mut m.segments {
            s.span = Span::default();
        }
        m
    }

    #[test]
    fn general_joints_read_as_from_the_toml_text() {
        let (inline, _) = parse_ok(GENERAL_INLINE);
        let toml = toml_spec(GENERAL_TOML);
        // Joint by joint first, for a readable failure; then the whole spec and the model.
        let general = |s: &Spec| -> Vec<(JointSpec, GeneralJointSpec)> {
            without_spans(s.clone())
                .segments
                .into_iter()
                .filter_map(|s| s.joint)
                .map(|j| (j.clone(), j.general.expect("a general joint")))
                .collect()
        };
        let (a, b) = (general(&inline), general(&toml));
        assert_eq!(a.len(), 4);
        for ((ja, ga), (jb, gb)) in a.iter().zip(&b) {
            let what = &jb.name.value;
            assert_eq!(ja.dofs, jb.dofs, "{what}");
            assert_eq!(ga.frame, gb.frame, "{what}");
            assert_eq!(ga.child_frame, gb.child_frame, "{what}");
            assert_eq!(ga.steps.len(), gb.steps.len(), "{what}");
            for (k, (sa, sb)) in ga.steps.iter().zip(&gb.steps).enumerate() {
                assert_eq!(sa, sb, "{what}, step {k}");
            }
        }
        assert_eq!(
            inline.triangle_inequality.as_ref().map(|t| t.value),
            Some(false)
        );
        assert_eq!(without_spans(inline.clone()), without_spans(toml.clone()));
        let (ma, mb) = (model_without_spans(&inline), model_without_spans(&toml));
        assert_eq!(ma.general_joints.len(), 4);
        assert_eq!(ma.splines.len(), 1);
        assert_eq!(ma.dofs.len(), 1 + 6 + 2 + 2);
        assert_eq!(ma, mb);
        // `triangle_inequality: false` is read, not ignored: without it the pelvis is refused.
        let (strict, _) = parse_ok(&GENERAL_INLINE.replace("triangle_inequality: false,", ""));
        let e = Model::from_spec(&strict).expect_err("the pelvis breaks the triangle inequality");
        assert!(
            e.iter().any(|d| d.message.contains("triangle inequality")),
            "{e:?}"
        );
        // And a change in the inline text is a change in the model.
        let (other, _) = parse_ok(&GENERAL_INLINE.replace("scale: 1.05", "scale: 1.06"));
        assert_ne!(model_without_spans(&other), mb);
    }

    /// The source text under index span `s` of a spec read from `text`.
    fn token_at<'t>(text: &'t str, spec: &Spec, spans: &[TokenSpan], s: Span) -> &'t str {
        located(text.trim_start(), spans[spec.span.start], spans[s.start])
            .expect("the tests enable proc-macro2's span-locations")
    }

    /// The syntax errors of `text`, each with the source text under it.
    fn errors_at(text: &str) -> Vec<(String, String)> {
        let ts = TokenStream::from_str(text).expect("tokenizes");
        let first = ts.clone().into_iter().next().unwrap().span();
        let e = parse_inline(ts).expect_err("a syntax error");
        e.into_iter()
            .map(|e| {
                let at = located(text.trim_start(), first, e.span())
                    .expect("the tests enable proc-macro2's span-locations");
                (e.to_string(), at.to_string())
            })
            .collect()
    }

    #[test]
    fn general_joint_spans_point_at_their_tokens() {
        let text = GENERAL_INLINE;
        let (spec, spans) = parse_ok(text);
        let at = |s: Span| token_at(text, &spec, &spans, s);
        let knee = spec.segments[2].joint.as_ref().unwrap();
        assert_eq!(at(knee.name.span), "knee");
        assert_eq!(
            at(knee.dofs.as_ref().unwrap().span),
            "[knee_angle, knee_slide]"
        );
        let g = knee.general.as_ref().unwrap();
        assert_eq!(at(g.span), "step");
        let frame = g.frame.as_ref().unwrap();
        assert_eq!(at(frame.origin.span), "[0.0, -0.4, 0.0]");
        assert_eq!(at(frame.orientation.span), "[0.0, 0.0, 0.05]");
        let spline = &g.steps[0];
        assert_eq!(at(spline.axis.span), "[1.0, 0.0, 0.0]");
        assert_eq!(at(spline.dof.as_ref().unwrap().span), "knee_angle");
        assert_eq!(at(spline.scale.as_ref().unwrap().span), "1.05");
        let Some(FunctionSpec::Spline { x, y }) = spline.function.as_ref().map(|f| &f.value) else {
            panic!("{spline:?}")
        };
        assert_eq!(at(x.span), "[-2.0, -1.0, 0.0, 0.2]");
        assert_eq!(at(y.span), "[-0.003, 0.004, 0.001, -0.005]");
        let hip = spec.segments[1]
            .joint
            .as_ref()
            .unwrap()
            .general
            .as_ref()
            .unwrap();
        assert_eq!(at(hip.steps[0].value.as_ref().unwrap().span), "0.01");
        assert_eq!(
            at(hip.steps[1].function.as_ref().unwrap().span),
            "[0.002, -0.001, 0.0005]"
        );
        // The frame's missing origin stands at the frame, as the TOML form's.
        let child = hip.child_frame.as_ref().unwrap();
        assert_eq!(child.origin.span, child.span);
        assert_eq!(at(child.span), "{ orientation: [0.0, 0.05, 0.0] }");
        assert_eq!(at(spec.triangle_inequality.as_ref().unwrap().span), "false");
    }

    #[test]
    fn general_joint_validation_errors_stand_under_their_tokens() {
        // What the syntax allows but the model does not: the same messages as the TOML form,
        // at the token.
        let cases: &[(&str, &str, &str, &str)] = &[
            (
                "spline: { x: [-2.0, -1.0, 0.0, 0.2], y: [-0.003, 0.004, 0.001, -0.005] }",
                "spline: { x: [-2.0, -1.0, 0.0, 0.2], y: [-0.003, 0.004, 0.001] }",
                "the spline of a step of joint `knee` has 4 knots `x` but 3 values `y`",
                "[-0.003, 0.004, 0.001]",
            ),
            (
                "x: [-2.0, -1.0, 0.0, 0.2]",
                "x: [-2.0, 0.0, -1.0, 0.2]",
                "the knots of the spline of a step of joint `knee` do not increase at `x[2]`",
                "[-2.0, 0.0, -1.0, 0.2]",
            ),
            (
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle }",
                "step { rotate: [0.0, 0.0, 0.0], dof: knee_angle }",
                "the axis of a step of joint `knee` is zero",
                "[0.0, 0.0, 0.0]",
            ),
            (
                "dof: knee_slide }",
                "dof: knee_slid }",
                "`knee_slid` is not a DOF of joint `knee`",
                "knee_slid",
            ),
            (
                "linear: [0.8, 0.1]",
                "linear: [0.8, 0.1, 0.0]",
                "`linear` of a step of joint `hip` has 3 numbers",
                "[0.8, 0.1, 0.0]",
            ),
            (
                "polynomial: [0.002, -0.001, 0.0005]",
                "polynomial: []",
                "`polynomial` of a step of joint `hip` has 0 coefficients",
                "[]",
            ),
            (
                "translate: [0, 1, 0], value: 0.01",
                "translate: [0, 1, 0], value: 0.01, dof: hip_flexion",
                "a step of joint `hip` has both `dof = \"hip_flexion\"` and `value`",
                "0.01",
            ),
            (
                "step { rotate: [1.0, 0.0, 0.0], value: 0.15 }",
                "step { rotate: [1.0, 0.0, 0.0], linear: [1.0, 0.0] }",
                "a step of joint `ankle` has a function but no `dof`",
                "[1.0, 0.0]",
            ),
            (
                "dofs: [knee_angle, knee_slide]",
                "dofs: [knee_angle, knee_slide, knee_extra]",
                "DOF `knee_extra` of joint `knee` moves no step",
                "knee_extra",
            ),
            (
                "orientation: [0.0, 0.0, 0.05] },\n        step {",
                "orientation: [0.0, 0.0, 5e3] },\n        step {",
                "joint `knee`",
                "[0.0, 0.0, 5e3]",
            ),
        ];
        for (from, to, message, token) in cases {
            assert!(GENERAL_INLINE.contains(from), "{from}");
            let text = GENERAL_INLINE.replacen(from, to, 1);
            let (spec, spans) = parse_ok(&text);
            let errors = Model::from_spec(&spec).expect_err(message);
            let d = errors
                .iter()
                .find(|d| d.message.contains(message))
                .unwrap_or_else(|| panic!("{message}: {errors:?}"));
            let span = d.span.expect("a place");
            assert_eq!(token_at(&text, &spec, &spans, span), *token, "{message}");
        }
        // The same message as the TOML form's for the same mistake.
        let toml = toml_spec(&GENERAL_TOML.replace(
            "y = [-0.003, 0.004, 0.001, -0.005]",
            "y = [-0.003, 0.004, 0.001]",
        ));
        let (inline, _) = parse_ok(&GENERAL_INLINE.replace(
            "y: [-0.003, 0.004, 0.001, -0.005]",
            "y: [-0.003, 0.004, 0.001]",
        ));
        let text = |spec: &Spec| -> Vec<(String, Option<String>)> {
            Model::from_spec(spec)
                .expect_err("mismatched")
                .into_iter()
                .map(|d| (d.message, d.hint))
                .collect()
        };
        assert_eq!(text(&inline), text(&toml));
    }

    #[test]
    fn general_joint_syntax_errors_stand_under_their_tokens() {
        let step = "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle }";
        // What is replaced, by what, and the errors: each message and the text under it.
        type Case = (
            &'static str,
            &'static str,
            &'static [(&'static str, &'static str)],
        );
        let cases: &[Case] = &[
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, colour: 1 }",
                &[(
                    "unknown key `colour` in a step of joint `knee`; the keys are rotate, translate, dof, value, linear, polynomial, spline, scale",
                    "colour",
                )],
            ),
            (
                step,
                "step { rotate: [0.0, 1.0], dof: knee_angle }",
                &[(
                    "`rotate` must have 3 components, found 2; write it as [x, y, z]",
                    "[0.0, 1.0]",
                )],
            ),
            (
                step,
                "step { rotate: Z, dof: knee_angle }",
                &[("expected `[x, y, z]`", "Z")],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], translate: [1.0, 0.0, 0.0], dof: knee_angle }",
                &[(
                    "a step of joint `knee` both rotates and translates; one step is one rotation or one translation: split it in two",
                    "translate",
                )],
            ),
            (
                step,
                "step { dof: knee_angle }",
                &[(
                    "a step of joint `knee` has no `rotate`; a step is `rotate: [x, y, z]` (an axis) or `translate: [x, y, z]`",
                    "step",
                )],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, linear: [1.0, 0.0], polynomial: [0.0, 1.0] }",
                &[(
                    "a step of joint `knee` has two functions; give one of `linear`, `polynomial`, `spline`",
                    "polynomial",
                )],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, cubic: [0.0, 1.0] }",
                &[(
                    "unknown key `cubic` in a step of joint `knee`; the keys are rotate, translate, dof, value, linear, polynomial, spline, scale",
                    "cubic",
                )],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, spline: [0.0, 1.0] }",
                &[(
                    "expected the spline's knots and values in braces: `spline: { x: [..], y: [..] }`",
                    "[",
                )],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, linear: { slope: 1.0 } }",
                &[("expected `[slope, intercept]`", "{")],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, spline: { x: [0.0, 1.0], z: [0.0, 1.0] } }",
                &[
                    ("unknown key `z` in `spline`; the keys are x, y", "z"),
                    (
                        "`spline` has no `y`; a spline has knots `x` and values `y`, as many of each",
                        "spline",
                    ),
                ],
            ),
            (
                step,
                "step { rotate: [0.0, 0.0, 1.0], dof: knee_angle, scale: 2, scale: 3 }",
                &[(
                    "duplicate `scale` in a step of joint `knee`; give it once",
                    "scale",
                )],
            ),
            (
                step,
                "step: { rotate: [0.0, 0.0, 1.0], dof: knee_angle }",
                &[(
                    "a step is written without a colon: `step { rotate: [x, y, z], dof: NAME }`",
                    "step",
                )],
            ),
            (
                "dofs: [knee_angle, knee_slide],",
                "axes: XYZ,",
                &[
                    (
                        "`axes` in general joint `knee`; a general joint places its child by `frame`, its steps and `child_frame`: remove `axes` and `origin`, or write a joint about the segment axes as `joint NAME: AXES at [x, y, z] (dof, ...)`",
                        "axes",
                    ),
                    (
                        "joint `knee` has no `dofs`; the joint's DOFs, in order: `dofs: [knee_angle]` (`[]` for none)",
                        "knee",
                    ),
                ],
            ),
            (
                "dofs: [knee_angle, knee_slide],",
                "dof: [knee_angle, knee_slide],",
                &[
                    (
                        "unknown key `dof` in joint `knee`; the keys are dofs, frame, child_frame, step",
                        "dof",
                    ),
                    (
                        "joint `knee` has no `dofs`; the joint's DOFs, in order: `dofs: [knee_angle]` (`[]` for none)",
                        "knee",
                    ),
                ],
            ),
            (
                "frame: { origin: [0.0, -0.4, 0.0], orientation: [0.0, 0.0, 0.05] }",
                "frame: { origin: [0.0, -0.4, 0.0], orientaton: [0.0, 0.0, 0.05] }",
                &[(
                    "unknown key `orientaton` in `frame`; the keys are origin, orientation",
                    "orientaton",
                )],
            ),
            (
                "frame: { origin: [0.0, -0.4, 0.0], orientation: [0.0, 0.0, 0.05] }",
                "frame: [0.0, -0.4, 0.0]",
                &[(
                    "expected `{ origin: [x, y, z], orientation: [a, b, c] }` after `frame`",
                    "[",
                )],
            ),
            (
                "joint knee {",
                "joint knee = {",
                &[("expected `:` or curly braces", "=")],
            ),
            (
                "triangle_inequality: false,",
                "triangle_inequality: no,",
                &[(
                    "`triangle_inequality` must be a boolean: `triangle_inequality: false` accepts inertias that break the triangle inequality, as OpenSim does",
                    "no",
                )],
            ),
        ];
        for (from, to, expected) in cases {
            assert!(GENERAL_INLINE.contains(from), "{from}");
            let text = GENERAL_INLINE.replacen(from, to, 1);
            let got = errors_at(&text);
            let expected: Vec<(String, String)> = expected
                .iter()
                .map(|(m, t)| (m.to_string(), t.to_string()))
                .collect();
            assert_eq!(got, expected, "{to}");
        }
        // Several mistakes at once, and reading goes on after each.
        let text = GENERAL_INLINE
            .replacen(step, "step { rotate: [0.0, 1.0], dof: knee_angle }", 1)
            .replace("value: 0.15", "valu: 0.15")
            .replace("mass: 3.4,", "mass: 3.4, colour: red,");
        let got: Vec<String> = errors_at(&text).into_iter().map(|(_, at)| at).collect();
        assert_eq!(got, ["colour", "[0.0, 1.0]", "valu"]);
    }

    #[test]
    fn no_input_panics_the_general_joint_reader() {
        // Every prefix of the text cut at a token, and every token dropped in turn: an error
        // or a spec, never a panic.
        let tokens: Vec<TokenTree> = TokenStream::from_str(GENERAL_INLINE)
            .unwrap()
            .into_iter()
            .collect();
        fn flatten(tokens: &[TokenTree], out: &mut Vec<String>) {
            for t in tokens {
                match t {
                    TokenTree::Group(g) => {
                        let (open, close) = match g.delimiter() {
                            proc_macro2::Delimiter::Brace => ("{", "}"),
                            proc_macro2::Delimiter::Bracket => ("[", "]"),
                            proc_macro2::Delimiter::Parenthesis => ("(", ")"),
                            proc_macro2::Delimiter::None => ("", ""),
                        };
                        out.push(open.to_string());
                        let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                        flatten(&inner, out);
                        out.push(close.to_string());
                    }
                    t => out.push(t.to_string()),
                }
            }
        }
        let mut words = Vec::new();
        flatten(&tokens, &mut words);
        let mut tried = 0;
        for k in 0..words.len() {
            let mut w = words.clone();
            w.remove(k);
            for text in [w.join(" "), words[..k].join(" ")] {
                // Dropping a bracket leaves text that does not tokenize: not ours to read.
                if let Ok(ts) = TokenStream::from_str(&text) {
                    tried += 1;
                    if let Ok((spec, _)) = parse_inline(ts) {
                        let _ = Model::from_spec(&spec);
                    }
                }
            }
        }
        assert!(tried > words.len() / 2, "{tried} of {}", words.len());
    }
}
