//! [`fmt_num`]: numbers in findings and messages, written the way a user writes them.

/// Format a number the way a user would write it in TOML, rounded to 12 significant
/// digits so that arithmetic noise does not show (30, not 29.999999999999996).
pub fn fmt_num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let v = if v.is_finite() {
        format!("{v:.11e}").parse::<f64>().unwrap_or(v)
    } else {
        v
    };
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let s = format!("{v}");
        s
    } else {
        format!("{v:e}")
    }
}
