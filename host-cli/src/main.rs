//! `nartplan`: the command line of nartplan (FORMATS.md).

use std::io::Write as _;
use std::process::ExitCode;

use clap::{CommandFactory as _, FromArgMatches as _, Parser, Subcommand};
use nartplan_cli::cmd::{
    eval, experiment, export, grid, link, pack, plan, render, replan, simulate,
};

/// Mission planning for sparse, cooperative UAV teams.
#[derive(Parser, Debug)]
#[command(name = "nartplan", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Link budget of a radio at given distances (SPEC 6).
    #[command(
        override_usage = "nartplan link --radio <PROFILE|FILE> [--distance <M>...] [--json]\n       nartplan link --list [--json]"
    )]
    Link(link::LinkArgs),
    /// List the built-in radio profiles with their sources.
    Profiles(link::ProfilesArgs),
    /// Evaluate a plan of a mission: J, E, TPOC, EP, ETR, EART, ETAK, EIK.
    Eval(eval::EvalArgs),
    /// Optimise a mission's paths (simulated annealing, SPEC 11) and write the plan.
    Plan(plan::PlanArgs),
    /// Replan the rest of a plan at a rendezvous of the UAVs at step s0 (lost UAVs, updated POC).
    Replan(replan::ReplanArgs),
    /// Fly a plan many times (Monte Carlo): target, detections, shadowed links, lost UAVs.
    Simulate(simulate::SimulateArgs),
    /// Run the paper's experiments: use cases, ablation, weights (SPEC 14, 15).
    Experiment(experiment::ExperimentArgs),
    /// Pack a mission (TOML) or a plan (JSON) into a binary radio message.
    Pack(pack::PackArgs),
    /// Unpack a binary message into a mission (TOML), plan (JSON) or knowledge snapshot (JSON).
    Unpack(pack::UnpackArgs),
    /// Draw a plan on its POC map (SVG): paths, exchanges, entities, legend, scale, metrics.
    Render(render::RenderArgs),
    /// Plot every agent's VoM, CSI and EAK over the mission (SVG), exchanges marked.
    Plot(render::PictureArgs),
    /// Write one mission per UAV for ground-control software (QGroundControl .plan or QGC WPL 110).
    Export(export::ExportArgs),
    /// Make a mission file from a map: a GeoJSON or QGroundControl .plan area, no-fly zones, a POC.
    Grid(grid::GridArgs),
}

/// `cmd` with every option that takes a value taking a negative number
/// after a space too (`--t-end -1`, `--budget -5`), so the value reaches its
/// own check and error instead of being read as an unknown option.
fn negative_numbers(cmd: clap::Command) -> clap::Command {
    cmd.mut_args(|a| match a.get_action().takes_values() {
        true => a.allow_negative_numbers(true),
        false => a,
    })
    .mut_subcommands(negative_numbers)
}

fn main() -> ExitCode {
    let matches = negative_numbers(Cli::command()).get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    let result = match &cli.command {
        Command::Link(a) => link::run(a),
        Command::Profiles(a) => link::list_profiles(a.json),
        Command::Eval(a) => eval::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Replan(a) => replan::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Experiment(a) => experiment::run(a),
        Command::Pack(a) => pack::run_pack(a),
        Command::Unpack(a) => pack::run_unpack(a),
        Command::Render(a) => render::run_render(a),
        Command::Plot(a) => render::run_plot(a),
        Command::Export(a) => export::run(a),
        Command::Grid(a) => grid::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // Not eprintln!: it would panic if stderr is closed.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
