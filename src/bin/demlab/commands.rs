//! `demlab pack`, `demlab affine`, `demlab validate` and `demlab render`.

use crate::args::{AffineArgs, PackArgs, RenderArgs, ValidateArgs};
use anyhow::{Context, Result};
use demlab::input::{Specimen, TestKind};
use std::time::Instant;

pub fn pack(args: PackArgs) -> Result<()> {
    let spec = Specimen::load(&args.packing.specimen)?;
    let req = spec.pack_request(args.packing.spheres, args.packing.seed);
    let t0 = Instant::now();
    let (packing, cached) = demlab::packing::pack_cached(&req)?;
    let secs = t0.elapsed().as_secs_f64();
    let s = demlab::packing::stats(
        &packing,
        &spec.envelope(),
        spec.settings().interaction_range,
    );
    if let Some(out) = &args.out {
        std::fs::write(out, demlab::packing::to_csv(&packing))
            .with_context(|| format!("cannot write {}", out.display()))?;
    }
    let beta = spec.settings().interaction_range;
    let bonds = args.lammps_data.as_ref().map(|path| -> Result<usize> {
        let pairs = demlab::solver::grid::bonded_pairs(&packing.pos, &packing.radius, beta);
        let title = format!(
            "demlab: {} packing, {} spheres, seed {}, {} bonds within beta = {beta} (SI units)",
            spec.name(),
            packing.pos.len(),
            args.packing.seed.unwrap_or(spec.file().packing.seed),
            pairs.len()
        );
        let text = demlab::output::lammps::data_file(
            &title,
            &packing.pos,
            &packing.radius,
            spec.density(),
            &pairs,
        );
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
        Ok(pairs.len())
    });
    println!("specimen      {}", spec.name());
    println!("spheres       {}", s.spheres);
    println!(
        "packing time  {secs:.1} s{}",
        if cached { " (from cache)" } else { "" }
    );
    println!("porosity      {:.4}", s.porosity);
    println!(
        "N_c           {:.3}  (bonds within beta = {})",
        s.coordination,
        spec.settings().interaction_range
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
    if let Some(out) = &args.out {
        println!("wrote {}", out.display());
    }
    if let (Some(path), Some(bonds)) = (&args.lammps_data, bonds) {
        println!(
            "wrote {} (LAMMPS data, atom_style bpm/sphere: {} atoms, {} bonds)",
            path.display(),
            s.spheres,
            bonds?
        );
    }
    Ok(())
}

/// The affine curve as CSV.
fn affine_csv(curve: &[demlab::lab::affine::AffinePoint]) -> String {
    let mut text = String::from(
        "axial_strain,axial_stress_mpa,lateral_stress_mpa,differential_stress_mpa,yielded,broken\n",
    );
    for p in curve {
        text += &format!(
            "{:.6e},{:.6},{:.6},{:.6},{:.5},{:.5}\n",
            p.axial_strain,
            p.axial_stress_mpa,
            p.lateral_stress_mpa,
            p.differential_stress_mpa(),
            p.yielded,
            p.broken
        );
    }
    text
}

pub fn affine(args: AffineArgs) -> Result<()> {
    use demlab::lab::affine::{AffineNetwork, bond_density, elastic_closed_form};
    let spec = Specimen::load(&args.packing.specimen)?;
    let test = spec.test();
    anyhow::ensure!(
        test == TestKind::Usc,
        "{}: `test = \"{}\"`: the affine estimate is for the uniaxial strain test (\"usc\"), the \
         one test that stays homogeneous; a UCS, triaxial or BTS fails by localising, which \
         uniform strain cannot",
        args.packing.specimen.display(),
        test.label()
    );
    anyhow::ensure!(args.steps >= 1, "--steps must be at least 1");
    anyhow::ensure!(args.directions >= 100, "--directions must be at least 100");
    let max_strain = args
        .max_strain
        .unwrap_or(spec.file().loading.max_axial_strain);
    anyhow::ensure!(
        max_strain > 0.0 && max_strain <= 0.5,
        "--max-strain {max_strain}: allowed 0 < strain <= 0.5"
    );
    let options = demlab::session::RunOptions {
        spheres: args.packing.spheres,
        seed: args.packing.seed,
        ..Default::default()
    };
    let session = demlab::session::Session::new(spec.clone(), &options)?;
    let c = bond_density(session.world(), spec.envelope().volume());
    // The file's law (a rig may hold the world's elastic for a first stage).
    let law = spec.law();
    let (e, nu) = elastic_closed_form(law, c);
    let mut net = AffineNetwork::isotropic(*law, c, args.directions);
    let curve = net.uniaxial_strain(max_strain, args.steps);
    let csv = args.csv.unwrap_or_else(|| {
        std::path::Path::new("demlab-out").join(format!("{}-affine.csv", spec.name()))
    });
    if let Some(dir) = csv.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let text = affine_csv(&curve);
    std::fs::write(&csv, text).with_context(|| format!("cannot write {}", csv.display()))?;
    println!(
        "specimen       {} (bond density of its {}-sphere packing)",
        spec.name(),
        session.world().particles().len()
    );
    println!("bond density   c = sum(A d0)/V = {c:.4}");
    println!(
        "elastic        E = {:.3} GPa ({:.3} E0), nu = {nu:.3}, K0 = {:.3}, constrained M = {:.3} GPa (affine closed form)",
        e / 1e9,
        e / law.young_modulus,
        nu / (1.0 - nu),
        demlab::lab::affine::constrained_modulus(e, nu) / 1e9
    );
    for target in [0.002, 0.005, 0.01, 0.02, 0.05, 0.12] {
        let Some(p) = curve
            .iter()
            .find(|p| p.axial_strain >= target * (1.0 - 1e-9))
        else {
            continue;
        };
        println!(
            "at {:>5.1} %     axial {:7.2}  lateral {:7.2}  differential {:7.2} MPa  K0 {:.3}  yielded {:4.1} %  broken {:4.1} %",
            100.0 * target,
            p.axial_stress_mpa,
            p.lateral_stress_mpa,
            p.differential_stress_mpa(),
            p.lateral_stress_mpa / p.axial_stress_mpa,
            100.0 * p.yielded,
            100.0 * p.broken
        );
    }
    let band: Vec<f64> = curve
        .iter()
        .filter(|p| {
            let (lo, hi) = demlab::lab::USC_PLATEAU_STRAINS;
            (lo..=hi).contains(&p.axial_strain)
        })
        .map(|p| p.differential_stress_mpa())
        .collect();
    if !band.is_empty() {
        let mean = band.iter().sum::<f64>() / band.len() as f64;
        let (lo, hi) = band
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        println!(
            "2-5 % strain   differential {mean:.2} MPa ({lo:.2}-{hi:.2}); with c scaled to E = E0: {:.2} MPa",
            mean * law.young_modulus / e
        );
    }
    println!("wrote {}", csv.display());
    Ok(())
}

pub fn validate(args: ValidateArgs) -> Result<()> {
    use demlab::study::validate::{TABLE_HEADER, TABLE_RULE, table_row};
    let pool = crate::thread_pool(crate::ranks::default_threads(args.threads))?;
    let ranks = crate::ranks::study_ranks()
        .in_groups(args.ranks_per_run as usize)
        .map_err(|e| crate::ranks::alike(anyhow::anyhow!(e)))?;
    let root = ranks.is_root();
    let t0 = Instant::now();
    // The header comes with the first row, so a file or count refused before any run prints
    // the message alone.
    let mut header_printed = false;
    let rows = pool
        .install(|| {
            demlab::study::validate::validate(
                &args.specimens,
                args.sphere_counts(),
                args.alpha,
                args.only.as_deref(),
                args.seeds as usize,
                &ranks,
                |r| {
                    if !root {
                        return;
                    }
                    if !header_printed {
                        println!("{TABLE_HEADER}");
                        println!("{TABLE_RULE}");
                        header_printed = true;
                    }
                    println!("{}", table_row(r));
                    if let Some(why) = &r.stopped {
                        eprintln!("{}: stopped early: {why}", r.specimen);
                    }
                },
            )
        })
        .map_err(|e| crate::ranks::alike(e.into()))?;
    if !root {
        return Ok(());
    }
    println!(
        "\n{} rows in {:.0} s{}",
        rows.len(),
        t0.elapsed().as_secs_f64(),
        if ranks.ranks() > 1 {
            format!(" on {} ranks", ranks.ranks())
        } else {
            String::new()
        }
    );
    if let Some(path) = &args.json {
        std::fs::write(path, serde_json::to_string_pretty(&rows)?)
            .with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

pub fn render_frame(args: RenderArgs) -> Result<()> {
    use demlab::output::render::{RenderOptions, View, axial_section, default_view, render};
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
        (None, None) => frame.test.map_or(View::Front, default_view),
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
        profile_strip: args.section,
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
