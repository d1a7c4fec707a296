// Sine and cosine of one angle together, for the generated code (emitted into it verbatim).
//
// The method of fdlibm (Sun Microsystems, 1993) as refined in musl: the angle is reduced by
// multiples of pi/2 with a three-part Cody-Waite split of pi/2, then the sine and cosine
// kernels on [-pi/4, pi/4] (minimax polynomials of degree 13 and 14), both under 1 ulp. The
// constants are fdlibm's, written in their shortest round-trip form. One
// reduction serves both results and the whole function inlines, which makes it several times
// faster than two library calls. Angles beyond 2^20 pi/2 go to `large_sin_cos`.

/// Sine and cosine of `x`, each within 1 ulp.
#[inline(always)]
fn sin_cos_f64(x: f64) -> (f64, f64) {
    const INV_PIO2: f64 = core::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_6;
    const PIO2_1T: f64 = 6.077_100_506_506_192e-11;
    const PIO2_2: f64 = 6.077_100_506_303_966e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_6e-21;
    const PIO2_3: f64 = 2.022_266_248_711_166_5e-21;
    const PIO2_3T: f64 = 8.478_427_660_368_9e-32;
    const PIO4: f64 = core::f64::consts::FRAC_PI_4;
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if ix < 0x3e50_0000 {
        // |x| < 2^-26: sin x = x and cos x = 1 to the last bit (and the sign of zero kept).
        return (x, 1.0);
    }
    if ix >= 0x4139_21fb {
        // |x| >= 2^20 pi/2, infinities and NaN.
        return large_sin_cos(x);
    }
    if x.abs() <= PIO4 {
        // |x| <= pi/4 (the double nearest it): the reduction below would give n = 0, y0 = x
        // and y1 = 0 exactly, so skipping it changes no bit (lanes of angles on both sides of
        // pi/4 run it, one path). fdlibm's test of the high word alone would also take angles
        // up to 2.4e-7 above pi/4 here, which the reduction maps to n = 1.
        return (sin_kernel(x, 0.0), cos_kernel(x, 0.0));
    }
    // n = round(x / (pi/2)); y0 + y1 = x - n pi/2 to about 118 or 151 bits.
    let mut f = x * INV_PIO2 + TO_INT - TO_INT;
    let mut n = f as i32;
    let mut r = x - f * PIO2_1;
    let mut w = f * PIO2_1T;
    if r - w < -PIO4 {
        n -= 1;
        f -= 1.0;
        r = x - f * PIO2_1;
        w = f * PIO2_1T;
    } else if r - w > PIO4 {
        n += 1;
        f += 1.0;
        r = x - f * PIO2_1;
        w = f * PIO2_1T;
    }
    let mut y0 = r - w;
    let ex = (ix >> 20) as i32;
    let exponent = |y: f64| ((y.to_bits() >> 52) & 0x7ff) as i32;
    if ex - exponent(y0) > 16 {
        let t = r;
        w = f * PIO2_2;
        r = t - w;
        w = f * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        if ex - exponent(y0) > 49 {
            let t = r;
            w = f * PIO2_3;
            r = t - w;
            w = f * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    let (s, c) = (sin_kernel(y0, y1), cos_kernel(y0, y1));
    match n & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin(x + y) for |x + y| <= pi/4, `y` the tail of a reduced angle.
#[inline(always)]
fn sin_kernel(x: f64, y: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_2e-1;
    const S2: f64 = 8.333_333_333_322_49e-3;
    const S3: f64 = -1.984_126_982_985_795e-4;
    const S4: f64 = 2.755_731_370_707_006_8e-6;
    const S5: f64 = -2.505_076_025_340_686_3e-8;
    const S6: f64 = 1.589_690_995_211_55e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// cos(x + y) for |x + y| <= pi/4.
#[inline(always)]
fn cos_kernel(x: f64, y: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_66e-2;
    const C2: f64 = -1.388_888_888_887_411e-3;
    const C3: f64 = 2.480_158_728_947_673e-5;
    const C4: f64 = -2.755_731_435_139_066_3e-7;
    const C5: f64 = 2.087_572_321_298_175e-9;
    const C6: f64 = -1.135_964_755_778_819_5e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}
