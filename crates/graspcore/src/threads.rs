//! Worker threads of every parallel call: the thread count a caller asks for (or
//! `GRASPIDX_THREADS`) checked once, and the rayon pool it runs on.

use crate::error::{GraspError, Result};

/// Most worker threads a call may ask for (`threads`, `GRASPIDX_THREADS`); more is refused
/// with [`GraspError::InvalidArgument`].
pub const MAX_THREADS: usize = 256;

fn thread_count(requested: Option<usize>) -> Result<Option<usize>> {
    if let Some(n) = requested {
        if n == 0 || n > MAX_THREADS {
            return Err(GraspError::InvalidArgument(format!(
                "threads must be between 1 and MAX_THREADS = {MAX_THREADS}, got {n}"
            )));
        }
        return Ok(Some(n));
    }
    match std::env::var("GRASPIDX_THREADS") {
        Err(_) => Ok(None),
        Ok(s) => match s.trim().parse::<usize>() {
            Ok(n) if (1..=MAX_THREADS).contains(&n) => Ok(Some(n)),
            _ => Err(GraspError::InvalidArgument(format!(
                "GRASPIDX_THREADS must be a whole number between 1 and MAX_THREADS = \
                 {MAX_THREADS}, got {s:?}"
            ))),
        },
    }
}

/// Runs `f` on a rayon pool of the requested size (or the global pool).
pub(crate) fn with_threads<T: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> T + Send,
) -> Result<T> {
    match thread_count(threads)? {
        None => Ok(f()),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| {
                    GraspError::InvalidArgument(format!("cannot start {n} threads: {e}"))
                })?;
            Ok(pool.install(f))
        }
    }
}
