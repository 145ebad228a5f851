//! The one writer of every output file of the CLI.
//!
//! [`write_output`] refuses, before touching anything, a target that is not
//! a regular file (a device such as `/dev/null` or `/dev/full`, a FIFO, a
//! socket, a directory), an existing file that is read-only (no write
//! permission bit) or that the user may not write (the kernel's answer to
//! opening it for writing), and a target that is the same file (same device
//! and inode, so also through a symlink or a hard link) as one of the
//! command's inputs; [`check_distinct`] refuses two outputs of one command
//! that are the same file. Otherwise it writes a temporary file created exclusively
//! (`O_CREAT | O_EXCL`) under an unpredictable name beside the target
//! (`tempfile`), syncs it to disk, gives it the mode of the file it replaces
//! (else `0666 & !umask`), renames it over the target and syncs the
//! directory: a reader, a crash or a `kill -9` sees the old file or the
//! whole new one, never a part, and a planted symlink at a temporary name is
//! never followed. The path `-` is standard output.

use std::fs::{File, Metadata, Permissions};
use std::io::Write as _;
use std::os::unix::fs::{FileTypeExt as _, MetadataExt as _, PermissionsExt as _};
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};

/// The output path that means standard output.
pub const STDOUT: &str = "-";

/// Whether `path` is `-`, standard output.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == STDOUT
}

/// The directory a target lives in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// What a non-regular file is, for the refusal message.
fn not_regular(meta: &Metadata) -> Option<&'static str> {
    let ft = meta.file_type();
    if ft.is_file() {
        None
    } else if ft.is_dir() {
        Some("a directory")
    } else if ft.is_char_device() {
        Some("a character device")
    } else if ft.is_block_device() {
        Some("a block device")
    } else if ft.is_fifo() {
        Some("a FIFO (named pipe)")
    } else if ft.is_socket() {
        Some("a socket")
    } else {
        Some("not a regular file")
    }
}

/// Checks that `path` may be written: `-`, or a regular file or a new name
/// in an existing directory, and not the same file as any of `inputs`.
/// Touches nothing; call it before long work so a bad `-o` fails at once.
pub fn check_target(path: &Path, inputs: &[&Path]) -> Result<()> {
    if is_stdout(path) {
        return Ok(());
    }
    let shown = path.display();
    if path.file_name().is_none() {
        bail!("refusing to write {shown}: it does not name a file");
    }
    match std::fs::metadata(path) {
        Ok(meta) => {
            if let Some(kind) = not_regular(&meta) {
                bail!("refusing to write {shown}: it is {kind}, not a regular file; nothing was written");
            }
            // The rename below would replace a file the user may not write
            // (the directory's permission is what a rename needs): refuse it.
            let mode = meta.permissions().mode();
            if mode & 0o222 == 0 {
                bail!(
                    "refusing to write {shown}: it is read-only (mode {:04o}); \
                     make it writable or remove it first; nothing was written",
                    mode & 0o7777
                );
            }
            if let Err(e) = std::fs::OpenOptions::new().write(true).open(path) {
                if e.kind() == std::io::ErrorKind::PermissionDenied {
                    bail!(
                        "refusing to write {shown}: you may not write it ({e}); \
                         nothing was written"
                    );
                }
            }
            for input in inputs {
                if let Ok(im) = std::fs::metadata(input) {
                    if im.dev() == meta.dev() && im.ino() == meta.ino() {
                        bail!(
                            "refusing to write {shown}: it is the same file as the input {} \
                             (writing would destroy it); nothing was written",
                            input.display()
                        );
                    }
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(e).with_context(|| format!("cannot write {shown}")),
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        bail!("cannot write {shown}: {} is not a directory", dir.display());
    }
    Ok(())
}

/// Whether `a` and `b` name the same file: the same device and inode when
/// both exist, else the same name in the same (canonical) directory.
fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        return ma.dev() == mb.dev() && ma.ino() == mb.ino();
    }
    let place = |p: &Path| {
        let dir = std::fs::canonicalize(parent_dir(p)).unwrap_or_else(|_| parent_dir(p).into());
        (dir, p.file_name().map(|n| n.to_os_string()))
    };
    place(a) == place(b)
}

/// Checks that no two of a command's `outputs` (`(option, path)`, e.g.
/// `("--series", f)`) are the same file, where the second write would
/// replace the first; standard output (`-`) is the caller's to check.
/// Touches nothing.
pub fn check_distinct(outputs: &[(&str, &Path)]) -> Result<()> {
    for (i, &(oa, a)) in outputs.iter().enumerate() {
        for &(ob, b) in &outputs[i + 1..] {
            if !is_stdout(a) && !is_stdout(b) && same_file(a, b) {
                bail!(
                    "refusing to write {}: {oa} and {ob} name the same file ({} and {}); \
                     the second would overwrite the first; nothing was written",
                    b.display(),
                    a.display(),
                    b.display()
                );
            }
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` (`-`: standard output) as the module describes;
/// `inputs` are the files the command read, which it never overwrites.
/// Errors name the path and why; after an error the target is unchanged.
pub fn write_output(path: &Path, bytes: &[u8], inputs: &[&Path]) -> Result<()> {
    if is_stdout(path) {
        let mut out = std::io::stdout().lock();
        return match out.write_all(bytes).and_then(|_| out.flush()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(anyhow!("cannot write the output to standard output: {e}"))
            }
            _ => Ok(()),
        };
    }
    check_target(path, inputs)?;
    let shown = path.display();
    let dir = parent_dir(path);
    let mut prefix = std::ffi::OsString::from(".");
    prefix.push(path.file_name().unwrap_or_default());
    prefix.push(".");
    let replaced_mode = std::fs::metadata(path)
        .ok()
        .filter(Metadata::is_file)
        .map(|m| m.permissions().mode() & 0o777);
    let mut tmp = tempfile::Builder::new()
        .prefix(&prefix)
        .suffix(".tmp")
        .rand_bytes(12)
        // The mode asked for at creation, so the umask applies.
        .permissions(Permissions::from_mode(0o666))
        .tempfile_in(dir)
        .with_context(|| {
            format!(
                "cannot write {shown}: cannot create a temporary file in {}",
                dir.display()
            )
        })?;
    // On any error below, dropping `tmp` deletes the temporary file.
    let written = (|| -> std::io::Result<()> {
        if let Some(mode) = replaced_mode {
            tmp.as_file()
                .set_permissions(Permissions::from_mode(mode))?;
        }
        tmp.write_all(bytes)?;
        tmp.as_file().sync_all()
    })();
    written.with_context(|| format!("cannot write {shown}"))?;
    tmp.persist(path).map_err(|e| e.error).with_context(|| {
        format!("cannot write {shown}: cannot rename the temporary file over it")
    })?;
    sync_dir(dir).with_context(|| format!("wrote {shown}, but cannot sync its directory"))
}

/// Syncs directory `dir`, so the rename is on disk. File systems that cannot
/// sync a directory (`EINVAL`) are not an error.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    match File::open(dir).and_then(|d| d.sync_all()) {
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Ok(()),
        r => r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_a_file_keeping_its_mode() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.txt");
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, Permissions::from_mode(0o640)).unwrap();
        write_output(&p, b"new", &[]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        // Only the target is left in the directory.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_new_file_gets_0666_less_the_umask() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("new.txt");
        write_output(&p, b"x", &[]).unwrap();
        let mode = std::fs::metadata(&p).unwrap().permissions().mode() & 0o777;
        // The process's umask, as Linux reports it (no need to change it to read it).
        let status = std::fs::read_to_string("/proc/self/status").unwrap();
        let umask = status
            .lines()
            .find_map(|l| l.strip_prefix("Umask:"))
            .map(|v| u32::from_str_radix(v.trim(), 8).unwrap())
            .unwrap();
        assert_eq!(mode, 0o666 & !umask);
    }

    #[test]
    fn refuses_inputs_and_non_files() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("m.toml");
        std::fs::write(&input, "keep").unwrap();
        let e = write_output(&input, b"x", &[&input]).unwrap_err();
        assert!(e.to_string().contains("same file as the input"), "{e}");
        let e = write_output(dir.path(), b"x", &[]).unwrap_err();
        assert!(e.to_string().contains("directory"), "{e}");
        let e = write_output(Path::new("/dev/null"), b"x", &[]).unwrap_err();
        assert!(e.to_string().contains("character device"), "{e}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "keep");
    }

    #[test]
    fn refuses_a_read_only_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, Permissions::from_mode(0o444)).unwrap();
        // Even for root, who could open it: the mode says read-only.
        let e = write_output(&p, b"new", &[]).unwrap_err().to_string();
        assert!(
            e.contains(&p.display().to_string()) && e.contains("read-only (mode 0444)"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Writable again, it is replaced as before.
        std::fs::set_permissions(&p, Permissions::from_mode(0o644)).unwrap();
        write_output(&p, b"new", &[]).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    }

    #[test]
    fn two_outputs_naming_one_file_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("f.out");
        // The same name written two ways, before the file exists.
        let b = dir.path().join(".").join("f.out");
        let e = check_distinct(&[("--series", &a), ("-o", &b)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("--series and -o name the same file"), "{e}");
        // A hard link is the same file too.
        std::fs::write(&a, "x").unwrap();
        let link = dir.path().join("g.out");
        std::fs::hard_link(&a, &link).unwrap();
        assert!(check_distinct(&[("--series", &a), ("-o", &link)]).is_err());
        // Different files, and standard output twice (the caller's rule), pass.
        let c = dir.path().join("h.out");
        check_distinct(&[("--series", &a), ("-o", &c)]).unwrap();
        check_distinct(&[("--series", Path::new("-")), ("-o", Path::new("-"))]).unwrap();
    }
}
