//! Numbers in the byte order and float format of the file's processor type.

/// The processor type of a C3D file (parameter-section byte 4: 84, 85 or 86).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// 84: little-endian integers, IEEE floats.
    Intel,
    /// 85: little-endian integers, DEC VAX F floats.
    Dec,
    /// 86: big-endian integers, IEEE floats.
    Mips,
}

impl Processor {
    /// The processor of the code byte, if it is one of 84, 85, 86.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            84 => Some(Self::Intel),
            85 => Some(Self::Dec),
            86 => Some(Self::Mips),
            _ => None,
        }
    }
}

/// Bounds-checked reading of the file's numbers.
#[derive(Clone, Copy)]
pub(crate) struct Bytes<'a> {
    pub data: &'a [u8],
    pub processor: Processor,
}

impl<'a> Bytes<'a> {
    pub fn len(&self) -> usize {
        self.data.len()
    }

    pub fn u8(&self, at: usize) -> Option<u8> {
        self.data.get(at).copied()
    }

    pub fn slice(&self, at: usize, n: usize) -> Option<&'a [u8]> {
        self.data.get(at..at.checked_add(n)?)
    }

    fn two(&self, at: usize) -> Option<[u8; 2]> {
        let s = self.slice(at, 2)?;
        Some([*s.first()?, *s.get(1)?])
    }

    fn four(&self, at: usize) -> Option<[u8; 4]> {
        let s = self.slice(at, 4)?;
        Some([*s.first()?, *s.get(1)?, *s.get(2)?, *s.get(3)?])
    }

    pub fn u16(&self, at: usize) -> Option<u16> {
        let b = self.two(at)?;
        Some(match self.processor {
            Processor::Mips => u16::from_be_bytes(b),
            _ => u16::from_le_bytes(b),
        })
    }

    pub fn i16(&self, at: usize) -> Option<i16> {
        self.u16(at).map(|v| v as i16)
    }

    pub fn f32(&self, at: usize) -> Option<f32> {
        let b = self.four(at)?;
        Some(match self.processor {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_to_f32(b),
        })
    }
}

/// A DEC VAX F float (as stored: two little-endian 16-bit words, the first holding sign,
/// exponent and high fraction) as an IEEE f32: value = ±0.1f × 2^(e−128), 0 when e = 0.
pub(crate) fn dec_to_f32(b: [u8; 4]) -> f32 {
    let [b0, b1, b2, b3] = b;
    let bits = u32::from_le_bytes([b2, b3, b0, b1]);
    let exponent = ((bits >> 23) & 0xff) as i32;
    if exponent == 0 {
        return 0.0;
    }
    let sign = if bits >> 31 == 1 { -1.0 } else { 1.0 };
    let fraction = f64::from(bits & 0x7f_ffff) / f64::from(1u32 << 24);
    (sign * (0.5 + fraction) * 2f64.powi(exponent - 128)) as f32
}
