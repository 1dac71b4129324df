//! How reproducible is the top-plate pressure of a small bed? (docs/dem.md,
//! "Like-for-like cross-validation"). Ignored by default; run by
//! `scripts/dem-spread.sh RUNDIR SPEED_SCALE DT...`.
//!
//! Calenders the degree-0 packing of `CALSIM_SPREAD_RUN` (a run directory whose DEM
//! stage finished) natively under `workflow::crossval::like_for_like_case`, once per
//! time step in `CALSIM_SPREAD_DT` (comma-separated, e.g. time steps that differ in
//! the last digit), at `dem.speed_scale = CALSIM_SPREAD_SPEED`, and prints the
//! pressure at each degree (`dem::pressure::degree_pressure`). With
//! `CALSIM_SPREAD_LIGGGHTS=1` LIGGGHTS calenders the same bed at the first time step.

use calsim::model::Packing;

#[test]
#[ignore = "study: run scripts/dem-spread.sh"]
fn pressure_spread_under_time_step_perturbations() {
    let run = std::path::PathBuf::from(
        std::env::var("CALSIM_SPREAD_RUN").expect("set CALSIM_SPREAD_RUN to a run directory"),
    );
    let path = run.join("case.resolved.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut case = calsim::case::parse_case(&text, &path).unwrap().case;
    if let Ok(s) = std::env::var("CALSIM_SPREAD_SPEED") {
        case.dem.speed_scale = s.parse().unwrap();
    }
    let first = case.calendering.degrees_pct[0];
    let settled: Packing = serde_json::from_str(
        &std::fs::read_to_string(run.join(format!(
            "dem/packing-{}.json",
            calsim::workflow::rundir::format_degree(first)
        )))
        .unwrap(),
    )
    .unwrap();
    let dts: Vec<f64> = std::env::var("CALSIM_SPREAD_DT")
        .unwrap_or_else(|_| "0".into())
        .split(',')
        .map(|s| s.trim().parse().unwrap())
        .collect();
    let line = |who: &str, dt: f64, p: &[Packing]| {
        let v: Vec<String> = p
            .iter()
            .map(|k| format!("{} %: {:.4e}", k.degree_pct, k.top_pressure_pa))
            .collect();
        println!("{who} dt {dt:e} s: pressure {}", v.join(", "));
    };
    for (i, dt) in dts.iter().enumerate() {
        let mut c = case.clone();
        c.dem.timestep_s = *dt;
        let c = calsim::workflow::crossval::like_for_like_case(&c).unwrap();
        let p = calsim::dem::DemParams::from_case(&c);
        let out = calsim::dem::calender_from(&p, &settled, &mut |_| {}).unwrap();
        line("native", out.info.timestep_s, &out.packings);
        if i == 0 && std::env::var("CALSIM_SPREAD_LIGGGHTS").is_ok_and(|v| v == "1") {
            let lp = calsim::engine::liggghts::LiggghtsParams::from_case(&c).unwrap();
            let dir = tempfile::tempdir().unwrap();
            let lig = calsim::engine::liggghts::calender_from(
                &lp,
                &settled,
                &dir.path().join("liggghts"),
                dir.path(),
                &mut |_, _| {},
            )
            .unwrap();
            line("liggghts", lp.timestep_s, &lig.packings);
        }
    }
}
