//! `report`, `env-plots` and `deck-predict`: the figures of a scenario, of the environment models and of the deck predictor.

use super::*;

/// `shipland report`.
pub(crate) fn report(args: ReportArgs, quiet: bool) -> Result<()> {
    let ReportArgs {
        scenario,
        controllers,
        format,
        out,
    } = args;
    let s = scenario.load()?;
    let mut kinds = controllers.unwrap_or_else(|| ControllerKind::ALL.to_vec());
    let mut seen = std::collections::HashSet::new();
    kinds.retain(|k| seen.insert(*k));
    let guard = output::OutDir::create(&out)?;
    let report = shipland::report::write_report_as(&out, &s, &kinds, format)?;
    provenance::write(&out, Some(&s), &Manifest::new("report").scenario(&s))?;
    guard.keep();
    if quiet {
        return Ok(());
    }
    for r in &report.runs {
        print_summary(&r.summary);
    }
    for u in &report.uub {
        match u.windows.iter().find(|w| w.name == "approach") {
            Some(a) => outln!(
                "UUB {}: {} (approach: max |s| {:.4} m/s, bound {:.4} m/s; with the estimation error alone {:.4} m/s)",
                u.controller,
                u.verdict(),
                a.max_s_mps,
                a.loop_mismatch.bound_mps,
                a.estimation.bound_mps
            ),
            None => outln!("UUB {}: {}", u.controller, u.verdict()),
        }
        // a bound that fails says where and which part (the approach's numbers alone can all look fine)
        for f in u.failures() {
            outln!("  {f}");
        }
    }
    // the figures written, whatever the scenario adds to the seven of every report (vehicle.png, deck.png, …)
    let figures = report
        .files
        .iter()
        .filter(|f| {
            f.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg"))
        })
        .count();
    outln!(
        "wrote {} files to {}: report.md, report.html and {figures} figures",
        report.files.len(),
        out.display(),
    );
    Ok(())
}

/// `shipland deck-predict`.
pub(crate) fn deck_predict(args: DeckPredictArgs, quiet: bool) -> Result<()> {
    let DeckPredictArgs {
        scenario,
        duration,
        out,
    } = args;
    let s = scenario.load()?;
    let options = shipland::studies::EvaluationOptions {
        duration_s: duration,
        ..Default::default()
    };
    let t0 = Instant::now();
    let e = shipland::studies::evaluate_scenario(&s, &options)?;
    let wall = t0.elapsed().as_secs_f64();
    let guard = output::OutDir::create(&out)?;
    let files = shipland::studies::write_evaluation(&out, &e)?;
    guard.keep();
    if quiet {
        return Ok(());
    }
    use shipland::deck::Channel;
    for c in [Channel::Heave, Channel::Roll, Channel::Pitch] {
        outln!(
            "{}: RMSE/σ {:.3} at 1 s, {:.3} at 3 s, {:.3} at 5 s, {:.3} at 10 s (σ = {:.4} {}, AR order {})",
            c.name(),
            e.ratio_at(c, 1.0),
            e.ratio_at(c, 3.0),
            e.ratio_at(c, 5.0),
            e.ratio_at(c, 10.0),
            e.std[c.index()] * c.unit().1,
            c.unit().0,
            e.orders[c.index()]
        );
    }
    let b = &e.broadcast;
    outln!(
        "{} forecasts over {duration} s of broadcast in {wall:.2} s; broadcast ({}): {} Hz, {} s late, {} lost, \
         heave σ {} m, roll and pitch σ {}°, their rates σ {}°/s",
        e.forecasts,
        if e.broadcast_source == "default" {
            "no [sensors.ship]: a motion reference unit's"
        } else {
            e.broadcast_source
        },
        b.rate_hz,
        b.latency_s,
        b.packet_loss,
        b.heave_sigma_m,
        b.attitude_sigma_deg,
        b.attitude_rate_sigma_degps
    );
    for f in files {
        outln!("wrote {}", f.display());
    }
    Ok(())
}

/// `shipland env-plots`.
pub(crate) fn env_plots(args: EnvPlotsArgs, quiet: bool) -> Result<()> {
    let EnvPlotsArgs { out, scenario } = args;
    let grid_scenario = match &scenario {
        Some(p) => Some(Scenario::from_file(p)?),
        None => None,
    };
    let guard = output::OutDir::create(&out)?;
    let mut lines = shipland::studies::envplot::write_all(&out)?;
    if let Some(s) = &grid_scenario {
        lines.extend(shipland::studies::envplot::airwake_grid::write(s, &out)?);
    }
    provenance::write(&out, None, &Manifest::new("env-plots"))?;
    guard.keep();
    if quiet {
        return Ok(());
    }
    for line in lines {
        outln!("{line}");
    }
    outln!("wrote the environment figures to {}", out.display());
    Ok(())
}
