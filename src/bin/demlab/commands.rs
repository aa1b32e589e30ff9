//! `demlab pack`, `demlab validate` and `demlab render`.

use crate::args::{PackArgs, RenderArgs, ValidateArgs};
use anyhow::{Context, Result};
use demlab::input::{Specimen, TestKind};
use std::time::Instant;

pub fn pack(args: PackArgs) -> Result<()> {
    let spec = Specimen::load(&args.specimen)?;
    let req = spec.pack_request(args.spheres, args.seed);
    let t0 = Instant::now();
    let (packing, cached) = demlab::packing::pack_cached(&req)?;
    let secs = t0.elapsed().as_secs_f64();
    let s = demlab::packing::stats(&packing, &spec.envelope, spec.settings.interaction_range);
    std::fs::write(&args.out, demlab::packing::to_csv(&packing))
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!("specimen      {}", spec.name());
    println!("spheres       {}", s.spheres);
    println!(
        "packing time  {secs:.1} s{}",
        if cached { " (from cache)" } else { "" }
    );
    println!("porosity      {:.4}", s.porosity);
    println!(
        "N_c           {:.3}  (bonds within beta = {})",
        s.coordination, spec.settings.interaction_range
    );
    println!("alpha (Eq.22) {:.3}", s.alpha);
    println!("max overlap   {:.4} of r_i + r_j", s.max_overlap);
    println!("max gap       {:.4} of r_i + r_j (bonded pairs)", s.max_gap);
    println!("protrusion    {:.4} of r", s.max_protrusion);
    println!("skin spheres  {}", s.skin_spheres);
    let hist: Vec<String> = s
        .coordination_histogram
        .iter()
        .enumerate()
        .map(|(k, n)| format!("{k}:{n}"))
        .collect();
    println!("N_c histogram {}", hist.join(" "));
    println!("wrote {}", args.out.display());
    Ok(())
}

pub fn validate(args: ValidateArgs) -> Result<()> {
    use demlab::lab::validate::{TABLE_HEADER, TABLE_RULE, table_row};
    let pool = crate::thread_pool(args.threads)?;
    let t0 = Instant::now();
    println!("{TABLE_HEADER}");
    println!("{TABLE_RULE}");
    let rows = pool.install(|| {
        demlab::lab::validate::validate(
            &args.specimens,
            args.quick,
            args.alpha,
            args.only.as_deref(),
            args.seeds as usize,
            |r| {
                println!("{}", table_row(r));
                if let Some(why) = &r.stopped {
                    eprintln!("{}: stopped early: {why}", r.specimen);
                }
            },
        )
    })?;
    println!(
        "\n{} rows in {:.0} s",
        rows.len(),
        t0.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

pub fn render_frame(args: RenderArgs) -> Result<()> {
    use demlab::output::render::{RenderOptions, View, axial_section, render};
    let frame = demlab::output::Frame::load(&args.frame).map_err(anyhow::Error::msg)?;
    anyhow::ensure!(
        (64..=8192).contains(&args.width) && (64..=8192).contains(&args.height),
        "--width and --height must be between 64 and 8192 pixels"
    );
    anyhow::ensure!(
        args.zoom.is_finite() && args.zoom > 0.0,
        "--zoom must be a positive number"
    );
    let view = match (args.yaw, args.view) {
        (Some(yaw), _) => View::Orbit {
            yaw_deg: yaw,
            pitch_deg: args.pitch,
        },
        (None, Some(v)) => v,
        (None, None) if frame.test == Some(TestKind::Bts) => View::Top,
        (None, None) => View::Front,
    };
    let mut caption = frame.caption.clone();
    if args.section {
        caption.push("section through the axis".into());
    }
    let opts = RenderOptions {
        width: args.width,
        height: args.height,
        view,
        perspective: args.perspective,
        zoom: args.zoom,
        section: args.section.then(|| axial_section(view)),
        field: args.field,
        show_broken: !args.no_broken,
        caption,
        ..RenderOptions::default()
    };
    let t0 = Instant::now();
    let img = render(&frame, &opts);
    img.save(&args.out)
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    println!(
        "rendered {} spheres, {} broken bonds in {:.3} s to {}",
        frame.len(),
        frame.broken.len(),
        t0.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
