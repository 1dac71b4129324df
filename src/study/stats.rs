//! Sample statistics over realisations: mean, standard deviation and the 95 %
//! Student-t confidence interval of the mean.
//!
//! The interval is mean ± t₀.₉₇₅,ν · s / √n with ν = n − 1 (Student 1908; e.g.
//! NIST/SEMATECH e-Handbook of Statistical Methods, §7.2.2.1). The t quantile is
//! found by bisection on the Student-t distribution function
//! F(t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½) for t ≥ 0 (Abramowitz & Stegun 26.7.1 with
//! 26.5.27), where I is the regularised incomplete beta function, evaluated by its
//! continued fraction (Abramowitz & Stegun 26.5.8; modified Lentz's method,
//! Press et al., *Numerical Recipes*, 3rd ed., §6.4 and §5.2) with ln Γ from the
//! Lanczos approximation (Numerical Recipes §6.1, g = 5, six terms).

/// Mean, standard deviation and 95 % interval of one property over realisations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of values (blank cells are not counted).
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator); `None` for n < 2.
    pub std: Option<f64>,
    /// Half-width t₀.₉₇₅,n−1 · s / √n of the 95 % interval; `None` for n < 2.
    pub ci95_half: Option<f64>,
}

impl Summary {
    /// Summary of `values` (finite numbers only; others are ignored). `None` when empty.
    pub fn of(values: &[f64]) -> Option<Summary> {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return None;
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        if n < 2 {
            return Some(Summary {
                n,
                mean,
                std: None,
                ci95_half: None,
            });
        }
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let std = var.sqrt();
        let t = student_t_quantile(0.975, (n - 1) as f64);
        Some(Summary {
            n,
            mean,
            std: Some(std),
            ci95_half: Some(t * std / (n as f64).sqrt()),
        })
    }

    /// Lower and upper end of the 95 % interval.
    pub fn ci95(&self) -> Option<(f64, f64)> {
        self.ci95_half.map(|h| (self.mean - h, self.mean + h))
    }
}

/// ln Γ(x) for x > 0 (Lanczos, Numerical Recipes §6.1 `gammln`; |ε| < 2e-10).
fn ln_gamma(x: f64) -> f64 {
    const COF: [f64; 6] = [
        76.180_091_729_471_46,
        -86.505_320_329_416_77,
        24.014_098_240_830_91,
        -1.231_739_572_450_155,
        0.120_865_097_386_617_9e-2,
        -0.539_523_938_495_3e-5,
    ];
    let tmp = x + 5.5;
    let tmp = tmp - (x + 0.5) * tmp.ln();
    let mut ser = 1.000_000_000_190_015;
    let mut y = x;
    for c in COF {
        y += 1.0;
        ser += c / y;
    }
    -tmp + (2.506_628_274_631_000_5 * ser / x).ln()
}

/// Continued fraction of the incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=300 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta function I_x(a, b), 0 ≤ x ≤ 1.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    // The continued fraction converges fast for x < (a+1)/(a+b+2); use the symmetry otherwise.
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// Distribution function of Student's t with `nu` degrees of freedom.
pub fn student_t_cdf(t: f64, nu: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(0.5 * nu, 0.5, nu / (nu + t * t));
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The `p` quantile of Student's t with `nu` degrees of freedom (0.5 ≤ p < 1).
pub fn student_t_quantile(p: f64, nu: f64) -> f64 {
    let mut hi = 1.0;
    while student_t_cdf(hi, nu) < p && hi < 1e12 {
        hi *= 2.0;
    }
    let mut lo = 0.0;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, nu) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-13 * hi {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_closed_forms_and_tables() {
        // ν = 1 (Cauchy): t = tan(π (p − ½)); ν = 2: t = (2p − 1) √(2 / (4 p (1 − p))).
        let p: f64 = 0.975;
        let t1 = (std::f64::consts::PI * (p - 0.5)).tan();
        let t2 = (2.0 * p - 1.0) * (2.0 / (4.0 * p * (1.0 - p))).sqrt();
        assert!((student_t_quantile(p, 1.0) - t1).abs() < 1e-9 * t1);
        assert!((student_t_quantile(p, 2.0) - t2).abs() < 1e-9 * t2);
        // Tabulated two-sided 95 % values (NIST e-Handbook §1.3.6.7.2, 3 decimals).
        for (nu, t) in [(4.0, 2.776), (9.0, 2.262), (30.0, 2.042), (100.0, 1.984)] {
            assert!((student_t_quantile(p, nu) - t).abs() < 6e-4, "ν = {nu}");
        }
    }

    #[test]
    fn summary_of_a_small_sample() {
        let s = Summary::of(&[1.0, 2.0, 3.0, f64::NAN]).unwrap();
        assert_eq!(s.n, 3);
        assert!((s.mean - 2.0).abs() < 1e-15);
        assert!((s.std.unwrap() - 1.0).abs() < 1e-15);
        // t(0.975, 2) · 1 / √3.
        let h = 4.302_652_729_911_275 / 3f64.sqrt();
        assert!((s.ci95_half.unwrap() - h).abs() < 1e-9);
        let one = Summary::of(&[5.0]).unwrap();
        assert_eq!((one.std, one.ci95_half), (None, None));
        assert!(Summary::of(&[]).is_none());
    }
}
