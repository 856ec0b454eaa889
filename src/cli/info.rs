//! `graspforge info`: the GPU adapter that would be used and the limits that size
//! batches, or why the CPU will be used instead.

use std::process::ExitCode;

use clap::Args;

use graspforge::gpu::GpuContext;

#[derive(Args)]
pub struct InfoArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: InfoArgs) -> anyhow::Result<ExitCode> {
    let ctx = GpuContext::new();
    if args.json {
        let value = match &ctx {
            Ok(ctx) => serde_json::json!({
                "program_version": graspforge::PROGRAM_VERSION,
                "adapter": ctx.report(),
                "fallback": serde_json::Value::Null,
            }),
            Err(e) => serde_json::json!({
                "program_version": graspforge::PROGRAM_VERSION,
                "adapter": serde_json::Value::Null,
                "fallback": "cpu",
                "reason": e.to_string(),
            }),
        };
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(ExitCode::SUCCESS);
    }
    match ctx {
        Ok(ctx) => {
            let r = ctx.report();
            println!("adapter      {}", r.name);
            println!("backend      {}", r.backend);
            println!("device type  {}", r.device_type);
            println!("driver       {} ({})", r.driver, r.driver_info);
            println!("timestamps   {}", if r.timestamps { "yes" } else { "no" });
            let l = &r.limits;
            println!("limits");
            println!(
                "  max storage buffer binding   {} MiB",
                l.max_storage_buffer_binding_size >> 20
            );
            println!("  max buffer size              {} MiB", l.max_buffer_size >> 20);
            println!(
                "  storage buffers per stage    {}",
                l.max_storage_buffers_per_shader_stage
            );
            println!(
                "  invocations per workgroup    {}",
                l.max_compute_invocations_per_workgroup
            );
            println!(
                "  workgroups per dimension     {}",
                l.max_compute_workgroups_per_dimension
            );
            println!(
                "  workgroup storage            {} KiB",
                l.max_compute_workgroup_storage_size >> 10
            );
        }
        Err(e) => {
            println!("no GPU: {e}");
            println!("commands that evaluate grasps will fall back to the CPU (or use --backend cpu)");
        }
    }
    Ok(ExitCode::SUCCESS)
}
