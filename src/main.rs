//! The `shipland` command line: `run`, `compare`, `bench`, `preset`.

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use shipland::metrics::{self, Summary};
use shipland::output;
use shipland::scenario::{ControllerKind, PRESET_NAMES, Scenario};
use shipland::sim;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "shipland",
    version,
    about = "Simulate, control and show a UAV landing on a moving ship deck in severe wind gusts"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Clone)]
struct ScenarioArgs {
    /// A built-in scenario (default: paper).
    #[arg(long, conflicts_with = "scenario")]
    preset: Option<String>,
    /// A scenario TOML file.
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
}

impl ScenarioArgs {
    fn load(&self) -> Result<Scenario> {
        let mut s = match (&self.preset, &self.scenario) {
            (_, Some(path)) => Scenario::from_file(path)?,
            (Some(name), None) => Scenario::preset(name)?,
            (None, None) => Scenario::preset("paper")?,
        };
        if let Some(seed) = self.seed {
            s.simulation.seed = seed;
        }
        Ok(s)
    }
}

fn parse_controller(s: &str) -> Result<ControllerKind, String> {
    ControllerKind::from_name(s).ok_or_else(|| {
        format!(
            "unknown controller `{s}`: choose one of {}",
            ControllerKind::ALL.map(|k| k.name()).join(", ")
        )
    })
}

#[derive(Subcommand)]
enum Command {
    /// Fly one landing and write trajectory.csv and summary.json.
    Run {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Controller (default: the scenario's).
        #[arg(long, value_parser = parse_controller)]
        controller: Option<ControllerKind>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Fly the scenario with smc-dob, smc and pid and print a markdown table of their figures.
    Compare {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Also write each controller's trajectory.csv and summary.json under this folder, and compare.md.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Measure the speed of one landing (whole run, and the raw step rate).
    Bench {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Controller (default: the scenario's).
        #[arg(long, value_parser = parse_controller)]
        controller: Option<ControllerKind>,
        /// Repetitions (the best is reported).
        #[arg(long, default_value_t = 5)]
        repeat: u32,
        /// Write the figures as JSON to this file.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Draw the landing in 3D (headless): DIR/scene.png, and with --video DIR/landing.mp4.
    #[cfg(feature = "render")]
    Render {
        #[command(flatten)]
        scenario: ScenarioArgs,
        /// Controller (default: the scenario's).
        #[arg(long, value_parser = parse_controller)]
        controller: Option<ControllerKind>,
        /// Camera: overview (the whole approach, with a deck inset), chase (behind the UAV), deck.
        #[arg(long, default_value = "overview")]
        camera: String,
        /// Image width in pixels.
        #[arg(long, default_value_t = 1920)]
        width: u32,
        /// Image height in pixels.
        #[arg(long, default_value_t = 1080)]
        height: u32,
        /// Instant of the still, in seconds (default: the end of the run).
        #[arg(long)]
        time: Option<f64>,
        /// Also write the landing as a video (DIR/landing.mp4 through ffmpeg).
        #[arg(long)]
        video: bool,
        /// Video format: mp4 (ffmpeg) or png (a frame sequence in DIR/frames/, no ffmpeg needed).
        #[arg(long)]
        video_format: Option<String>,
        /// Video frame rate.
        #[arg(long, default_value_t = 30)]
        fps: u32,
        /// Also draw the still N more times and print the frame rate (render + readback).
        #[arg(long)]
        bench_frames: Option<u32>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print a built-in scenario's TOML (a starting point for your own).
    Preset {
        /// The preset's name.
        #[arg(default_value = "paper")]
        name: String,
    },
}

fn fly(s: &Scenario, kind: ControllerKind) -> Result<(sim::Run, Summary)> {
    let run = sim::run(s, kind)?;
    let summary = metrics::summarize(&run, s.simulation.seed);
    Ok((run, summary))
}

fn print_summary(s: &Summary) {
    match &s.touchdown {
        Some(t) => println!(
            "{}: {} at t = {:.2} s, touchdown error {:.3} m (long {:+.3}, lat {:+.3}), sink rate {:.3} m/s, max tracking error {:.3} m",
            s.controller,
            s.outcome.name(),
            t.time_s,
            t.position_error_m,
            t.longitudinal_error_m,
            t.lateral_error_m,
            t.sink_rate_mps,
            s.tracking.max_error_m
        ),
        None => println!(
            "{}: {} (no touchdown), max tracking error {:.3} m",
            s.controller,
            s.outcome.name(),
            s.tracking.max_error_m
        ),
    }
    if let Some(r) = &s.reason {
        println!("  {r}");
    }
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = real_main(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            controller,
            out,
        } => {
            let s = scenario.load()?;
            let kind = controller.unwrap_or(s.controller.kind);
            let (run, summary) = fly(&s, kind)?;
            output::prepare_dir(&out)?;
            output::write_run(&out, &run.samples, &summary)?;
            print_summary(&summary);
            println!("wrote {}/trajectory.csv and summary.json", out.display());
        }
        Command::Compare { scenario, out } => {
            let s = scenario.load()?;
            let mut summaries = Vec::new();
            let mut runs = Vec::new();
            for kind in ControllerKind::ALL {
                let (run, summary) = fly(&s, kind)?;
                summaries.push(summary);
                runs.push(run);
            }
            let table = metrics::comparison_table(&summaries);
            if let Some(dir) = out {
                output::prepare_dir(&dir)?;
                for (run, summary) in runs.iter().zip(&summaries) {
                    let sub = dir.join(run.controller.name());
                    output::prepare_dir(&sub)?;
                    output::write_run(&sub, &run.samples, summary)?;
                }
                output::write_atomic(&dir.join("compare.md"), table.as_bytes())?;
            }
            print!("{table}");
        }
        Command::Bench {
            scenario,
            controller,
            repeat,
            json,
        } => {
            let s = scenario.load()?;
            let kind = controller.unwrap_or(s.controller.kind);
            if repeat == 0 {
                bail!("--repeat must be at least 1");
            }
            let mut best_run = f64::INFINITY;
            let mut best_steps = f64::INFINITY;
            let mut sim_time = 0.0;
            let mut steps = 0;
            for _ in 0..repeat {
                let t0 = Instant::now();
                let run = sim::run(&s, kind)?;
                let summary = metrics::summarize(&run, s.simulation.seed);
                let csv = output::trajectory_csv(&run.samples);
                std::hint::black_box((&summary, &csv));
                best_run = best_run.min(t0.elapsed().as_secs_f64());
                sim_time = run.sim_time_s;
                steps = run.steps;
                let t1 = Instant::now();
                let mut sim = sim::Sim::new(&s, kind)?;
                while !sim.finished() {
                    sim.step();
                }
                best_steps = best_steps.min(t1.elapsed().as_secs_f64());
            }
            let report = serde_json::json!({
                "scenario": s.name,
                "controller": kind.name(),
                "sim_time_s": sim_time,
                "physics_steps": steps,
                "landing_wall_s": best_run,
                "real_time_factor": sim_time / best_run,
                "step_rate_hz": steps as f64 / best_steps,
                "step_time_us": best_steps * 1e6 / steps as f64,
                "repeat": repeat,
            });
            println!("{}", serde_json::to_string_pretty(&report)?);
            if let Some(path) = json {
                output::write_atomic(&path, format!("{report:#}\n").as_bytes())
                    .with_context(|| format!("writing {}", path.display()))?;
            }
        }
        #[cfg(feature = "render")]
        Command::Render {
            scenario,
            controller,
            camera,
            width,
            height,
            time,
            video,
            video_format,
            fps,
            bench_frames,
            out,
        } => {
            let req = shipland::render::RenderRequest {
                camera,
                width,
                height,
                time_s: time,
                video,
                video_format,
                fps,
                bench_frames,
            };
            req.check()?;
            let s = scenario.load()?;
            let kind = controller.unwrap_or(s.controller.kind);
            let t0 = Instant::now();
            let run = sim::run(&s, kind)?;
            let report = shipland::render::render_to_dir(&s, &run, &req, &out)?;
            println!("adapter: {}", report.adapter);
            for (label, (n, wall)) in ["4x MSAA (scene.png)", "no MSAA (video)"]
                .iter()
                .zip(report.bench.iter().flatten())
            {
                println!(
                    "{n} frames {width}x{height}, {label}, in {wall:.3} s: {:.1} frames/s, {:.2} ms a frame (render + readback)",
                    *n as f64 / wall,
                    wall * 1e3 / *n as f64
                );
            }
            if let (Some((n, wall)), Some(len)) = (report.video_frames, report.video_s) {
                println!(
                    "video: {n} frames ({len:.2} s at {fps} fps) drawn in {wall:.2} s, {:.2}x real time",
                    len / wall
                );
            }
            for f in &report.files {
                println!("wrote {}", f.display());
            }
            println!("total {:.2} s", t0.elapsed().as_secs_f64());
        }
        Command::Preset { name } => {
            if !PRESET_NAMES.contains(&name.as_str()) {
                bail!(
                    "unknown preset `{name}`: the built-in presets are {}",
                    PRESET_NAMES.join(", ")
                );
            }
            print!("{}", shipland::scenario::PAPER_TOML);
        }
    }
    Ok(())
}
