//! Safe outputs for every slamhdl command: no user file is ever lost.
//!
//! The rules (README, "Outputs"):
//!
//! 1. **Validated before the work.** A command lists its inputs and outputs
//!    in an [`Outputs`] plan first. Every output path is checked then: an
//!    output that is an input of the same command, or the same as another
//!    output (compared after resolving links; for a path that does not exist
//!    yet, its parent is resolved), a file where a directory is needed, a
//!    directory where a file is needed, or a non-empty directory slamhdl does
//!    not own is refused before any work is done.
//! 2. **All or nothing.** The outputs are staged next to their destinations
//!    and committed together at the end ([`Outputs::commit`]); a failure
//!    leaves no output of that run and the earlier files intact. Temporary
//!    files and directories are removed on error and on SIGINT/SIGTERM
//!    ([`scratch`]).
//! 3. **Never delete a file slamhdl did not write.** Every output directory
//!    gets a [`manifest`] (`.slamhdl-manifest`, `sha256sum` format). A
//!    directory that holds one, or whose files are all among those the
//!    command writes, is owned: it is updated in place, files of the old
//!    manifest that are no longer produced are removed, every other file
//!    stays. Any other non-empty directory is refused unless `--force` is
//!    given, and even then only slamhdl's own files are written. A file the
//!    manifest lists but whose contents changed since (hand-edited) is not
//!    overwritten or removed without `--force`.
//! 4. **Links and streams.** A symbolic link is written through (its target
//!    replaced atomically, a dangling link's target created), never
//!    replaced by a file. A character device, a FIFO, `-` or the file that
//!    standard output already is gets a plain streaming write with no
//!    rename; when an output is standard output, the command's messages go
//!    to standard error ([`msg`]).

pub mod manifest;
pub mod msg;
pub mod npy;
pub mod paths;
pub mod plan;
pub mod scratch;

pub use plan::{DirOut, FileOut, Outputs, Staged};
pub use scratch::Scratch;
