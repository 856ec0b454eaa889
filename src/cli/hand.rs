//! `graspforge hand`: a hand's joints, ranges, sensors and pairs, or an anthropometric
//! hand of a given length written as a hand file.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::args::SideArg;
use graspforge::hand::{Hand, Side};

#[derive(Args)]
pub struct HandArgs {
    /// A hand id (default-right, default-left) or a hand file (.json, .glb, .gltf).
    #[arg(default_value = "default-right")]
    hand: String,
    /// Build an anthropometric hand of this length instead (wrist crease to the
    /// middle fingertip, metres; the default hand is 0.19).
    #[arg(long)]
    length: Option<f32>,
    /// With --length: which hand.
    #[arg(long, value_enum, default_value_t = SideArg::Right)]
    side: SideArg,
    /// Write the hand file here instead of printing a summary (a `.glb`: the hand
    /// rigged, its skeleton named as WebXR's and its collision geometry as its skin).
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Print the hand file (JSON) instead of a summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: HandArgs) -> anyhow::Result<ExitCode> {
    let hand = match args.length {
        Some(l) => {
            if !(0.05..=0.5).contains(&l) {
                anyhow::bail!("--length is in metres: a hand is 0.05 to 0.5 m long, not {l}");
            }
            let right = Hand::anthropometric(l);
            match Side::from(args.side) {
                Side::Right => right,
                Side::Left => right.mirrored(),
            }
        }
        None => Hand::resolve(&args.hand, None)?,
    };
    if let Some(path) = &args.output {
        let glb = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        if glb {
            // A rigged glTF hand (WebXR joint names), for DCC tools and `--hand`.
            graspforge::io::write_atomically(path, &graspforge::io::hand_glb::rigged_hand(&hand))
                .with_context(|| format!("cannot write {}", path.display()))?;
            eprintln!("wrote {} ({}, rigged: WebXR joint names)", path.display(), hand.id);
            return Ok(ExitCode::SUCCESS);
        }
        std::fs::write(path, hand.to_json()).with_context(|| format!("cannot write {}", path.display()))?;
        eprintln!("wrote {} ({})", path.display(), hand.id);
        return Ok(ExitCode::SUCCESS);
    }
    if args.json {
        print!("{}", hand.to_json());
        return Ok(ExitCode::SUCCESS);
    }
    let side = hand.side.name();
    println!(
        "{} ({side} hand, {:.0} mm wrist to middle tip)",
        hand.id,
        hand.length * 1000.0
    );
    println!("  {}", hand.description);
    println!("  source: {}", hand.source);
    println!("  joints (rest position in mm; range of motion in degrees: flexion, abduction, twist)");
    for j in &hand.joints {
        let p = j.rest * 1000.0;
        let r = &j.range;
        println!(
            "    {:<11} [{:6.1} {:6.1} {:6.1}]  flex {:>4.0}..{:<4.0} abd {:>4.0}..{:<4.0} twist {:>4.0}..{:<4.0}",
            j.name, p.x, p.y, p.z, r.flexion[0], r.flexion[1], r.abduction[0], r.abduction[1], r.twist[0], r.twist[1]
        );
    }
    println!("  sensors ({}; radius in mm)", hand.sensors.len());
    for s in &hand.sensors {
        let p = s.rest * 1000.0;
        println!(
            "    {:<17} {:<8} r {:4.1}  [{:6.1} {:6.1} {:6.1}]",
            s.name,
            format!("{:?}", s.group).to_lowercase(),
            s.radius * 1000.0,
            p.x,
            p.y,
            p.z
        );
    }
    println!("  antagonistic pairs ({})", hand.pairs.len());
    for p in &hand.pairs {
        println!(
            "    {:<17} - {:<17} {}",
            hand.sensors[p.sensors[0]].name, hand.sensors[p.sensors[1]].name, p.role
        );
    }
    Ok(ExitCode::SUCCESS)
}
