//! `seakeep platform ik|fk|dynamics|workspace`: the motion platform's kinematics, inverse
//! dynamics and workspace. Exit 0 when every limit of the platform file holds, 1 when a
//! limit is exceeded, 2 on error.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use seakeep::platform::{self as pf, Platform};
use serde_json::json;

/// Platform commands (`--config` defaults to the paper's platform without limits).
#[derive(Debug, clap::Subcommand)]
pub enum Args {
    /// Inverse kinematics at one pose.
    Ik(IkArgs),
    /// Forward kinematics: the pose of three actuator lengths.
    Fk(FkArgs),
    /// Inverse dynamics along a trajectory CSV; writes OUT.csv and OUT.meta.json.
    Dynamics(DynamicsArgs),
    /// Reachable envelope over a heave grid and, with a trajectory, its needs.
    Workspace(WorkspaceArgs),
}

// The arguments of each command (their help is the command's, above).
#[derive(Debug, clap::Args)]
pub struct IkArgs {
    #[arg(long)]
    config: Option<PathBuf>,
    /// Heave h - h0, m.
    #[arg(long, allow_hyphen_values = true)]
    heave_m: f64,
    #[arg(long, allow_hyphen_values = true)]
    roll_deg: f64,
    #[arg(long, allow_hyphen_values = true)]
    pitch_deg: f64,
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
pub struct FkArgs {
    #[arg(long)]
    config: Option<PathBuf>,
    /// l1,l2,l3 in m.
    #[arg(long, value_delimiter = ',', num_args = 3, required = true)]
    lengths_m: Vec<f64>,
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
pub struct DynamicsArgs {
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long)]
    trajectory: PathBuf,
    #[arg(long)]
    output: PathBuf,
    /// Half-window (samples) of the differentiator used when derivative columns are absent.
    #[arg(long, default_value_t = pf::DEFAULT_SMOOTHING_HALF_WINDOW)]
    smooth_half_window: usize,
    #[arg(long)]
    json: bool,
}

#[derive(Debug, clap::Args)]
pub struct WorkspaceArgs {
    #[arg(long)]
    config: Option<PathBuf>,
    #[arg(long)]
    trajectory: Option<PathBuf>,
    #[arg(long, default_value_t = -0.25, allow_hyphen_values = true)]
    heave_min_m: f64,
    #[arg(long, default_value_t = 0.25, allow_hyphen_values = true)]
    heave_max_m: f64,
    #[arg(long, default_value_t = 0.05)]
    heave_step_m: f64,
    #[arg(long, default_value_t = pf::DEFAULT_SMOOTHING_HALF_WINDOW)]
    smooth_half_window: usize,
    #[arg(long)]
    json: bool,
}

fn load(config: &Option<PathBuf>) -> anyhow::Result<Platform> {
    Ok(config
        .as_deref()
        .map_or_else(|| Ok(Platform::default_paper()), Platform::from_file)?)
}

fn exit(violations: usize) -> ExitCode {
    ExitCode::from(u8::from(violations > 0))
}

fn run_trajectory(
    p: &Platform,
    path: &Path,
    half: usize,
) -> anyhow::Result<(pf::Trajectory, Vec<pf::Sample>)> {
    let traj = pf::read_trajectory_csv(path, half)?;
    if let pf::DerivativeSource::Derived { half_window } = traj.derivatives {
        eprintln!(
            "seakeep: {}: no derivative columns; derived them with a quartic least-squares differentiator over {} samples",
            path.display(),
            2 * half_window + 1
        );
    }
    let mut samples = Vec::new();
    p.run_trajectory(&traj, None, &mut samples)?;
    Ok((traj, samples))
}

/// Runs a platform command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    match args {
        Args::Ik(a) => run_ik(a),
        Args::Fk(a) => run_fk(a),
        Args::Dynamics(a) => run_dynamics(a),
        Args::Workspace(a) => run_workspace(a),
    }
}

/// `platform ik`: inverse kinematics at one pose.
fn run_ik(a: IkArgs) -> anyhow::Result<ExitCode> {
    let IkArgs {
        config,
        heave_m,
        roll_deg,
        pitch_deg,
        json,
    } = a;
    let p = load(&config)?;
    let pose = p.pose_from_heave(heave_m, roll_deg.to_radians(), pitch_deg.to_radians());
    let ik = p.inverse_kinematics(&pose)?;
    let mut violations = Vec::new();
    p.pose_violations(&ik, &mut violations);
    let cond = p.condition_number(&ik);
    if json {
        let out = json!({"pose": pose, "heave_m": heave_m, "legs": ik.legs, "condition_number": cond, "violations": violations});
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for (i, l) in ik.legs.iter().enumerate() {
            println!(
                "leg {}: length {:.6} m, theta {:.4} deg, slider {:.6} m",
                i + 1,
                l.length_m,
                l.theta_rad.to_degrees(),
                l.slider_m
            );
        }
        println!("condition number {cond:.4}");
        violations.iter().for_each(|v| println!("exceeded: {v}"));
    }
    Ok(exit(violations.len()))
}

/// `platform fk`: forward kinematics of three lengths.
fn run_fk(a: FkArgs) -> anyhow::Result<ExitCode> {
    let p = load(&a.config)?;
    let lengths = [a.lengths_m[0], a.lengths_m[1], a.lengths_m[2]];
    let pose = p.forward_kinematics(&lengths, &p.home_pose())?;
    let heave_m = pose.h_m - p.home_height_m();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"pose": pose, "heave_m": heave_m}))?
        );
    } else {
        println!(
            "heave {heave_m:.6} m, roll {:.6} deg, pitch {:.6} deg",
            pose.roll_rad.to_degrees(),
            pose.pitch_rad.to_degrees()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `platform dynamics`: inverse dynamics along a trajectory, written as CSV and JSON.
fn run_dynamics(a: DynamicsArgs) -> anyhow::Result<ExitCode> {
    let p = load(&a.config)?;
    let (traj, samples) = run_trajectory(&p, &a.trajectory, a.smooth_half_window)?;
    pf::write_samples_csv(&a.output, &samples, None)?;
    let needs = p.needs(&samples);
    let meta = json!({"platform": a.config, "trajectory": a.trajectory, "derivatives": traj.derivatives, "needs": needs});
    let meta_path = a.output.with_extension("meta.json");
    std::fs::write(&meta_path, serde_json::to_string_pretty(&meta)?)
        .map_err(|e| anyhow::anyhow!("{}: {e}", meta_path.display()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&meta)?)
    } else {
        println!("{needs}")
    }
    Ok(exit(needs.violations.len()))
}

/// `platform workspace`: the reachable envelope and a trajectory's needs.
fn run_workspace(a: WorkspaceArgs) -> anyhow::Result<ExitCode> {
    let p = load(&a.config)?;
    let envelope = p.envelope_over(a.heave_min_m, a.heave_max_m, a.heave_step_m)?;
    let needs = match &a.trajectory {
        Some(path) => Some(p.needs(&run_trajectory(&p, path, a.smooth_half_window)?.1)),
        None => None,
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"envelope": envelope.rows, "needs": needs}))?
        );
    } else {
        println!("{envelope}");
        needs.iter().for_each(|n| println!("\n{n}"));
    }
    Ok(exit(needs.map_or(0, |n| n.violations.len())))
}
