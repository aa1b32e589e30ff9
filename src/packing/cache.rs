//! The packing cache: a packing is a pure function of its request, so it is saved once under a
//! name made of the request and read back on the next run (CSV, exact f64 round trip).

use super::{PackError, PackRequest, Packing, pack_with_progress};
use glam::DVec3;
use std::path::{Path, PathBuf};

/// Where packings are cached: `$DEMLAB_CACHE`, else `$XDG_CACHE_HOME/demlab`, else
/// `~/.cache/demlab`, else `.demlab-cache` in the working directory.
pub fn cache_dir() -> PathBuf {
    if let Ok(dir) = std::env::var("DEMLAB_CACHE") {
        return PathBuf::from(dir);
    }
    if let Ok(dir) = std::env::var("XDG_CACHE_HOME") {
        return Path::new(&dir).join("demlab");
    }
    if let Ok(home) = std::env::var("HOME") {
        return Path::new(&home).join(".cache").join("demlab");
    }
    PathBuf::from(".demlab-cache")
}

/// Pack, or load the packing from the cache if it was made before with the same request.
/// Returns the packing and whether it came from the cache.
pub fn pack_cached(req: &PackRequest) -> Result<(Packing, bool), PackError> {
    pack_cached_with_progress(req, &|_| {})
}

/// [`pack_cached`] with the packer's progress (0 to 1).
pub fn pack_cached_with_progress(
    req: &PackRequest,
    progress: &dyn Fn(f64),
) -> Result<(Packing, bool), PackError> {
    let path = cache_dir().join("packings").join(req.cache_key());
    if let Ok(text) = std::fs::read_to_string(&path)
        && let Some(p) = parse_csv(&text)
        && p.pos.len() == req.spheres
    {
        return Ok((p, true));
    }
    let packing = pack_with_progress(req, progress)?;
    let write = || -> std::io::Result<()> {
        std::fs::create_dir_all(path.parent().unwrap_or(Path::new(".")))?;
        // A private temporary name: concurrent runs may pack the same request at once.
        let tmp = path.with_extension(format!(
            "tmp.{}.{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        std::fs::write(&tmp, to_csv(&packing))?;
        std::fs::rename(&tmp, &path)
    };
    // A cache that cannot be written only costs time next run.
    if let Err(e) = write() {
        eprintln!(
            "note: could not cache the packing at {}: {e}",
            path.display()
        );
    }
    Ok((packing, false))
}

/// `x,y,z,r,skin` rows in metres, with a header; f64 written exactly (shortest round-trip).
pub fn to_csv(p: &Packing) -> String {
    let mut s = String::with_capacity(p.pos.len() * 100);
    s.push_str("x,y,z,r,skin\n");
    for ((x, r), skin) in p.pos.iter().zip(&p.radius).zip(&p.skin) {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            x.x,
            x.y,
            x.z,
            r,
            u8::from(*skin)
        ));
    }
    s
}

/// Read the format of [`to_csv`]; `None` if malformed.
pub fn parse_csv(text: &str) -> Option<Packing> {
    let mut lines = text.lines();
    if lines.next()? != "x,y,z,r,skin" {
        return None;
    }
    let mut p = Packing::default();
    for line in lines {
        if line.is_empty() {
            continue;
        }
        let mut it = line.split(',');
        let mut f = || it.next()?.parse::<f64>().ok();
        let (x, y, z, r, skin) = (f()?, f()?, f()?, f()?, f()?);
        p.pos.push(DVec3::new(x, y, z));
        p.radius.push(r);
        p.skin.push(skin != 0.0);
    }
    Some(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trip_is_exact() {
        let p = Packing {
            pos: vec![DVec3::new(0.1, -2e-5, 1.0 / 3.0)],
            radius: vec![1.234_567_890_123e-4],
            skin: vec![true],
        };
        assert_eq!(parse_csv(&to_csv(&p)), Some(p));
    }
}
