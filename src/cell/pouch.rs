//! The cell the chemistry is built into, and its two-node thermal model.
//!
//! - [`CellFormat::Pouch`] (default): the seed's cell is a 10 A h pouch (section 2.7).
//!   The parameter set's electrode pair (its capacity per electrode area) is cut
//!   into sheets of `pouch_height_m` × `pouch_width_m` and stacked; `pairs` =
//!   the nearest integer to `pouch_capacity_ah` / (capacity of one sheet), so the
//!   nominal capacity is `pairs` × sheet capacity. Cell volume = pairs × sheet
//!   area × layer thickness (current collectors, electrodes, separator: the stack,
//!   no packaging); cooling area = both faces, 2 × sheet area (the edges, about
//!   2 % of it for the default, are left out).
//! - [`CellFormat::Set`]: the set's own cell (Chen2020: a 21700 cylinder), one
//!   lumped temperature, surface = mean.
//!
//! Two-node model of the pouch (surface and mean temperature): a quadratic
//! temperature profile through the stack, T(z) = T_c − (T_c − T_s)(z/b)²
//! (half-thickness b, both faces cooled), the polynomial approximation of Lin
//! et al., J. Power Sources 257 (2014) 1–11 (there for a cylinder), here for a
//! slab. Its mean is T_m = T_c − (T_c − T_s)/3 and its face flux
//! 2k(T_c − T_s)/b = 3k(T_m − T_s)/b = h(T_s − T_amb), so
//!
//! T_s − T_amb = (T_m − T_amb) / (1 + Bi/3),   T_c − T_s = 3/2 (T_m − T_s),   Bi = h b / k,
//!
//! and the mean energy balance ρc V dT_m/dt = Q − h A (T_s − T_amb) is the
//! lumped balance with h_eff = h / (1 + Bi/3). Both engines solve that lumped
//! balance with h_eff (PyBaMM: its "Total heat transfer coefficient") and map
//! T_m to T_s and T_c with the same formulas ([`surface_temperature`],
//! [`core_temperature`]). k is the through-thickness conductivity of the layer
//! stack, the series of its layers: k = L / Σ Lᵢ/kᵢ (the set's layer conductivities).

use super::params::CellParams;
use crate::case::cell::{CellCase, CellFormat};
use crate::model::ThermalUsed;

/// Thickness of one electrode pair with its current collectors [m].
pub fn layer_thickness(p: &CellParams) -> f64 {
    p.cc_negative.thickness_m
        + p.negative.thickness_m
        + p.separator_thickness_m
        + p.positive.thickness_m
        + p.cc_positive.thickness_m
}

/// Through-thickness conductivity of one layer [W/(m K)]: the series of its five layers.
pub fn conductivity_through(p: &CellParams) -> f64 {
    let layers = [
        (
            p.cc_negative.thickness_m,
            p.cc_negative.thermal_conductivity_w_m_k,
        ),
        (
            p.negative.thickness_m,
            p.negative.thermal_conductivity_w_m_k,
        ),
        (
            p.separator_thickness_m,
            p.separator_thermal_conductivity_w_m_k,
        ),
        (
            p.positive.thickness_m,
            p.positive.thermal_conductivity_w_m_k,
        ),
        (
            p.cc_positive.thickness_m,
            p.cc_positive.thermal_conductivity_w_m_k,
        ),
    ];
    let resistance: f64 = layers.iter().map(|(l, k)| l / k).sum();
    layer_thickness(p) / resistance
}

/// Build `params` (already coupled to the degree) into the cell `case.format`
/// names: geometry, nominal capacity, cell volume, cooling area and the
/// heat-transfer coefficient the lumped balance sees. Returns what was used.
pub fn apply_format(case: &CellCase, params: &mut CellParams) -> ThermalUsed {
    let h = case.heat_transfer_w_m2_k;
    let l_layer = layer_thickness(params);
    let k = conductivity_through(params);
    match case.format {
        CellFormat::Pouch => {
            let set_area = params.electrode_height_m
                * params.electrode_width_m
                * params.electrodes_in_parallel;
            let per_area = params.nominal_capacity_ah / set_area;
            let sheet = case.pouch_height_m * case.pouch_width_m;
            let pairs = (case.pouch_capacity_ah / (per_area * sheet))
                .round()
                .max(1.0);
            let stack = pairs * l_layer;
            let biot = h * 0.5 * stack / k;
            let h_eff = h / (1.0 + biot / 3.0);
            params.electrode_height_m = case.pouch_height_m;
            params.electrode_width_m = case.pouch_width_m;
            params.electrodes_in_parallel = pairs;
            params.nominal_capacity_ah = pairs * per_area * sheet;
            params.cell_volume_m3 = pairs * sheet * l_layer;
            params.cooling_area_m2 = 2.0 * sheet;
            params.heat_transfer_w_m2_k = h_eff;
            ThermalUsed {
                format: "pouch".into(),
                pairs,
                sheet_area_m2: sheet,
                stack_thickness_m: stack,
                cell_volume_m3: params.cell_volume_m3,
                cooling_area_m2: params.cooling_area_m2,
                heat_transfer_w_m2_k: h,
                conductivity_through_w_m_k: k,
                biot,
                heat_transfer_effective_w_m2_k: h_eff,
            }
        }
        CellFormat::Set => {
            params.heat_transfer_w_m2_k = h;
            ThermalUsed {
                format: "set".into(),
                pairs: params.electrodes_in_parallel,
                sheet_area_m2: params.electrode_height_m * params.electrode_width_m,
                stack_thickness_m: params.electrodes_in_parallel * l_layer,
                cell_volume_m3: params.cell_volume_m3,
                cooling_area_m2: params.cooling_area_m2,
                heat_transfer_w_m2_k: h,
                conductivity_through_w_m_k: k,
                biot: 0.0,
                heat_transfer_effective_w_m2_k: h,
            }
        }
    }
}

/// Face temperature of the two-node model from the mean temperature (any unit offset).
pub fn surface_temperature(t_mean: f64, t_ambient: f64, biot: f64) -> f64 {
    t_ambient + (t_mean - t_ambient) / (1.0 + biot / 3.0)
}

/// Mid-plane (core, hottest) temperature of the two-node model.
pub fn core_temperature(t_mean: f64, t_ambient: f64, biot: f64) -> f64 {
    let ts = surface_temperature(t_mean, t_ambient, biot);
    ts + 1.5 * (t_mean - ts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pouch_is_about_ten_ah_and_the_profile_balances() {
        let case = CellCase::default();
        let mut p = CellParams::chen2020();
        let t = apply_format(&case, &mut p);
        assert_eq!(t.pairs, 7.0);
        assert!(
            (p.nominal_capacity_ah - 9.67).abs() < 0.01,
            "{}",
            p.nominal_capacity_ah
        );
        // Face flux h (T_s − T_a) equals the conduction flux 3k (T_m − T_s)/b.
        let (tm, ta) = (40.0, 25.0);
        let ts = surface_temperature(tm, ta, 0.3);
        let (h, b, k) = (10.0, 0.3 * 1.0 / 10.0, 1.0);
        assert!((h * (ts - ta) - 3.0 * k * (tm - ts) / b).abs() < 1e-12);
        let tc = core_temperature(tm, ta, 0.3);
        assert!((tm - (tc - (tc - ts) / 3.0)).abs() < 1e-12);
    }
}
