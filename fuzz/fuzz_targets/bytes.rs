//! The fuzz input as a stream of draws, shared by the fuzz targets.

/// Reads the fuzz input as a stream; past the end every read returns zero.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data }
    }

    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    pub fn bool(&mut self, one_in: u8) -> bool {
        self.u8().is_multiple_of(one_in)
    }

    pub fn raw_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }

    pub fn raw_usize(&mut self) -> usize {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        usize::from_le_bytes(b)
    }

    /// A value near `typical` most of the time, else raw bits or a special value.
    pub fn value(&mut self, typical: f64) -> f64 {
        const SPECIAL: [f64; 17] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            1e-300,
            1e300,
            0.5,
            1e-12,
            1e12,
            1e36,
            std::f64::consts::FRAC_PI_2,
        ];
        match self.u8() % 8 {
            0..=2 => typical * 2f64.powf((self.u8() as i8) as f64 / 16.0),
            3 => typical * (1.0 + (self.u8() as i8) as f64 * 1e-3),
            4 => self.raw_f64(),
            5 => (self.u8() as i8) as f64,
            _ => SPECIAL[(self.u8() % 17) as usize],
        }
    }

    /// A count argument near `good`: mostly `good` or one off, else a few off, zero,
    /// negative, or one of `far` (the arrays passed are always as long as the count claims,
    /// so `far` stays small enough to allocate).
    pub fn count_in(&mut self, good: i32, far: [i32; 4]) -> i32 {
        match self.u8() % 16 {
            0..=9 => good,
            10 => good + 1,
            11 => good - 1,
            12 => good + (self.u8() % 8) as i32 - 4,
            13 => 0,
            14 => -(self.u8() as i32) - 1,
            _ => far[(self.u8() % 4) as usize],
        }
    }

    /// A length argument (NSTATV, NPROPS): [`Bytes::count_in`] up to 1000.
    pub fn count(&mut self, good: i32) -> i32 {
        self.count_in(good, [i32::MIN, -1, 100, 1000])
    }

    /// A dimension argument (NDI, NSHR, NTENS, nblock): [`Bytes::count_in`] up to 12.
    pub fn dim(&mut self, good: i32) -> i32 {
        self.count_in(good, [i32::MIN, -1, 9, 12])
    }

    /// A 3x3 matrix (as stored): the identity plus a small perturbation (`small` times a
    /// byte in [-1, 1)), a larger one (`medium` times a value near 0.05), or arbitrary entries.
    pub fn deformation(&mut self, small: f64, medium: f64) -> [f64; 9] {
        let mut f = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        match self.u8() % 4 {
            0 | 1 => {
                for x in &mut f {
                    *x += small * ((self.u8() as i8) as f64 / 128.0);
                }
            }
            2 => {
                for x in &mut f {
                    *x += medium * self.value(0.05);
                }
            }
            _ => {
                for x in &mut f {
                    *x = self.value(1.0);
                }
            }
        }
        f
    }
}
