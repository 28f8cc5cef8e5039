//! Helper threads that own iceoryx2 ports of their own (a node is not shared across
//! threads): the thread opens them first, and its starter learns whether that worked.

use std::thread::JoinHandle;

use crate::error::HwError;

/// Spawns a thread named `name` that runs `setup` (opening its ports) and then `body` with
/// what `setup` made; returns once `setup` is done, with its error if it failed.
pub fn spawn_ready<S, B>(
    name: &str,
    setup: impl FnOnce() -> Result<S, HwError> + Send + 'static,
    body: B,
) -> Result<JoinHandle<()>, HwError>
where
    B: FnOnce(S) + Send + 'static,
{
    let (ready_tx, ready) = std::sync::mpsc::channel::<Result<(), HwError>>();
    let thread = std::thread::Builder::new()
        .name(name.into())
        .spawn(move || match setup() {
            Ok(made) => {
                let _ = ready_tx.send(Ok(()));
                body(made);
            }
            Err(e) => {
                let _ = ready_tx.send(Err(e));
            }
        })
        .map_err(|e| HwError::Config(format!("{name} thread: {e}")))?;
    ready
        .recv()
        .map_err(|_| HwError::Config(format!("the {name} thread ended at start")))??;
    Ok(thread)
}
