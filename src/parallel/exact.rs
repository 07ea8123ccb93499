//! Exact floating-point summation: every f64 is an integer multiple of 2^-1074, so a sum of
//! them is an integer held here in 32-bit limbs (with i64 headroom for deferred carries). The
//! value does not depend on the order of additions, which makes global sums bit-identical on
//! any number of ranks.

#[derive(Clone, Debug)]
pub struct ExactSum {
    limbs: Vec<i64>,
    pending: u32,
}

impl Default for ExactSum {
    fn default() -> Self {
        Self::new()
    }
}

/// 2^e as an f64, for e in [-1074, 1023].
fn pow2(e: i32) -> f64 {
    if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

impl ExactSum {
    /// 2046 exponent positions + 53 mantissa bits + carry headroom, in 32-bit limbs.
    pub const LIMBS: usize = 68;

    pub fn new() -> Self {
        ExactSum {
            limbs: vec![0; Self::LIMBS],
            pending: 0,
        }
    }

    #[inline]
    pub fn add(&mut self, x: f64) {
        if x == 0.0 {
            return;
        }
        assert!(x.is_finite(), "ExactSum::add({x}): not finite");
        let bits = x.to_bits();
        let negative = bits >> 63 == 1;
        let exp = ((bits >> 52) & 0x7ff) as usize;
        let frac = bits & ((1u64 << 52) - 1);
        // value = mant * 2^(shift - 1074)
        let (mant, shift) = if exp == 0 {
            (frac, 0)
        } else {
            (frac | (1u64 << 52), exp - 1)
        };
        let limb = shift / 32;
        let wide = (mant as u128) << (shift % 32);
        // Negation without a branch: (part ^ −1) + 1 = −part for a negative x.
        let sign = negative as i64;
        let limbs = &mut self.limbs[limb..limb + 3];
        for (k, l) in limbs.iter_mut().enumerate() {
            let part = ((wide >> (32 * k)) & 0xffff_ffff) as i64;
            *l += (part ^ -sign) + sign;
        }
        self.pending += 1;
        if self.pending >= 1 << 30 {
            self.normalize();
        }
    }

    /// Add another accumulator (e.g. a thread's partial sum).
    pub fn merge(&mut self, other: &ExactSum) {
        self.normalize();
        let o = other.normalized_limbs();
        for (a, b) in self.limbs.iter_mut().zip(o) {
            *a += b;
        }
        self.pending = 1;
        self.normalize();
    }

    fn normalize(&mut self) {
        for k in 0..Self::LIMBS - 1 {
            let carry = self.limbs[k].div_euclid(1 << 32);
            self.limbs[k] -= carry << 32;
            self.limbs[k + 1] += carry;
        }
        self.pending = 0;
    }

    /// Canonical limbs: all in [0, 2^32) except the top one, which carries the sign.
    pub fn normalized_limbs(&self) -> Vec<i64> {
        let mut c = self.clone();
        c.normalize();
        c.limbs
    }

    /// The sum rounded to f64 (deterministic: a function of the exact sum alone).
    pub fn value(&self) -> f64 {
        Self::value_of_limbs(&self.normalized_limbs())
    }

    pub fn value_of_limbs(limbs: &[i64]) -> f64 {
        let carry_out = |l: &mut Vec<i64>| {
            for k in 0..l.len() - 1 {
                let carry = l[k].div_euclid(1 << 32);
                l[k] -= carry << 32;
                l[k + 1] += carry;
            }
        };
        let mut l = limbs.to_vec();
        carry_out(&mut l);
        // A negative sum is a two's-complement tail of full limbs: take the magnitude.
        let negative = *l.last().unwrap() < 0;
        if negative {
            l.iter_mut().for_each(|x| *x = -*x);
            carry_out(&mut l);
        }
        let mut total = 0.0;
        for k in (0..l.len()).rev() {
            if l[k] != 0 {
                let e = 32 * k as i32 - 1074;
                total += if e > 1023 {
                    l[k] as f64 * pow2(1023) * pow2(e - 1023)
                } else {
                    l[k] as f64 * pow2(e)
                };
            }
        }
        if negative {
            -total
        } else {
            total
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sum_is_exact_and_order_independent() {
        let xs = [
            1e16,
            1.0,
            -1e16,
            3.5e-300,
            2.0f64.powi(-1074),
            -7.25,
            1e300,
            -1e300,
        ];
        let mut a = ExactSum::new();
        xs.iter().for_each(|&x| a.add(x));
        let mut b = ExactSum::new();
        xs.iter().rev().for_each(|&x| b.add(x));
        assert_eq!(a.value().to_bits(), b.value().to_bits());
        assert_eq!(a.value(), 1.0 - 7.25 + 3.5e-300);
    }

    #[test]
    fn merge_equals_single_accumulator() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i * 7919) % 1000) as f64 * 1.1e-3 - 0.4)
            .collect();
        let mut whole = ExactSum::new();
        xs.iter().for_each(|&x| whole.add(x));
        let mut left = ExactSum::new();
        let mut right = ExactSum::new();
        xs[..377].iter().for_each(|&x| left.add(x));
        xs[377..].iter().for_each(|&x| right.add(x));
        right.merge(&left);
        assert_eq!(whole.value().to_bits(), right.value().to_bits());
        let naive: f64 = xs.iter().sum();
        assert!((whole.value() - naive).abs() < 1e-10);
    }
}
